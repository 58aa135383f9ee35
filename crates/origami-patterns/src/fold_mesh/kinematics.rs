//! `[pattern] rigid_fold`: the fold angles of a rigid folding of a flat crease pattern that has
//! only M/V assignments, driven by one crease's angle (issue 12, item 8).
//!
//! **Closure.** Around an interior vertex v (every edge there joins two faces and none is a cut)
//! the faces f₀, f₁, …, f_{d−1} follow each other across edges e₀ … e_{d−1}; face f_{k+1} is f_k
//! turned about e_k by its fold angle ρ_k ([`super::rigid_fold`]'s hinge: axis â_k along e_k,
//! valley turning towards the sheet's top). Going once round must give back f₀:
//! `P_v(ρ) = R(â₀, ρ₀) R(â₁, ρ₁) ⋯ R(â_{d−1}, ρ_{d−1}) = I` — the same product the
//! `reference = "fold-angles"` check ([`super::fold_angle_reference`]) closes. Its residual is
//! `r_v = vee(P_v − P_vᵀ) / 2` (= sin θ · axis of P_v, 0 at closure), and with
//! `A_k = R(â₀, ρ₀) ⋯ R(â_{k−1}, ρ_{k−1})`, `∂P_v/∂ρ_k = [A_k â_k]× P_v`, so exactly
//! `∂r_v/∂ρ_k = ½ (tr P_v · I − P_v) A_k â_k` ([`closure`]; finite-difference tested).
//!
//! **Unknowns.** The fold angles of the M and V creases that are in some vertex loop, except the
//! driver (`edge`, held at `angle`). F, U, J and B edges stay at 0. An M or V crease in no loop (e.g.
//! one that cuts a triangle off the boundary) is a free hinge of the mechanism: it takes the
//! driver's magnitude with its own sign.
//!
//! **Solve.** Continuation from flat in steps of at most [`MAX_STEP_DEG`] of the driver angle:
//! the first step starts from every unknown at its assignment's sign × the driver's magnitude
//! (flat is a bifurcation point, where every M/V-consistent and -inconsistent branch meets; the
//! signs pick the branch) — and when that converges onto a branch that folds a crease the wrong
//! way, from the same signs at 4, 1/4, 2 and 1/2 times the magnitude ([`START_SCALES`]: the two
//! branches of a flat-foldable degree-4 vertex fold its other creases by up to several times
//! the driver's angle); later steps start from the extrapolation of the last two solutions. Each step is corrected by
//! damped Gauss–Newton (Levenberg–Marquardt on `JᵀJ + μI`, μ relative to the largest diagonal
//! entry, raised when a step does not reduce ‖r‖) until every `|r_v|` is below
//! [`CLOSURE_RESIDUAL`]; where it does not converge the step is halved, down to [`MIN_STEP_DEG`].
//! With more mechanism freedoms than one (a waterbomb's degree-6 vertex) the damped steps add
//! nothing along the extra freedoms, so the result is the one closest to the symmetric start.
//! After each step every unknown must fold the way its assignment says (or stay within
//! [`SIGN_TOLERANCE`] of flat). What does not close (square twist: its faces must bend) or folds
//! a crease against its assignment is an error naming the vertex or the crease
//! ([`FoldMeshError::NotRigidlyFoldable`], [`FoldMeshError::RigidFoldSign`]).

use super::error::FoldMeshError;
use super::flat_reference;
use super::rigid_fold::{fold_by_angles, hinge_axis, sheet_top, RigidFolding};
use fold_format::{Assignment, Frame};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};

