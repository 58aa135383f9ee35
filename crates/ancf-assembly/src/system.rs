//! The assembled system: free unknowns, the fixed sparse pattern, constant mass, and the parallel
//! evaluation of generalized force and tangents.

use crate::connector::{ConnectorEnergy, ConnectorOutput};
use crate::dof::GvecKind;
use crate::local_map::{gather, LocalMap, NONE};
use crate::model::{FixedValue, Model};
use crate::AssemblyError;
use ancf_element::{ElasticEnergy, Vec3};
use rayon::prelude::*;

/// Elements evaluated in parallel between two serial scatter passes. Large enough to amortise
/// rayon's scheduling, small enough to keep the local buffers (≈ 11 kB per plate) in cache.
const CHUNK: usize = 256;
/// Below this many elements in a chunk, waking rayon's workers costs more than it saves (an
/// 8-element fold evaluates in ~30 µs serially); such chunks run on the calling thread.
const PARALLEL_MIN: usize = 32;

/// Local buffers of one element or connector evaluation (reused across calls: no allocation).
#[derive(Default)]
struct Local {
    e: Vec<Vec3>,
    v: Vec<Vec3>,
    f: Vec<Vec3>,
    k: Vec<f64>,
    c: Vec<f64>,
    energy: ElasticEnergy,
    connector: ConnectorEnergy,
}

impl Local {
    fn reserve(&mut self, slots: usize) {
        if self.e.len() < slots {
            self.e.resize(slots, Vec3::zeros());
            self.v.resize(slots, Vec3::zeros());
            self.f.resize(slots, Vec3::zeros());
            self.k.resize(9 * slots * slots, 0.0);
            self.c.resize(9 * slots * slots, 0.0);
        }
    }
}

/// Mutable scratch of a [`System`]: the full state and the per-chunk local buffers.
pub struct Workspace {
    q: Vec<Vec3>,
    v: Vec<Vec3>,
    locals: Vec<Local>,
    /// Evaluate elements and connectors in parallel (rayon). Serial and parallel give identical
    /// numbers: the scatter is serial and in element order either way.
    pub parallel: bool,
}

/// What an evaluation writes.
pub struct Output<'a> {
    /// Generalized force `Q(q, q̇, t)` on the free DOF (overwritten).
    pub force: &'a mut [f64],
    /// `K = −∂Q/∂q` values on the pattern, if wanted (overwritten).
    pub stiffness: Option<&'a mut [f64]>,
    /// `C = −∂Q/∂q̇` values on the pattern, if wanted (overwritten).
    pub damping: Option<&'a mut [f64]>,
}

/// Runs `work` on every element, `locals.len()` elements at a time — in parallel with rayon when
/// `parallel` and the chunk holds at least `PARALLEL_MIN` of them — and after each chunk calls
/// `scatter(local, element index)` serially in element order, so parallel and serial results are
/// bitwise identical.
fn for_each_element_chunk<W, S>(
    elements: &[crate::ModelElement],
    locals: &mut [Local],
    parallel: bool,
    work: W,
    mut scatter: S,
) where
    W: Fn((&mut Local, &crate::ModelElement)) + Sync + Send,
    S: FnMut(&Local, usize),
{
    for start in (0..elements.len()).step_by(locals.len()) {
        let end = (start + locals.len()).min(elements.len());
        if parallel && end - start >= PARALLEL_MIN {
            locals[..end - start].par_iter_mut().zip(elements[start..end].par_iter()).for_each(&work);
        } else {
            locals[..end - start].iter_mut().zip(elements[start..end].iter()).for_each(&work);
        }
        for (local, ei) in locals.iter().zip(start..end) {
            scatter(local, ei);
        }
    }
}

/// Energy of the current state, split by component (design note §7.1 energy balance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyReport {
    /// `½ q̇ᵀ M q̇` from the element masses and point masses.
    pub kinetic: f64,
    /// Membrane energy of the elements.
    pub membrane: f64,
    /// Bending energy of the elements.
    pub bending: f64,
    /// Potential energy stored in connectors (crease springs).
    pub connector_potential: f64,
    /// Gravity potential relative to the reference state.
    pub gravity_potential: f64,
    /// Power dissipated by connector dampers.
    pub dissipated_power: f64,
    /// Power delivered by actuators, applied moments and point forces.
    pub external_power: f64,
}

