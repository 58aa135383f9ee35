//! `[[bodies]]`: rigid bodies — mass, shape or inertia, centre, joint, rigidity penalty
//! (`docs/scene-format.md`, "Rigid bodies"; assembled only with `[effects] rigid_bodies`).

use super::cursor::{describe, Cx, V};
use super::types::NodeSet;
use crate::error::{Result, SceneError};
use crate::units::Dimension;
use ancf_element::Vec3;
use rigid_body::Shape;
use serde::Deserialize;
use toml::{Spanned, Value};

/// Default rigidity penalty frequency `ω_p / 2π` (Hz): strain `(f_load / f_p)²`, ~1e-8 for the
/// Miura payload (corner accelerations ~10 m/s² at a 30 mm lever, `√(a/c)/2π` ≈ 3 Hz; 3 kHz left
/// 2.9e-6 there); see `docs/solver.md`, "Rigid bodies".
pub const DEFAULT_RIGIDITY_FREQUENCY: f64 = 30_000.0;

/// How a body's mass distribution is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyInertia {
    /// A uniform solid of the shape.
    Shape,
    /// The inertia tensor about the centre of mass (kg·m², global axes).
    Tensor([[f64; 3]; 3]),
}

/// A body's joint as read.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyAttach {
    /// Not held.
    Free,
    /// Ball joint at the node of a set (the set must have one node).
    Ball(NodeSet),
    /// Welded to the material frame of the node of a set.
    Weld(NodeSet),
    /// Ball joint to ground at a point (m).
    Ground([f64; 3]),
}

/// One `[[bodies]]` entry (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    /// Name (unique).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Shape, if given (required unless `inertia` is).
    pub shape: Option<Shape>,
    /// Inertia source.
    pub inertia: BodyInertia,
    /// Initial centre of mass (m).
    pub center: [f64; 3],
    /// Joint.
    pub attach: BodyAttach,
    /// Rigidity penalty frequency (Hz).
    pub rigidity_frequency: f64,
    /// Key prefix (`bodies[0]`) and line, for build errors.
    pub key: String,
    /// Line of the entry.
    pub line: usize,
}

/// One `[[bodies]]` entry as written.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBody {
    pub name: V,
    pub mass: V,
    pub density: V,
    pub shape: V,
    pub inertia: V,
    pub center: V,
    pub attach: V,
    pub rigidity_frequency: V,
}

/// A value of an inline table, carrying the table's span (so errors name its line).
fn field(table: &Spanned<Value>, name: &str) -> V {
    let t = table.get_ref().as_table()?;
    t.get(name).map(|v| Spanned::new(table.span(), v.clone()))
}

/// Reject keys of an inline table outside `allowed`.
fn only_keys(cx: &Cx, key: &str, table: &Spanned<Value>, allowed: &[&str]) -> Result<()> {
    let t = table.get_ref().as_table().ok_or_else(|| {
        cx.invalid(key, cx.line(table), format!("expected an inline table, got {}", describe(table.get_ref())))
    })?;
    match t.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(SceneError::UnknownKey {
            key: format!("{key}.{k}"),
            line: cx.line(table),
            hint: format!(" (its keys are: {})", allowed.join(", ")),
        }),
        None => Ok(()),
    }
}

fn read_shape(cx: &Cx, key: &str, v: &Spanned<Value>) -> Result<Shape> {
    only_keys(cx, key, v, &["kind", "size", "radius", "length", "axis"])?;
    let line = cx.line(v);
    let kind_v = field(v, "kind");
    let kind = cx.choice(
        &format!("{key}.kind"),
        cx.req(&format!("{key}.kind"), &kind_v, line, "box | cylinder | sphere")?,
        &["box", "cylinder", "sphere"],
    )?;
    let need = |name: &str, what: &str| -> Result<Spanned<Value>> {
        field(v, name).ok_or_else(|| SceneError::Missing {
            key: format!("{key}.{name}"),
            line,
            reason: format!("a {kind} needs {what}"),
        })
    };
    let allowed: &[&str] = match kind {
        "box" => &["kind", "size"],
        "cylinder" => &["kind", "radius", "length", "axis"],
        _ => &["kind", "radius"],
    };
    only_keys(cx, key, v, allowed).map_err(|e| match e {
        SceneError::UnknownKey { key: k, line, .. } => SceneError::UnknownKey {
            key: k,
            line,
            hint: format!(" (not a key of a {kind}; its keys are: {})", allowed.join(", ")),
        },
        other => other,
    })?;
    let positive = |name: &str, s: &Spanned<Value>| cx.positive(&format!("{key}.{name}"), s, Dimension::LENGTH);
    Ok(match kind {
        "box" => {
            let size: [f64; 3] =
                cx.vector(&format!("{key}.size"), &need("size", "size = [x, y, z]")?, Dimension::LENGTH)?;
            if let Some(i) = size.iter().position(|s| *s <= 0.0) {
                return Err(cx.invalid(&format!("{key}.size[{i}]"), line, "must be positive"));
            }
            Shape::Box { size }
        }
        "cylinder" => {
            let radius = positive("radius", &need("radius", "a radius")?)?;
            let length = positive("length", &need("length", "a length")?)?;
            let axis = match field(v, "axis") {
                None => [0.0, 0.0, 1.0],
                Some(a) => unit(cx, &format!("{key}.axis"), &a)?,
            };
            Shape::Cylinder { radius, length, axis: Vec3::from(axis) }
        }
        _ => Shape::Sphere { radius: positive("radius", &need("radius", "a radius")?)? },
    })
}