/// Largest step of the driver angle between two corrected states (degrees).
pub const MAX_STEP_DEG: f64 = 5.0;
/// Smallest step before the solve gives up (degrees).
pub const MIN_STEP_DEG: f64 = 1e-3;
/// Every vertex loop's residual |r_v| (≈ its opening angle, radians) must end below this.
pub const CLOSURE_RESIDUAL: f64 = 1e-11;
/// How far (radians) a crease may fold against its assignment and still count as flat.
pub const SIGN_TOLERANCE: f64 = 1e-9;
/// Most unknown fold angles of the dense solve (its normal equations are factorized densely).
pub const MAX_RIGID_FOLD_CREASES: usize = 1000;
/// Magnitudes (× the driver's) of the starts of the first step off flat, tried in turn.
const START_SCALES: [f64; 5] = [1.0, 4.0, 0.25, 2.0, 0.5];
/// Corrector iterations per step.
const MAX_ITERATIONS: usize = 40;

/// The driving crease of a rigid folding: frame edge `edge` (M or V, between two faces) at `angle`
/// (radians, valley positive, 0 < |angle| < π, its sign the assignment's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidFoldDriver {
    /// The edge (frame index).
    pub edge: usize,
    /// Its fold angle (radians).
    pub angle: f64,
}

/// One edge crossed going round a vertex: the edge and its unit axis (flat frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hinge {
    /// Frame edge.
    pub edge: usize,
    /// Axis a positive fold angle turns the next face about.
    pub axis: Unit<Vector3<f64>>,
}

/// The edges crossed going once round an interior vertex, in order.
#[derive(Clone, Debug)]
pub(crate) struct VertexLoop {
    /// The vertex.
    pub vertex: usize,
    /// Its hinges, face f₀ → f₁ → … → f₀.
    pub hinges: Vec<Hinge>,
}

/// The fold angle of every frame edge (radians, valley positive) of the rigid folding of the flat
/// `frame` with `driver` at its angle (see the module docs). `file` names the file in messages.
pub fn rigid_fold_angles(frame: &Frame, file: &str, driver: RigidFoldDriver) -> Result<Vec<f64>, FoldMeshError> {
    check_driver(frame, file, driver)?;
    let flat = flat_reference(frame, file)?;
    let top = sheet_top(frame, file)?;
    let loops = vertex_loops(frame, &flat, &top);
    let sign = |e: usize| if frame.edges()[e].assignment == Assignment::Mountain { -1.0 } else { 1.0 };
    let mut in_loop = vec![false; frame.edges().len()];
    loops.iter().flat_map(|l| &l.hinges).for_each(|h| in_loop[h.edge] = true);
    let moving =
        |e: usize| mountain_or_valley(frame.edges()[e].assignment) && frame.topology().edge_faces(e).len() == 2;
    let unknowns: Vec<usize> =
        (0..frame.edges().len()).filter(|&e| e != driver.edge && moving(e) && in_loop[e]).collect();
    if unknowns.len() > MAX_RIGID_FOLD_CREASES {
        return Err(FoldMeshError::RigidFoldTooLarge {
            file: file.into(),
            creases: unknowns.len(),
            limit: MAX_RIGID_FOLD_CREASES,
        });
    }
    let mut angles = vec![0.0; frame.edges().len()];
    for e in (0..frame.edges().len()).filter(|&e| moving(e) && !in_loop[e]) {
        angles[e] = sign(e) * driver.angle.abs();
    }
    let signs: Vec<f64> = unknowns.iter().map(|&e| sign(e)).collect();
    let solved = Continuation { loops: &loops, unknowns: &unknowns, signs: &signs, driver, base: angles.clone() }
        .run()
        .map_err(|failure| failure.into_error(frame, file, &unknowns))?;
    angles[driver.edge] = driver.angle;
    unknowns.iter().zip(solved.iter()).for_each(|(&e, &x)| angles[e] = x);
    Ok(angles)
}

/// [`rigid_fold_angles`] folded out: the faces placed by those angles ([`fold_by_angles`], with its
/// closure check).
pub fn rigid_fold_reference(frame: &Frame, file: &str, driver: RigidFoldDriver) -> Result<RigidFolding, FoldMeshError> {
    fold_by_angles(frame, file, rigid_fold_angles(frame, file, driver)?)
}

