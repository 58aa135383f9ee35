//! The sharing rules at one node (`docs/general-facets.md` §2): sectors, rays, the unknowns they
//! carry, and every element's gradient slots at the node as combinations of those unknowns.

use super::creases::Segments;
use super::geometry::{cross2, dot2, edge_key, EdgeKind, Geometry, ETA_NEIGHBOUR, ETA_SIGN, XI_NEIGHBOUR, XI_SIGN};
use super::GeneralMeshError;
use crate::dof::{Gvec, GvecKind, SlotRef};
use ancf_element::Vec3;
use std::f64::consts::PI;

/// One sector beside a ray, as the crease nodes need it.
pub(super) struct Side {
    pub facet: usize,
    /// The sector's vector transverse to the ray (the other ray's tangent, or its own `y`).
    pub transverse: SlotRef,
    /// Facet-frame direction `transverse` represents in the reference.
    pub transverse_dir: [f64; 2],
    /// Facet-frame direction pointing into the sector.
    pub interior: [f64; 2],
    /// Facet-frame direction of the ray.
    pub axis: [f64; 2],
}

/// A ray (crease or boundary edge) leaving a node, with its tangent (outward, per unit reference
/// arc length) and the sectors beside it.
pub(super) struct RayRecord {
    pub node: usize,
    pub other: usize,
    pub tangent: SlotRef,
    pub sides: Vec<Side>,
}

/// How a sector's deformation gradient `F` (3×2, facet frame) is made of unknowns.
enum Rule {
    /// `F = [r_X r_Y]`.
    Interior { gx: usize, gy: usize },
    /// `F = [t₁ t₂] [ŝ₁ ŝ₂]⁻¹` (rays by index into the node's ray list).
    TwoRays { rays: [usize; 2], inverse: [[f64; 2]; 2] },
    /// `F = t₁ ŝ₁ᵀ + y n̂ᵀ` for a straight (180°) sector; its second ray's tangent is `−t₁`.
    Straight { base: usize, s: [f64; 2], y: usize, n: [f64; 2] },
}

struct Sector {
    facet: usize,
    members: Vec<(usize, usize)>,
    /// Indices into the node's ray list.
    rays: Vec<usize>,
    angle: f64,
    interior: [f64; 2],
}

struct Ray {
    other: usize,
    dir: Vec3,
    /// (class root, sign relative to the root) after the straight-sector ties.
    class: (usize, f64),
    tangent: Option<SlotRef>,
}

fn find(rays: &[Ray], mut i: usize) -> (usize, f64) {
    let mut sign = 1.0;
    while rays[i].class.0 != i {
        sign *= rays[i].class.1;
        i = rays[i].class.0;
    }
    (i, sign)
}

/// Corner angle of element `e` at local corner `n` in its facet frame.
fn corner_angle(geo: &Geometry<'_>, e: usize, n: usize) -> f64 {
    let el = &geo.sheet.elements[e];
    let x = |k: usize| geo.coords(el.facet, el.corners[k]);
    let (p, u, w) = (x(n), x((n + 1) % 4), x((n + 3) % 4));
    let (u, w) = ([u[0] - p[0], u[1] - p[1]], [w[0] - p[0], w[1] - p[1]]);
    cross2(u, w).atan2(dot2(u, w))
}