/// A direction, normalised (not zero).
fn unit(cx: &Cx, key: &str, v: &Spanned<Value>) -> Result<[f64; 3]> {
    let a: [f64; 3] = cx.vector(key, v, Dimension::NONE)?;
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n == 0.0 {
        return Err(cx.invalid(key, cx.line(v), "the axis must not be zero"));
    }
    Ok(a.map(|x| x / n))
}

fn read_tensor(cx: &Cx, key: &str, v: &Spanned<Value>) -> Result<[[f64; 3]; 3]> {
    let rows = cx.array(key, v, 3)?;
    let mut out = [[0.0; 3]; 3];
    for (i, row) in rows.iter().enumerate() {
        out[i] = cx.vector(&format!("{key}[{i}]"), &Spanned::new(v.span(), row.clone()), Dimension::new(2, 1, 0, 0))?;
    }
    Ok(out)
}

fn read_attach(cx: &Cx, key: &str, v: &Spanned<Value>) -> Result<BodyAttach> {
    only_keys(cx, key, v, &["nodes", "ground", "kind"])?;
    let line = cx.line(v);
    let kind = match field(v, "kind") {
        None => "ball",
        Some(k) => match cx.choice(&format!("{key}.kind"), &k, &["ball", "weld"])? {
            "ball" => "ball",
            _ => "weld",
        },
    };
    let (nodes, ground) = (field(v, "nodes"), field(v, "ground"));
    let (which, s) = cx.exactly_one(key, line, &[("nodes", &nodes), ("ground", &ground)])?;
    if which == "ground" {
        if kind == "weld" {
            return Err(cx.invalid(&format!("{key}.kind"), line, "a body is welded to a sheet node, not to ground"));
        }
        return Ok(BodyAttach::Ground(cx.vector(&format!("{key}.ground"), s, Dimension::LENGTH)?));
    }
    let set = cx.node_set(&format!("{key}.nodes"), s)?;
    Ok(if kind == "ball" { BodyAttach::Ball(set) } else { BodyAttach::Weld(set) })
}

/// Read every `[[bodies]]` entry (names unique and not empty).
pub(crate) fn read(cx: &Cx, raw: &[Spanned<RawBody>]) -> Result<Vec<BodySpec>> {
    let mut bodies: Vec<BodySpec> = Vec::new();
    for (i, s) in raw.iter().enumerate() {
        let (line, r, key) = (cx.line(s), s.get_ref(), format!("bodies[{i}]"));
        let name_v = cx.req(&format!("{key}.name"), &r.name, line, "a body needs a name")?;
        let name = cx.string(&format!("{key}.name"), name_v)?.to_string();
        if name.is_empty() || bodies.iter().any(|b| b.name == name) {
            return Err(cx.invalid(
                &format!("{key}.name"),
                cx.line(name_v),
                format!("body name `{name}` is empty or used twice"),
            ));
        }
        let shape = r.shape.as_ref().map(|v| read_shape(cx, &format!("{key}.shape"), v)).transpose()?;
        let inertia = match (&r.inertia, &shape) {
            (Some(t), _) => BodyInertia::Tensor(read_tensor(cx, &format!("{key}.inertia"), t)?),
            (None, Some(_)) => BodyInertia::Shape,
            (None, None) => {
                return Err(SceneError::Missing {
                    key: format!("{key}.shape"),
                    line,
                    reason: "a body needs a shape (box, cylinder, sphere) or an inertia tensor".into(),
                })
            }
        };
        let mass = match (&r.mass, &r.density) {
            (Some(m), None) => cx.positive(&format!("{key}.mass"), m, Dimension::MASS)?,
            (None, Some(d)) => {
                let density = cx.positive(&format!("{key}.density"), d, Dimension::DENSITY)?;
                let Some(shape) = shape else {
                    return Err(cx.invalid(
                        &format!("{key}.density"),
                        cx.line(d),
                        "a density needs a shape; give mass with an inertia tensor",
                    ));
                };
                density * shape.volume()
            }
            (None, None) => {
                return Err(SceneError::Missing {
                    key: format!("{key}.mass"),
                    line,
                    reason: "give mass = \"…\" or density with a shape".into(),
                })
            }
            (Some(_), Some(d)) => {
                return Err(cx.invalid(&format!("{key}.density"), cx.line(d), "give mass or density, not both"))
            }
        };
        if let (BodyInertia::Tensor(_), Some(d)) = (inertia, &r.density) {
            return Err(cx.invalid(
                &format!("{key}.density"),
                cx.line(d),
                "an inertia tensor goes with mass, not density",
            ));
        }
        let center_v =
            cx.req(&format!("{key}.center"), &r.center, line, "the initial centre of mass, center = [x, y, z]")?;
        let center = cx.vector(&format!("{key}.center"), center_v, Dimension::LENGTH)?;
        let attach = match &r.attach {
            None => BodyAttach::Free,
            Some(a) => read_attach(cx, &format!("{key}.attach"), a)?,
        };
        let rigidity_frequency = match &r.rigidity_frequency {
            None => DEFAULT_RIGIDITY_FREQUENCY,
            Some(f) => cx.positive(&format!("{key}.rigidity_frequency"), f, Dimension::FREQUENCY)?,
        };
        bodies.push(BodySpec { name, mass, shape, inertia, center, attach, rigidity_frequency, key, line });
    }
    Ok(bodies)
}
