//! The assembled system: free unknowns, the fixed sparse pattern, constant mass, and the parallel
//! evaluation of generalized force and tangents.
//!
//! [`System::new`] runs once, in this order: the free-DOF numbering (`dof_map`), each element's
//! and connector's term-by-term map onto it ([`crate::local_map`]), the CSC pattern and the maps'
//! scatter positions in it (`pattern`), the constant mass and gravity weights (`constant`). After
//! that a [`Workspace`] evaluates `Q`, `K`, `C` and the potential without allocating (`evaluate`),
//! the energy split (`energy`), what a state means in model terms (`queries`) and the elements
//! as corotation groups of the solver (`corotation`).

mod constant;
mod corotation;
mod dof_map;
mod energy;
mod evaluate;
mod pattern;
mod queries;

pub use energy::EnergyReport;
pub use evaluate::{Output, Workspace};

use crate::local_map::LocalMap;
use crate::model::{FixedValue, Model};
use crate::AssemblyError;
use constant::ConstantTerms;
use dof_map::DofMap;
use pattern::SparsePattern;

/// The assembled model (see the crate docs for the DOF scheme).
pub struct System {
    model: Model,
    dofs: DofMap,
    pattern: SparsePattern,
    element_maps: Vec<LocalMap>,
    connector_maps: Vec<LocalMap>,
    constant: ConstantTerms,
    dof_scale: Vec<f64>,
    effects: Vec<String>,
}

impl System {
    /// Number the free DOF, build the sparse pattern and scatter maps once, assemble the constant
    /// mass matrix and gravity load.
    pub fn new(model: Model) -> Result<Self, AssemblyError> {
        let dofs = DofMap::new(&model)?;
        // Sparse pattern: every pair of free DOF that share an element or a connector; point
        // masses sit on position diagonals.
        let mut element_maps: Vec<LocalMap> =
            model.elements.iter().map(|e| LocalMap::new(&dofs.index, &e.slots)).collect();
        let mut connector_maps: Vec<LocalMap> =
            model.connectors.iter().map(|c| LocalMap::new(&dofs.index, c.slots())).collect();
        let pattern = SparsePattern::new(dofs.free, element_maps.iter().chain(&connector_maps));
        pattern.point_maps(element_maps.iter_mut().chain(connector_maps.iter_mut()));
        // Constant mass (seed Eq. 5) and body-force weights.
        let constant = ConstantTerms::new(&model, &dofs, &pattern, &element_maps);
        let dof_scale = dofs.scales(&model);
        let effects = effect_list(&model, &dofs);
        Ok(System { model, dofs, pattern, element_maps, connector_maps, constant, dof_scale, effects })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// Number of free scalar DOF.
    pub fn dof_free(&self) -> usize {
        self.dofs.free
    }
    /// Number of scalar DOF before supports.
    pub fn dof_total(&self) -> usize {
        3 * self.model.gvecs.len()
    }
    /// Column pointers of the CSC pattern shared by M, K and C.
    pub fn col_ptr(&self) -> &[usize] {
        &self.pattern.col_ptr
    }
    /// Row indices (sorted within each column) of the CSC pattern.
    pub fn row_idx(&self) -> &[usize] {
        &self.pattern.row_idx
    }
    /// Constant mass matrix values on the pattern.
    pub fn mass(&self) -> &[f64] {
        &self.constant.mass
    }
    /// Characteristic magnitude of a free DOF (sheet size for positions, 1 for gradients).
    pub fn dof_scale(&self, dof: usize) -> f64 {
        self.dof_scale[dof]
    }
    /// The contributions this system evaluates (for the run summary).
    pub fn effects(&self) -> &[String] {
        &self.effects
    }
}

/// The contributions a model assembles, one line each (for the run summary).
fn effect_list(model: &Model, dofs: &DofMap) -> Vec<String> {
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
    if dofs.fixed.iter().any(|f| matches!(f.2, FixedValue::Prescribed(_))) {
        effects.push("prescribed motion".into());
    }
    effects
}