/// Group the elements at `p` into sectors (joined across interior edges) and list the rays.
fn sectors(geo: &Geometry<'_>, p: usize) -> (Vec<Sector>, Vec<Ray>) {
    let inc = &geo.incident[p];
    let mut root: Vec<usize> = (0..inc.len()).collect();
    let top = |root: &[usize], mut i: usize| {
        while root[i] != i {
            i = root[i];
        }
        i
    };
    let nbrs = |&(e, n): &(usize, usize)| {
        let c = geo.sheet.elements[e].corners;
        [c[XI_NEIGHBOUR[n]], c[ETA_NEIGHBOUR[n]]]
    };
    for i in 0..inc.len() {
        for j in 0..i {
            let shared = nbrs(&inc[i])
                .into_iter()
                .any(|q| nbrs(&inc[j]).contains(&q) && geo.edge_kind(p, q) == EdgeKind::Interior);
            if shared {
                let (a, b) = (top(&root, i), top(&root, j));
                root[a] = b;
            }
        }
    }
    let mut rays: Vec<Ray> = Vec::new();
    let mut out: Vec<(usize, Sector)> = Vec::new();
    for (i, m) in inc.iter().enumerate() {
        let r = top(&root, i);
        let facet = geo.sheet.elements[m.0].facet;
        let k = match out.iter().position(|s| s.0 == r) {
            Some(k) => k,
            None => {
                let c = geo.sheet.elements[m.0].corners.map(|q| geo.coords(facet, q));
                let x = geo.coords(facet, p);
                let centroid =
                    [0.25 * (c[0][0] + c[1][0] + c[2][0] + c[3][0]), 0.25 * (c[0][1] + c[1][1] + c[2][1] + c[3][1])];
                let interior = [centroid[0] - x[0], centroid[1] - x[1]];
                out.push((r, Sector { facet, members: Vec::new(), rays: Vec::new(), angle: 0.0, interior }));
                out.len() - 1
            }
        };
        let s = &mut out[k].1;
        s.members.push(*m);
        s.angle += corner_angle(geo, m.0, m.1);
        for q in nbrs(m) {
            if geo.edge_kind(p, q) == EdgeKind::Interior {
                continue;
            }
            let idx = rays.iter().position(|r| r.other == q).unwrap_or_else(|| {
                let i = rays.len();
                rays.push(Ray { other: q, dir: geo.direction(p, q), class: (i, 1.0), tangent: None });
                i
            });
            if !s.rays.contains(&idx) {
                s.rays.push(idx);
            }
        }
    }
    (out.into_iter().map(|s| s.1).collect(), rays)
}

/// Share node `p`: create its unknowns, write the slots of every element corner at `p`, and
/// record its rays for the crease nodes. Returns the position unknown.
pub(super) fn share_node(
    geo: &Geometry<'_>,
    segments: &Segments,
    p: usize,
    gvecs: &mut Vec<Gvec>,
    slots: &mut [[SlotRef; 12]],
    records: &mut Vec<RayRecord>,
) -> Result<usize, GeneralMeshError> {
    let x = geo.sheet.nodes[p].reference;
    let position = push(gvecs, GvecKind::Position, p, x);
    if geo.incident[p].is_empty() {
        let reason = "the node belongs to no element".into();
        return Err(GeneralMeshError::UnmatchedSharing { node: p, facet: 0, reason });
    }
    let (sectors, mut rays) = sectors(geo, p);
    let rules: Vec<Rule> = sectors.iter().map(|s| rule(geo, p, s, &mut rays, gvecs)).collect::<Result<_, _>>()?;
    ray_tangents(geo, segments, p, &sectors, &mut rays, gvecs)?;
    for (s, rule) in sectors.iter().zip(&rules) {
        for &(e, n) in &s.members {
            slots[e][3 * n] = SlotRef::plain(position);
            let el = &geo.sheet.elements[e];
            let [a, b] = geo.sizes[e];
            for (nbr, sign, len, k) in [(XI_NEIGHBOUR[n], XI_SIGN[n], a, 1), (ETA_NEIGHBOUR[n], ETA_SIGN[n], b, 2)] {
                let q = el.corners[nbr];
                let slot = gradient_slot(geo, p, q, sign / len, s, rule, &rays)?;
                let want = sign / len * (geo.sheet.nodes[q].reference - x);
                let deviation = (slot.reference_value(gvecs) - want).amax();
                if deviation > geo.options.tolerance * want.amax().max(1.0) {
                    let what = format!("gradient slot {} of element {e}", 3 * n + k);
                    return Err(GeneralMeshError::InconsistentReference { node: p, what, deviation });
                }
                slots[e][3 * n + k] = slot;
            }
        }
    }
    record_rays(geo, p, &sectors, &rules, &rays, records);
    Ok(position)
}

fn push(gvecs: &mut Vec<Gvec>, kind: GvecKind, node: usize, reference: Vec3) -> usize {
    gvecs.push(Gvec { kind, node: Some(node), reference });
    gvecs.len() - 1
}