fn mountain_or_valley(a: Assignment) -> bool {
    matches!(a, Assignment::Mountain | Assignment::Valley)
}

fn check_driver(frame: &Frame, file: &str, driver: RigidFoldDriver) -> Result<(), FoldMeshError> {
    let bad = |reason: String| Err(FoldMeshError::RigidFoldDriver { file: file.into(), edge: driver.edge, reason });
    let Some(edge) = frame.edges().get(driver.edge) else {
        return bad(format!("no such edge ({} edges)", frame.edges().len()));
    };
    if !mountain_or_valley(edge.assignment) || frame.topology().edge_faces(driver.edge).len() != 2 {
        return bad(format!(
            "is {} ({:?}); the driver must be an M or V crease between two faces",
            edge.assignment.letter(),
            edge.assignment
        ));
    }
    let a = driver.angle;
    if !(a.is_finite() && a != 0.0 && a.abs() < std::f64::consts::PI) {
        return bad(format!("angle {}° must be finite, non-zero and within (-180°, 180°)", a.to_degrees()));
    }
    let valley = edge.assignment == Assignment::Valley;
    if valley != (a > 0.0) {
        let (what, sign) = if valley { ("a valley", "positive") } else { ("a mountain", "negative") };
        return bad(format!("is {what}: its fold angle is {sign} (valley +, mountain −), not {}°", a.to_degrees()));
    }
    Ok(())
}

/// Every interior vertex's loop that crosses at least one M or V crease.
pub(crate) fn vertex_loops(frame: &Frame, flat: &[[f64; 3]], top: &Vector3<f64>) -> Vec<VertexLoop> {
    (0..frame.vertices().len())
        .filter_map(|v| {
            let walk = walk_round(frame, v)?;
            let hinges: Vec<Hinge> = walk
                .into_iter()
                .map(|(edge, g)| Hinge { edge, axis: hinge_axis(frame, flat, top, edge, g).1 })
                .collect();
            hinges
                .iter()
                .any(|h| mountain_or_valley(frame.edges()[h.edge].assignment))
                .then_some(VertexLoop { vertex: v, hinges })
        })
        .collect()
}

/// The (edge, face entered) pairs going once round vertex `v`, or `None` when `v` is on the
/// boundary, on a cut, or its faces do not form one fan.
fn walk_round(frame: &Frame, v: usize) -> Option<Vec<(usize, usize)>> {
    let topology = frame.topology();
    let faces = topology.vertex_faces(v);
    let sides_at = |f: usize| {
        let face = &frame.faces()[f];
        let k = face.iter().position(|&x| x == v)?;
        let edges = topology.face_edges(f);
        Some((edges[(k + face.len() - 1) % face.len()], edges[k]))
    };
    let first = *faces.first()?;
    let (mut leave, mut f) = (sides_at(first)?.1, first);
    let mut walk = Vec::with_capacity(faces.len());
    loop {
        let along = topology.edge_faces(leave);
        if along.len() != 2 || frame.edges()[leave].assignment == Assignment::Cut {
            return None;
        }
        let g = if along[0].face == f { along[1].face } else { along[0].face };
        walk.push((leave, g));
        if g == first {
            return (walk.len() == faces.len()).then_some(walk);
        }
        if walk.len() >= faces.len() {
            return None;
        }
        let (a, b) = sides_at(g)?;
        leave = if a == leave { b } else { a };
        f = g;
    }
}

/// Residual `r_v` of a loop at `angles` (per frame edge) and, into `jacobian` (one column per
/// hinge, in hinge order), `∂r_v/∂ρ_k` (module docs).
pub(crate) fn closure(l: &VertexLoop, angles: &[f64], jacobian: &mut Vec<Vector3<f64>>) -> Vector3<f64> {
    jacobian.clear();
    let mut product = Matrix3::identity();
    for h in &l.hinges {
        jacobian.push(product * h.axis.into_inner());
        product *= Rotation3::from_axis_angle(&h.axis, angles[h.edge]).into_inner();
    }
    let map = (Matrix3::identity() * product.trace() - product) * 0.5;
    jacobian.iter_mut().for_each(|c| *c = map * *c);
    let skew = product - product.transpose();
    Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]) * 0.5
}

