//! `[[probes]]`: named node sets whose positions or fold angles a run records, and body points
//! (`body = "…"`, `point = [...]`) a run follows.

use super::cursor::{Cx, V};
use super::types::{BodyProbeSpec, ProbeKind, ProbeSpec};
use super::BodySpec;
use crate::error::Result;
use crate::units::Dimension;
use serde::Deserialize;
use toml::Spanned;

/// One `[[probes]]` entry as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawProbe {
    pub name: V,
    pub nodes: V,
    pub kind: V,
    pub body: V,
    pub point: V,
}

/// Read every `[[probes]]` entry (names unique and not empty): node and fold-angle probes, and
/// body-point probes (whose `body` must name one of `bodies`).
pub(crate) fn read(
    cx: &Cx,
    raw: &[Spanned<RawProbe>],
    bodies: &[BodySpec],
) -> Result<(Vec<ProbeSpec>, Vec<BodyProbeSpec>)> {
    let mut probes: Vec<ProbeSpec> = Vec::new();
    let mut body_probes: Vec<BodyProbeSpec> = Vec::new();
    for (i, s) in raw.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("probes[{i}]"));
        let name_v = cx.req(&format!("{key}.name"), &r.name, line, "a probe needs a name")?;
        let name = cx.string(&format!("{key}.name"), name_v)?.to_string();
        if name.is_empty() || probes.iter().any(|p| p.name == name) || body_probes.iter().any(|p| p.name == name) {
            return Err(cx.invalid(
                &format!("{key}.name"),
                cx.line(name_v),
                format!("probe name `{name}` is empty or used twice"),
            ));
        }
        if let Some(b) = &r.body {
            let keys: [(&str, &V); 5] =
                [("name", &r.name), ("nodes", &r.nodes), ("kind", &r.kind), ("body", &r.body), ("point", &r.point)];
            cx.only(&key, "body point", &keys, &["name", "body", "point"])?;
            let body = cx.string(&format!("{key}.body"), b)?.to_string();
            if !bodies.iter().any(|x| x.name == body) {
                let names: Vec<&str> = bodies.iter().map(|x| x.name.as_str()).collect();
                return Err(cx.invalid(
                    &format!("{key}.body"),
                    cx.line(b),
                    format!(
                        "no body `{body}`; the scene's bodies: {}",
                        if names.is_empty() { "none".into() } else { names.join(", ") }
                    ),
                ));
            }
            let p = cx.req(
                &format!("{key}.point"),
                &r.point,
                line,
                "the body point at its initial position, point = [x, y, z]",
            )?;
            let point = cx.vector(&format!("{key}.point"), p, Dimension::LENGTH)?;
            body_probes.push(BodyProbeSpec { name, body, point, key, line });
            continue;
        }
        if let Some(p) = &r.point {
            return Err(cx.invalid(
                &format!("{key}.point"),
                cx.line(p),
                "`point` belongs to a body probe (give `body`)",
            ));
        }
        let nodes = cx.node_set_at(&key, &r.nodes, line)?;
        let kind = match &r.kind {
            None => ProbeKind::Position,
            Some(v) => match cx.choice(&format!("{key}.kind"), v, &["position", "fold-angle"])? {
                "position" => ProbeKind::Position,
                _ => ProbeKind::FoldAngle,
            },
        };
        probes.push(ProbeSpec { name, kind, nodes });
    }
    Ok((probes, body_probes))
}