/// The sector's rule; straight sectors tie their second ray to the first (`t₂ = −t₁`).
fn rule(
    geo: &Geometry<'_>,
    p: usize,
    s: &Sector,
    rays: &mut [Ray],
    gvecs: &mut Vec<Gvec>,
) -> Result<Rule, GeneralMeshError> {
    let frame = &geo.frames[s.facet];
    let unmatched = |reason: String| GeneralMeshError::UnmatchedSharing { node: p, facet: s.facet, reason };
    let sliver = || GeneralMeshError::SliverSector { node: p, facet: s.facet, angle_degrees: s.angle.to_degrees() };
    match s.rays.len() {
        0 => {
            if (s.angle - 2.0 * PI).abs() > 1e-6 {
                return Err(unmatched(format!(
                    "the elements around this facet node span {:.6}° instead of 360° (a gap or an overlap)",
                    s.angle.to_degrees()
                )));
            }
            let gx = push(gvecs, GvecKind::FacetGradient { facet: s.facet, flat_direction: [1.0, 0.0] }, p, frame.a1);
            let gy = push(gvecs, GvecKind::FacetGradient { facet: s.facet, flat_direction: [0.0, 1.0] }, p, frame.a2);
            Ok(Rule::Interior { gx, gy })
        }
        2 => {
            let [i, j] = [s.rays[0], s.rays[1]];
            let (si, sj) = (frame.direction(&rays[i].dir), frame.direction(&rays[j].dir));
            let det = cross2(si, sj);
            let min = geo.options.min_sector_angle;
            if det.abs() <= geo.options.tolerance && dot2(si, sj) < 0.0 {
                let n0 = [-si[1], si[0]];
                let n = if dot2(n0, s.interior) > 0.0 { n0 } else { [-n0[0], -n0[1]] };
                let y = push(gvecs, GvecKind::FacetGradient { facet: s.facet, flat_direction: n }, p, frame.image(n));
                tie(rays, i, j)
                    .map_err(|_| unmatched("straight sectors tie the ray tangents inconsistently".into()))?;
                return Ok(Rule::Straight { base: i, s: si, y, n });
            }
            if s.angle < min || (s.angle - PI).abs() < min || s.angle > 2.0 * PI - min || det.abs() < min.sin() {
                return Err(sliver());
            }
            let inverse = [[sj[1] / det, -sj[0] / det], [-si[1] / det, si[0] / det]];
            Ok(Rule::TwoRays { rays: [i, j], inverse })
        }
        k => Err(unmatched(format!("the sector has {k} rays (expected 0 or 2)"))),
    }
}

/// `t_j = −t_i`: merge the classes of rays `i` and `j` with opposite signs.
fn tie(rays: &mut [Ray], i: usize, j: usize) -> Result<(), ()> {
    let ((ri, si), (rj, sj)) = (find(rays, i), find(rays, j));
    if ri == rj {
        return if si * sj < 0.0 { Ok(()) } else { Err(()) };
    }
    rays[rj].class = (ri, -si * sj);
    Ok(())
}

/// One unknown per class of tied rays: a crease tangent (oriented along its segment) or a
/// boundary tangent; each ray's outward tangent is ± that unknown.
fn ray_tangents(
    geo: &Geometry<'_>,
    segments: &Segments,
    p: usize,
    sectors: &[Sector],
    rays: &mut [Ray],
    gvecs: &mut Vec<Gvec>,
) -> Result<(), GeneralMeshError> {
    let mut unknown: Vec<Option<(usize, f64)>> = vec![None; rays.len()];
    for i in 0..rays.len() {
        let (root, sign) = find(rays, i);
        let (g, orient) = match unknown[root] {
            Some(u) => u,
            None => {
                let r = &rays[root];
                let u = match segments.of_edge.get(&edge_key(p, r.other)) {
                    Some(&c) => {
                        let orient = r.dir.dot(&segments.direction[c]).signum();
                        (push(gvecs, GvecKind::CreaseTangent { segment: c }, p, orient * r.dir), orient)
                    }
                    None => {
                        let facet = sectors.iter().find(|s| s.rays.contains(&root)).map_or(0, |s| s.facet);
                        let flat_direction = geo.frames[facet].direction(&r.dir);
                        (push(gvecs, GvecKind::FacetGradient { facet, flat_direction }, p, r.dir), 1.0)
                    }
                };
                unknown[root] = Some(u);
                u
            }
        };
        let coeff = orient * sign;
        let deviation = (coeff * gvecs[g].reference - rays[i].dir).amax();
        if deviation > geo.options.tolerance {
            let what = format!("the tangent of the ray to node {} (tied to a collinear ray)", rays[i].other);
            return Err(GeneralMeshError::InconsistentReference { node: p, what, deviation });
        }
        rays[i].tangent = Some(SlotRef::scaled(g, coeff));
    }
    Ok(())
}

