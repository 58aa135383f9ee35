//! The assembled model as the solver's [`solver::SecondOrderSystem`].

use crate::system::{Output, System, Workspace};

/// A [`System`] with its workspace, stepping through the solver's trait.
pub struct Assembled {
    /// The assembled system.
    pub system: System,
    /// Its scratch (parallel assembly on by default).
    pub workspace: Workspace,
}

impl Assembled {
    /// Wrap a system.
    pub fn new(system: System) -> Self {
        let workspace = system.workspace();
        Assembled { system, workspace }
    }
}

impl solver::SecondOrderSystem for Assembled {
    fn dof(&self) -> usize {
        self.system.dof_free()
    }

    fn pattern(&self) -> solver::Pattern<'_> {
        solver::Pattern { col_ptr: self.system.col_ptr(), row_idx: self.system.row_idx() }
    }

    fn mass(&self) -> &[f64] {
        self.system.mass()
    }

    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: solver::Request,
        out: &mut solver::Evaluation,
    ) -> Result<(), solver::SystemError> {
        let solver::Evaluation { force, stiffness, damping } = out;
        let output = if request.tangent {
            Output { force, stiffness: Some(stiffness), damping: Some(damping) }
        } else {
            Output { force, stiffness: None, damping: None }
        };
        self.system.evaluate(&mut self.workspace, q, v, t, output)?;
        Ok(())
    }

    fn potential(&mut self, q: &[f64], force: &mut [f64]) -> Result<Option<f64>, solver::SystemError> {
        Ok(Some(self.system.potential(&mut self.workspace, q, force)?))
    }

    fn accept_step(&mut self, q: &[f64], v: &[f64], t: f64) {
        self.system.accept_state(&mut self.workspace, q, v, t);
    }

    fn dof_scale(&self, dof: usize) -> f64 {
        self.system.dof_scale(dof)
    }

    fn describe_dof(&self, dof: usize) -> String {
        self.system.describe_dof(dof)
    }
}