/// Why a continuation stopped: the worst loop at the last driver angle tried, or a crease
/// (index into the unknowns) folding against its assignment.
enum Failure {
    Open { vertex: usize, residual: f64, reached: f64, tried: f64 },
    Sign { unknown: usize, angle: f64, at: f64 },
}

impl Failure {
    fn into_error(self, frame: &Frame, file: &str, unknowns: &[usize]) -> FoldMeshError {
        match self {
            Failure::Open { vertex, residual, reached, tried } => FoldMeshError::NotRigidlyFoldable {
                file: file.into(),
                vertex,
                residual,
                reached: reached.to_degrees(),
                tried: tried.to_degrees(),
            },
            Failure::Sign { unknown, angle, at } => FoldMeshError::RigidFoldSign {
                file: file.into(),
                edge: unknowns[unknown],
                vertices: frame.edges()[unknowns[unknown]].vertices,
                angle: angle.to_degrees(),
                at: at.to_degrees(),
            },
        }
    }
}

/// The continuation of the module docs over one pattern's loops.
struct Continuation<'a> {
    loops: &'a [VertexLoop],
    unknowns: &'a [usize],
    signs: &'a [f64],
    driver: RigidFoldDriver,
    /// Fold angle of every edge that is not an unknown, driver excluded (free hinges, zeros).
    base: Vec<f64>,
}

