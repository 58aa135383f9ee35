//! The assembled model as the solver's [`solver::SecondOrderSystem`].

use crate::system::{Output, System, Workspace};
use std::borrow::Borrow;

/// A [`System`] with its workspace, stepping through the solver's trait. It owns the system
/// (`Assembled<System>`, the default) or borrows it (`Assembled<&System>`, e.g. while another
/// thread evaluates energies of the same system with its own workspace).
pub struct Assembled<S: Borrow<System> = System> {
    /// The assembled system.
    pub system: S,
    /// Its scratch (parallel assembly on by default).
    pub workspace: Workspace,
}

impl<S: Borrow<System>> Assembled<S> {
    /// Wrap a system.
    pub fn new(system: S) -> Self {
        let workspace = system.borrow().workspace();
        Assembled { system, workspace }
    }
}

impl<S: Borrow<System>> solver::SecondOrderSystem for Assembled<S> {
    fn dof(&self) -> usize {
        self.system.borrow().dof_free()
    }

    fn pattern(&self) -> solver::Pattern<'_> {
        let system = self.system.borrow();
        solver::Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() }
    }

    fn mass(&self) -> &[f64] {
        self.system.borrow().mass()
    }

    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: solver::Request,
        out: &mut solver::Evaluation,
    ) -> Result<(), solver::SystemError> {
        let output = Output::for_request(request, out);
        Ok(self.system.borrow().evaluate(&mut self.workspace, q, v, t, output)?)
    }

    fn potential(&mut self, q: &[f64], force: &mut [f64]) -> Result<Option<f64>, solver::SystemError> {
        Ok(Some(self.system.borrow().potential(&mut self.workspace, q, force)?))
    }

    fn accept_step(&mut self, q: &[f64], v: &[f64], t: f64) {
        self.system.borrow().accept_state(&mut self.workspace, q, v, t);
    }

    fn dof_scale(&self, dof: usize) -> f64 {
        self.system.borrow().dof_scale(dof)
    }

    fn corotation(&self) -> Option<solver::corotation::Corotation> {
        self.system.borrow().corotation()
    }

    fn describe_dof(&self, dof: usize) -> String {
        self.system.borrow().describe_dof(dof)
    }
}