/// The assembled model (see the crate docs for the DOF scheme).
pub struct System {
    model: Model,
    dof_index: Vec<[u32; 3]>,
    free: usize,
    fixed: Vec<(usize, usize, FixedValue)>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    element_maps: Vec<LocalMap>,
    element_mass: Vec<Box<[f64]>>,
    connector_maps: Vec<LocalMap>,
    mass: Vec<f64>,
    gravity_free: Vec<f64>,
    gravity_full: Vec<Vec3>,
    prescribed_coupling: Vec<(usize, usize, usize, f64)>,
    dof_scale: Vec<f64>,
    effects: Vec<String>,
}

impl System {
    /// Number the free DOF, build the sparse pattern and scatter maps once, assemble the constant
    /// mass matrix and gravity load.
    pub fn new(model: Model) -> Result<Self, AssemblyError> {
        let ng = model.gvecs.len();
        if ng == 0 {
            return Err(AssemblyError::InvalidMesh("the model has no unknowns".into()));
        }
        let mut fixed_mask = vec![[false; 3]; ng];
        let mut fixed = Vec::new();
        for (g, mask, value) in &model.fixed {
            for c in 0..3 {
                if mask[c] && !fixed_mask[*g][c] {
                    fixed_mask[*g][c] = true;
                    fixed.push((*g, c, value.clone()));
                }
            }
        }
        let mut dof_index = vec![[NONE; 3]; ng];
        let mut free = 0usize;
        for g in 0..ng {
            for c in 0..3 {
                if !fixed_mask[g][c] {
                    dof_index[g][c] = free as u32;
                    free += 1;
                }
            }
        }
        if free == 0 {
            return Err(AssemblyError::InvalidMesh("every DOF is fixed: nothing to solve".into()));
        }
        if free >= NONE as usize {
            return Err(AssemblyError::InvalidMesh(format!("{free} DOF exceed the supported size")));
        }
        // Sparse pattern: every pair of free DOF that share an element or a connector; point
        // masses sit on position diagonals.
        let mut columns: Vec<Vec<usize>> = vec![Vec::new(); free];
        let mut element_maps: Vec<LocalMap> =
            model.elements.iter().map(|e| LocalMap::new(&dof_index, &e.slots)).collect();
        let mut connector_maps: Vec<LocalMap> =
            model.connectors.iter().map(|c| LocalMap::new(&dof_index, c.slots())).collect();
        for rows in element_maps.iter().chain(&connector_maps).map(LocalMap::rows) {
            for &j in rows.iter().filter(|&&j| j != NONE) {
                columns[j as usize].extend(rows.iter().filter(|&&i| i != NONE).map(|&i| i as usize));
            }
        }
        for j in 0..free {
            columns[j].push(j); // diagonal always present (point masses, regularity checks)
            columns[j].sort_unstable();
            columns[j].dedup();
        }
        let mut col_ptr = Vec::with_capacity(free + 1);
        col_ptr.push(0);
        for col in &columns {
            col_ptr.push(col_ptr.last().copied().unwrap_or(0) + col.len());
        }
        let row_idx: Vec<usize> = columns.into_iter().flatten().collect();
        let find = |i: u32, j: u32| -> u32 {
            if i == NONE || j == NONE {
                return NONE;
            }
            let (lo, hi) = (col_ptr[j as usize], col_ptr[j as usize + 1]);
            match row_idx[lo..hi].binary_search(&(i as usize)) {
                Ok(p) => (lo + p) as u32,
                Err(_) => NONE,
            }
        };
        for map in element_maps.iter_mut().chain(connector_maps.iter_mut()) {
            map.set_scatter(find);
        }

        // Constant mass (seed Eq. 5) and body-force weights.
        let mut mass = vec![0.0; row_idx.len()];
        let mut element_mass = Vec::with_capacity(model.elements.len());
        let mut gravity_full = vec![Vec3::zeros(); ng];
        let mut prescribed_coupling = Vec::new();
        let prescribed: Vec<Option<usize>> = {
            let mut p = vec![None; 3 * ng];
            for (k, (g, c, v)) in fixed.iter().enumerate() {
                if matches!(v, FixedValue::Prescribed(_)) {
                    p[3 * g + c] = Some(k);
                }
            }
            p
        };
        let mut weights = Vec::new();
        for (ei, el) in model.elements.iter().enumerate() {
            let n = el.element.slot_count();
            let mut m = vec![0.0; n * n];
            el.element.mass_matrix(&mut m);
            let map = &element_maps[ei];
            let rows = map.rows();
            // M = Gᵀ (m ⊗ I₃) G, term by term (one term per slot on parallelogram sheets).
            for tk in 0..map.term_count() {
                let (k, _, ck) = map.term(tk);
                for tl in 0..map.term_count() {
                    let (l, g, cl) = map.term(tl);
                    let w = ck * cl * m[k * n + l];
                    for c in 0..3 {
                        let (i, j) = (3 * tk + c, 3 * tl + c);
                        let idx = map.position(i, j);
                        if idx != NONE {
                            mass[idx as usize] += w;
                        } else if rows[i] != NONE && prescribed[3 * g + c].is_some() {
                            prescribed_coupling.push((rows[i] as usize, g, c, w));
                        }
                    }
                }
            }
            if let Some(g) = model.gravity {
                weights.resize(n, 0.0);
                el.element.body_force_weights(&mut weights);
                for t in 0..map.term_count() {
                    let (k, gv, c) = map.term(t);
                    gravity_full[gv] += c * weights[k] * g;
                }
            }
            element_mass.push(m.into_boxed_slice());
        }
        for &(node, m) in &model.point_masses {
            let g = model.nodes[node].position;
            for c in 0..3 {
                let i = dof_index[g][c];
                if i != NONE {
                    mass[find(i, i) as usize] += m;
                }
            }
            if let Some(grav) = model.gravity {
                gravity_full[g] += m * grav;
            }
        }
        let mut gravity_free = vec![0.0; free];
        for g in 0..ng {
            for c in 0..3 {
                if dof_index[g][c] != NONE {
                    gravity_free[dof_index[g][c] as usize] = gravity_full[g][c];
                }
            }
        }
        let length_scale = model
            .nodes
            .iter()
            .map(|n| (n.reference - model.nodes[0].reference).amax())
            .fold(0.0_f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut dof_scale = vec![1.0; free];
        for g in 0..ng {
            for c in 0..3 {
                if dof_index[g][c] != NONE && model.gvecs[g].kind == GvecKind::Position {
                    dof_scale[dof_index[g][c] as usize] = length_scale;
                }
            }
        }
        let mut effects = vec![format!("elastic elements ({})", model.elements.len())];
        if !model.connectors.is_empty() {
            effects.push(format!(
                "connectors ({}, of which {} crease TSDAs)",
                model.connectors.len(),
                model.crease_connectors.len()
            ));
        }
        if model.gravity.is_some() {
            effects.push("gravity".into());
        }
        if !model.point_masses.is_empty() {
            effects.push(format!("point masses ({})", model.point_masses.len()));
        }
        if !model.point_forces.is_empty() {
            effects.push(format!("point forces ({})", model.point_forces.len()));
        }
        if fixed.iter().any(|f| matches!(f.2, FixedValue::Prescribed(_))) {
            effects.push("prescribed motion".into());
        }
        Ok(System {
            model,
            dof_index,
            free,
            fixed,
            col_ptr,
            row_idx,
            element_maps,
            element_mass,
            connector_maps,
            mass,
            gravity_free,
            gravity_full,
            prescribed_coupling,
            dof_scale,
            effects,
        })
    }

    fn gravity_factor(&self, t: f64) -> f64 {
        self.model.gravity_factor.as_ref().map_or(1.0, |f| f(t))
    }

    /// A workspace sized for this system (allocates once).
    pub fn workspace(&self) -> Workspace {
        let ng = self.model.gvecs.len();
        let chunk = CHUNK.min(self.model.elements.len().max(self.model.connectors.len()).max(1));
        let mut locals: Vec<Local> = (0..chunk).map(|_| Local::default()).collect();
        let max_slots = self
            .model
            .elements
            .iter()
            .map(|e| e.slots.len())
            .chain(self.model.connectors.iter().map(|c| c.slots().len()))
            .max()
            .unwrap_or(1);
        for l in &mut locals {
            l.reserve(max_slots);
        }
        Workspace { q: vec![Vec3::zeros(); ng], v: vec![Vec3::zeros(); ng], locals, parallel: true }
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// Number of free scalar DOF.
    pub fn dof_free(&self) -> usize {
        self.free
    }
    /// Number of scalar DOF before supports.
    pub fn dof_total(&self) -> usize {
        3 * self.model.gvecs.len()
    }
    /// Column pointers of the CSC pattern shared by M, K and C.
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices (sorted within each column) of the CSC pattern.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// Constant mass matrix values on the pattern.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
    /// Characteristic magnitude of a free DOF (sheet size for positions, 1 for gradients).
    pub fn dof_scale(&self, dof: usize) -> f64 {
        self.dof_scale[dof]
    }
    /// The contributions this system evaluates (for the run summary).
    pub fn effects(&self) -> &[String] {
        &self.effects
    }
    /// Free DOF index of component `c` of unknown `g`, if free.
    pub fn free_index(&self, g: usize, c: usize) -> Option<usize> {
        let i = self.dof_index[g][c];
        (i != NONE).then_some(i as usize)
    }

    /// Describe a free DOF in model terms (node, unknown kind, component, an element using it).
    pub fn describe_dof(&self, dof: usize) -> String {
        for (g, idx) in self.dof_index.iter().enumerate() {
            if let Some(c) = idx.iter().position(|&i| i as usize == dof) {
                let gv = &self.model.gvecs[g];
                let comp = ["x", "y", "z"][c];
                let node = gv.node.map_or("no node".to_string(), |n| match self.model.nodes[n].flat {
                    Some(p) => format!("node {n} (flat {:.4}, {:.4})", p[0], p[1]),
                    None => format!("node {n}"),
                });
                let element = self.model.elements.iter().position(|e| e.slots.iter().any(|s| s.uses(g)));
                let element = element.map_or(String::new(), |e| format!(", element {e}"));
                let kind = match &gv.kind {
                    GvecKind::Position => "position".to_string(),
                    GvecKind::FacetGradient { facet, .. } => format!("gradient of facet {facet}"),
                    GvecKind::CreaseTangent { segment } => format!("crease tangent of segment {segment}"),
                    GvecKind::Other => "user unknown".to_string(),
                };
                return format!("{kind} {comp} of {node}{element}");
            }
        }
        format!("dof {dof}")
    }

    /// Free-DOF vector of the reference state (the stress-free configuration).
    pub fn reference_free(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.free];
        for (g, gv) in self.model.gvecs.iter().enumerate() {
            for c in 0..3 {
                if let Some(i) = self.free_index(g, c) {
                    q[i] = gv.reference[c];
                }
            }
        }
        q
    }

    /// Fill the workspace's full state from free-DOF values and the supports at time `t`.
    pub fn expand(&self, ws: &mut Workspace, q: &[f64], v: &[f64], t: f64) {
        for (g, idx) in self.dof_index.iter().enumerate() {
            for c in 0..3 {
                if idx[c] != NONE {
                    ws.q[g][c] = q[idx[c] as usize];
                    ws.v[g][c] = v[idx[c] as usize];
                }
            }
        }
        for (g, c, value) in &self.fixed {
            match value {
                FixedValue::Reference => {
                    ws.q[*g][*c] = self.model.gvecs[*g].reference[*c];
                    ws.v[*g][*c] = 0.0;
                }
                FixedValue::Prescribed(m) => {
                    ws.q[*g][*c] = m.position(t)[*c];
                    ws.v[*g][*c] = m.velocity(t)[*c];
                }
            }
        }
    }

    /// Full state (every unknown) held by the workspace after [`System::expand`] or an evaluation.
    pub fn full_state<'w>(&self, ws: &'w Workspace) -> &'w [Vec3] {
        &ws.q
    }

    /// Generalized force `Q(q, q̇, t)` and, if buffers are given, the tangents `K = −∂Q/∂q`,
    /// `C = −∂Q/∂q̇`, all on the free DOF. Allocates nothing.
    pub fn evaluate(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        v: &[f64],
        t: f64,
        out: Output<'_>,
    ) -> Result<(), AssemblyError> {
        self.expand(ws, q, v, t);
        let Output { force, mut stiffness, mut damping } = out;
        force.fill(0.0);
        if let Some(k) = stiffness.as_deref_mut() {
            k.fill(0.0);
        }
        if let Some(c) = damping.as_deref_mut() {
            c.fill(0.0);
        }
        let want_k = stiffness.is_some();
        let Workspace { q: full_q, v: full_v, locals, parallel } = ws;
        let (full_q, full_v) = (&*full_q, &*full_v);
        // Elements: ∂U/∂e computed in parallel, scattered serially in element order.
        let elements = &self.model.elements;
        let work = |(local, el): (&mut Local, &crate::ModelElement)| {
            let n = el.slots.len();
            gather(&el.slots, full_q, &mut local.e[..n]);
            if want_k {
                el.element.internal_force_and_tangent(&local.e[..n], &mut local.f[..n], &mut local.k[..9 * n * n]);
            } else {
                el.element.internal_force(&local.e[..n], &mut local.f[..n]);
            }
        };
        for_each_element_chunk(elements, locals, *parallel, work, |local, ei| {
            let map = &self.element_maps[ei];
            map.scatter_force(force, &local.f, -1.0);
            if let Some(kv) = stiffness.as_deref_mut() {
                map.scatter_matrix(kv, &local.k, elements[ei].slots.len());
            }
        });
        // Connectors: Q directly (serial: they are cheap next to the plates).
        let local = &mut locals[0];
        for (ci, con) in self.model.connectors.iter().enumerate() {
            let slots = con.slots();
            let n = slots.len();
            gather(slots, full_q, &mut local.e[..n]);
            gather(slots, full_v, &mut local.v[..n]);
            let out = ConnectorOutput {
                force: &mut local.f[..n],
                stiffness: if want_k { Some(&mut local.k[..9 * n * n]) } else { None },
                damping: if damping.is_some() { Some(&mut local.c[..9 * n * n]) } else { None },
            };
            con.evaluate(&local.e[..n], &local.v[..n], t, out).map_err(|e| AssemblyError::Connector {
                connector: ci,
                time: t,
                message: e.0,
            })?;
            let map = &self.connector_maps[ci];
            map.scatter_force(force, &local.f, 1.0);
            for (values, src) in [(stiffness.as_deref_mut(), &local.k), (damping.as_deref_mut(), &local.c)] {
                if let Some(values) = values {
                    map.scatter_matrix(values, src, n);
                }
            }
        }
        if self.model.gravity.is_some() {
            let factor = self.gravity_factor(t);
            for (f, g) in force.iter_mut().zip(&self.gravity_free) {
                *f += factor * g;
            }
        }
        for (node, history) in &self.model.point_forces {
            let fv = history(t);
            let g = self.model.nodes[*node].position;
            for c in 0..3 {
                if let Some(i) = self.free_index(g, c) {
                    force[i] += fv[c];
                }
            }
        }
        for &(row, g, c, m) in &self.prescribed_coupling {
            if let Some(FixedValue::Prescribed(motion)) = self.fixed.iter().find(|f| f.0 == g && f.1 == c).map(|f| &f.2)
            {
                force[row] -= m * motion.acceleration(t)[c];
            }
        }
        Ok(())
    }

    /// Passes an accepted state to every connector ([`Connector::accept`](crate::Connector::accept):
    /// a crease's turn count). Allocates nothing.
    pub fn accept_state(&self, ws: &mut Workspace, q: &[f64], v: &[f64], t: f64) {
        self.expand(ws, q, v, t);
        let Workspace { q: full_q, locals, .. } = ws;
        let local = &mut locals[0];
        for con in &self.model.connectors {
            let slots = con.slots();
            gather(slots, full_q, &mut local.e[..slots.len()]);
            con.accept(&local.e[..slots.len()]);
        }
    }

    /// The conservative part of the force and its potential (for energy-conserving integration):
    /// writes `Q_c = −∂V/∂q` on the free DOF into `force` and returns
    /// `V = Σ elastic energy + Σ connector potentials + gravity potential` (the same terms as
    /// [`System::energy`] reports). Dampers, actuators, applied moments and point forces are the
    /// non-conservative rest. Allocates nothing.
    ///
    /// # Errors
    /// [`AssemblyError::NoPotential`] if the model is not autonomous (prescribed motion, a gravity
    /// factor history) or a connector does not know its potential;
    /// [`AssemblyError::ConnectorPotential`] if a connector cannot be evaluated.
    pub fn potential(&self, ws: &mut Workspace, q: &[f64], force: &mut [f64]) -> Result<f64, AssemblyError> {
        if self.model.gravity_factor.is_some() {
            return Err(AssemblyError::NoPotential("gravity follows a load-factor history".into()));
        }
        if let Some((g, _, _)) = self.fixed.iter().find(|f| matches!(f.2, FixedValue::Prescribed(_))) {
            let what = self.model.gvecs[*g].node.map_or(format!("unknown {g}"), |n| format!("node {n}"));
            return Err(AssemblyError::NoPotential(format!("{what} follows a prescribed motion")));
        }
        // Velocities do not enter: expand with the free DOF as positions and zero rates.
        self.expand_positions(ws, q);
        force.fill(0.0);
        let mut potential = 0.0;
        let Workspace { q: full_q, locals, parallel, .. } = ws;
        let full_q = &*full_q;
        let elements = &self.model.elements;
        let work = |(local, el): (&mut Local, &crate::ModelElement)| {
            let n = el.slots.len();
            gather(&el.slots, full_q, &mut local.e[..n]);
            local.energy = el.element.energy(&local.e[..n]);
            el.element.internal_force(&local.e[..n], &mut local.f[..n]);
        };
        for_each_element_chunk(elements, locals, *parallel, work, |local, ei| {
            potential += local.energy.membrane + local.energy.bending;
            self.element_maps[ei].scatter_force(force, &local.f, -1.0);
        });
        let local = &mut locals[0];
        for (ci, con) in self.model.connectors.iter().enumerate() {
            let slots = con.slots();
            let n = slots.len();
            gather(slots, full_q, &mut local.e[..n]);
            let v = con
                .conservative(&local.e[..n], &mut local.f[..n])
                .map_err(|e| AssemblyError::ConnectorPotential { connector: ci, message: e.0 })?
                .ok_or_else(|| AssemblyError::NoPotential(format!("connector {ci} does not provide its potential")))?;
            potential += v;
            self.connector_maps[ci].scatter_force(force, &local.f, 1.0);
        }
        if self.model.gravity.is_some() {
            for (f, g) in force.iter_mut().zip(&self.gravity_free) {
                *f += g;
            }
            for (g, f) in self.gravity_full.iter().enumerate() {
                potential -= f.dot(&(full_q[g] - self.model.gvecs[g].reference));
            }
        }
        Ok(potential)
    }

    /// Positions of the full state from the free DOF (fixed unknowns at their reference values;
    /// only for models without prescribed motion).
    fn expand_positions(&self, ws: &mut Workspace, q: &[f64]) {
        for (g, idx) in self.dof_index.iter().enumerate() {
            for c in 0..3 {
                if idx[c] != NONE {
                    ws.q[g][c] = q[idx[c] as usize];
                }
            }
        }
        for (g, c, value) in &self.fixed {
            if let FixedValue::Reference = value {
                ws.q[*g][*c] = self.model.gvecs[*g].reference[*c];
            }
        }
    }

    /// Energy split and powers at a state (computed from the elements, connectors and masses, not
    /// from the integrator, so that an energy balance can check the integrator).
    pub fn energy(&self, ws: &mut Workspace, q: &[f64], v: &[f64], t: f64) -> Result<EnergyReport, AssemblyError> {
        self.expand(ws, q, v, t);
        let mut report = EnergyReport::default();
        let local = &mut ws.locals[0];
        for (ei, el) in self.model.elements.iter().enumerate() {
            let n = el.slots.len();
            gather(&el.slots, &ws.q, &mut local.e[..n]);
            gather(&el.slots, &ws.v, &mut local.v[..n]);
            local.energy = el.element.energy(&local.e[..n]);
            report.membrane += local.energy.membrane;
            report.bending += local.energy.bending;
            let m = &self.element_mass[ei];
            for k in 0..n {
                for l in 0..n {
                    report.kinetic += 0.5 * m[k * n + l] * local.v[k].dot(&local.v[l]);
                }
            }
        }
        for &(node, m) in &self.model.point_masses {
            report.kinetic += 0.5 * m * ws.v[self.model.nodes[node].position].norm_squared();
        }
        for (ci, con) in self.model.connectors.iter().enumerate() {
            let slots = con.slots();
            let n = slots.len();
            gather(slots, &ws.q, &mut local.e[..n]);
            gather(slots, &ws.v, &mut local.v[..n]);
            let out = ConnectorOutput { force: &mut local.f[..n], stiffness: None, damping: None };
            local.connector = con
                .evaluate(&local.e[..n], &local.v[..n], t, out)
                .map_err(|e| AssemblyError::Connector { connector: ci, time: t, message: e.0 })?;
            report.connector_potential += local.connector.potential;
            report.dissipated_power += local.connector.dissipated_power;
            report.external_power += local.connector.actuator_power;
        }
        let factor = self.gravity_factor(t);
        for (g, f) in self.gravity_full.iter().enumerate() {
            report.gravity_potential -= factor * f.dot(&(ws.q[g] - self.model.gvecs[g].reference));
        }
        for (node, history) in &self.model.point_forces {
            report.external_power += history(t).dot(&ws.v[self.model.nodes[*node].position]);
        }
        Ok(report)
    }

    /// Elastic energy of every element at a full state (for output fields).
    pub fn element_energies(&self, full_state: &[Vec3], ws: &mut Workspace, out: &mut Vec<ElasticEnergy>) {
        out.clear();
        let local = &mut ws.locals[0];
        for el in &self.model.elements {
            let n = el.slots.len();
            gather(&el.slots, full_state, &mut local.e[..n]);
            out.push(el.element.energy(&local.e[..n]));
        }
    }

    /// Current position of a material point of an element (`local ∈ [0,1]²`), from a full state.
    pub fn material_point(&self, full_state: &[Vec3], element: usize, local: [f64; 2]) -> Option<Vec3> {
        let el = self.model.elements.get(element)?;
        let e: Vec<Vec3> = el.slots.iter().map(|s| s.value(full_state)).collect();
        Some(el.element.position(&e, local))
    }

    /// Fold angle of every crease TSDA (in [`Model::crease_connectors`] order) from a full state.
    pub fn fold_angles(&self, full_state: &[Vec3], out: &mut Vec<f64>) {
        out.clear();
        for &(ci, _) in &self.model.crease_connectors {
            let con = &self.model.connectors[ci];
            let e = con.slots().iter().map(|s| s.value(full_state));
            let e: [Vec3; 3] = {
                let mut a = [Vec3::zeros(); 3];
                for (d, x) in a.iter_mut().zip(e) {
                    *d = x;
                }
                a
            };
            out.push(con.fold_angle(&e).unwrap_or(f64::NAN));
        }
    }
}