fn tangent(rays: &[Ray], i: usize) -> SlotRef {
    rays[i].tangent.expect("ray tangents are set before slots")
}

/// `Σ c_j q[g_j]` from (slot, factor) parts, dropping exact zeros and merging repeated unknowns.
fn combine(parts: &[(SlotRef, f64)]) -> SlotRef {
    let mut terms: Vec<(usize, f64)> = Vec::with_capacity(4);
    for (s, f) in parts {
        for (g, c) in s.terms() {
            match terms.iter_mut().find(|t| t.0 == g) {
                Some(t) => t.1 += c * f,
                None => terms.push((g, c * f)),
            }
        }
    }
    terms.retain(|t| t.1 != 0.0);
    SlotRef::combination(&terms).unwrap_or_else(|| SlotRef::scaled(parts[0].0.gvec, 0.0))
}

/// The element slot `F · factor · (X_q − X_p)` at node `p`, by the sector's rule; an element
/// edge that is one of the sector's rays gets that ray's tangent alone.
fn gradient_slot(
    geo: &Geometry<'_>,
    p: usize,
    q: usize,
    factor: f64,
    s: &Sector,
    rule: &Rule,
    rays: &[Ray],
) -> Result<SlotRef, GeneralMeshError> {
    let length = (geo.sheet.nodes[q].reference - geo.sheet.nodes[p].reference).norm();
    if let Some(&i) = s.rays.iter().find(|&&i| rays[i].other == q) {
        return Ok(tangent(rays, i).times(factor * length));
    }
    let (xp, xq) = (geo.coords(s.facet, p), geo.coords(s.facet, q));
    let v = [factor * (xq[0] - xp[0]), factor * (xq[1] - xp[1])];
    Ok(match *rule {
        Rule::Interior { gx, gy } => combine(&[(SlotRef::plain(gx), v[0]), (SlotRef::plain(gy), v[1])]),
        Rule::TwoRays { rays: [i, j], inverse: m } => {
            let w = [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]];
            combine(&[(tangent(rays, i), w[0]), (tangent(rays, j), w[1])])
        }
        Rule::Straight { base, s: sb, y, n } => {
            combine(&[(tangent(rays, base), dot2(sb, v)), (SlotRef::plain(y), dot2(n, v))])
        }
    })
}

/// Record every ray of `p` with the sectors beside it (for the crease nodes).
fn record_rays(
    geo: &Geometry<'_>,
    p: usize,
    sectors: &[Sector],
    rules: &[Rule],
    rays: &[Ray],
    out: &mut Vec<RayRecord>,
) {
    for (i, r) in rays.iter().enumerate() {
        let mut sides = Vec::new();
        for (s, rule) in sectors.iter().zip(rules).filter(|(s, _)| s.rays.contains(&i)) {
            let frame = &geo.frames[s.facet];
            let (transverse, transverse_dir) = match *rule {
                Rule::Straight { y, n, .. } => (SlotRef::plain(y), n),
                _ => {
                    let j = *s.rays.iter().find(|&&j| j != i).expect("two rays");
                    (tangent(rays, j), frame.direction(&rays[j].dir))
                }
            };
            sides.push(Side {
                facet: s.facet,
                transverse,
                transverse_dir,
                interior: s.interior,
                axis: frame.direction(&r.dir),
            });
        }
        out.push(RayRecord { node: p, other: r.other, tangent: tangent(rays, i), sides });
    }
}