impl Continuation<'_> {
    fn run(&self) -> Result<DVector<f64>, Failure> {
        let target = self.driver.angle;
        let (mut t, mut x) = (0.0, DVector::zeros(self.unknowns.len()));
        let mut previous: Option<(f64, DVector<f64>)> = None;
        let mut step = target.signum() * MAX_STEP_DEG.to_radians().min(target.abs());
        while t != target {
            let next = if (target - (t + step)) * target.signum() <= 0.0 { target } else { t + step };
            let result = match &previous {
                None => self.first_step(next),
                Some((t0, x0)) => self.correct(next, &x + (&x - x0) * ((next - t) / (t - t0))).map_err(Err),
            };
            match result.and_then(|y| self.wrong_sign(&y, next).map_or(Ok(y), |f| Err(Ok(f)))) {
                Ok(y) => {
                    previous = Some((t, std::mem::replace(&mut x, y)));
                    t = next;
                    step = target.signum() * MAX_STEP_DEG.to_radians().min((2.0 * step).abs());
                }
                Err(Ok(sign)) => return Err(sign),
                Err(Err((vertex, residual))) => {
                    step *= 0.5;
                    if step.abs() < MIN_STEP_DEG.to_radians() {
                        return Err(Failure::Open { vertex, residual, reached: t, tried: next });
                    }
                }
            }
        }
        Ok(x)
    }

    /// The first step off flat, to driver angle `t`: from every unknown at its sign × |t| × each of
    /// [`START_SCALES`] in turn (flat-foldable degree-4 vertices have branches whose creases fold
    /// up to several times the driver's angle), the first closure that folds every crease its
    /// assignment's way; else the wrong-sign one found, or the worst loop of the last start.
    fn first_step(&self, t: f64) -> Result<DVector<f64>, Result<Failure, (usize, f64)>> {
        let mut outcome = Err(Err((usize::MAX, f64::INFINITY)));
        for scale in START_SCALES {
            let start = DVector::from_iterator(self.signs.len(), self.signs.iter().map(|s| s * scale * t.abs()));
            match self.correct(t, start) {
                Ok(y) => match self.wrong_sign(&y, t) {
                    None => return Ok(y),
                    Some(f) => outcome = Err(Ok(f)),
                },
                Err(open) if outcome.as_ref().is_err_and(|o| o.is_err()) => outcome = Err(Err(open)),
                Err(_) => {}
            }
        }
        outcome
    }

    /// The first unknown of `y` (driver at `t`) that folds against its assignment.
    fn wrong_sign(&self, y: &DVector<f64>, t: f64) -> Option<Failure> {
        (0..y.len()).find(|&k| self.signs[k] * y[k] < -SIGN_TOLERANCE).map(|k| Failure::Sign {
            unknown: k,
            angle: y[k],
            at: t,
        })
    }

    /// All edge angles with the driver at `t` and the unknowns at `x`.
    fn angles(&self, t: f64, x: &DVector<f64>) -> Vec<f64> {
        let mut angles = self.base.clone();
        angles[self.driver.edge] = t;
        self.unknowns.iter().zip(x.iter()).for_each(|(&e, &v)| angles[e] = v);
        angles
    }

    /// Residuals (3 per loop) and the dense Jacobian over the unknowns.
    fn linearize(&self, t: f64, x: &DVector<f64>, column: &[Option<usize>]) -> (DVector<f64>, DMatrix<f64>) {
        let angles = self.angles(t, x);
        let mut r = DVector::zeros(3 * self.loops.len());
        let mut jac = DMatrix::zeros(3 * self.loops.len(), self.unknowns.len());
        let mut cols = Vec::new();
        for (i, l) in self.loops.iter().enumerate() {
            r.fixed_rows_mut::<3>(3 * i).copy_from(&closure(l, &angles, &mut cols));
            for (h, c) in l.hinges.iter().zip(&cols) {
                if let Some(j) = column[h.edge] {
                    let mut col = jac.fixed_view_mut::<3, 1>(3 * i, j);
                    col += c;
                }
            }
        }
        (r, jac)
    }

    /// Damped Gauss–Newton from `x` with the driver at `t`: the converged unknowns, or the worst
    /// loop `(vertex, |r_v|)` of the best iterate.
    fn correct(&self, t: f64, mut x: DVector<f64>) -> Result<DVector<f64>, (usize, f64)> {
        let mut column = vec![None; self.base.len()];
        self.unknowns.iter().enumerate().for_each(|(j, &e)| column[e] = Some(j));
        let (mut r, mut jac) = self.linearize(t, &x, &column);
        let mut mu = 1e-10;
        for _ in 0..MAX_ITERATIONS {
            if self.worst(&r).1 < CLOSURE_RESIDUAL {
                return Ok(x);
            }
            let jt = jac.transpose();
            let mut normal = &jt * &jac;
            let scale = normal.diagonal().max().max(1.0);
            (0..normal.nrows()).for_each(|i| normal[(i, i)] += mu * scale);
            let Some(chol) = normal.cholesky() else {
                mu *= 100.0;
                continue;
            };
            let trial = &x - chol.solve(&(&jt * &r));
            let (r_trial, jac_trial) = self.linearize(t, &trial, &column);
            if r_trial.norm() < r.norm() && trial.iter().all(|v| v.is_finite()) {
                (x, r, jac) = (trial, r_trial, jac_trial);
                mu = (mu * 0.1).max(1e-14);
            } else {
                mu *= 100.0;
            }
        }
        let (vertex, residual) = self.worst(&r);
        if residual < CLOSURE_RESIDUAL {
            Ok(x)
        } else {
            Err((vertex, residual))
        }
    }

    /// The loop with the largest |r_v|: its vertex and |r_v|.
    fn worst(&self, r: &DVector<f64>) -> (usize, f64) {
        self.loops
            .iter()
            .enumerate()
            .map(|(i, l)| (l.vertex, r.fixed_rows::<3>(3 * i).norm()))
            .fold((usize::MAX, 0.0), |best, c| if c.1 > best.1 || c.1.is_nan() { c } else { best })
    }
}
