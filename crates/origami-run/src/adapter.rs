//! The assembled system as the solver sees it, with its evaluation count and time.
//!
//! It holds a shared borrow of the [`System`] (unlike [`ancf_assembly::Assembled`], which owns
//! it) so that the recorder can evaluate energies of the same system on its own thread while the
//! driver holds this adapter mutably.

use ancf_assembly::{Output, System, Workspace};
use solver::{Evaluation, Pattern, Request, SecondOrderSystem, SystemError};
use std::time::{Duration, Instant};

/// A borrowed [`System`] with its own workspace, stepping through the solver's trait.
pub struct Timed<'a> {
    system: &'a System,
    ws: Workspace,
    /// System evaluations so far (residuals, tangents and potentials).
    pub evaluations: usize,
    /// Wall time spent in them.
    pub evaluate_time: Duration,
}

impl<'a> Timed<'a> {
    /// Wrap a system (with a fresh workspace).
    pub fn new(system: &'a System) -> Self {
        Timed { system, ws: system.workspace(), evaluations: 0, evaluate_time: Duration::ZERO }
    }

    fn timed<T>(&mut self, f: impl FnOnce(&System, &mut Workspace) -> T) -> T {
        let start = Instant::now();
        let r = f(self.system, &mut self.ws);
        self.evaluations += 1;
        self.evaluate_time += start.elapsed();
        r
    }
}

impl SecondOrderSystem for Timed<'_> {
    fn dof(&self) -> usize {
        self.system.dof_free()
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: self.system.col_ptr(), row_idx: self.system.row_idx() }
    }
    fn mass(&self) -> &[f64] {
        self.system.mass()
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: Request,
        out: &mut Evaluation,
    ) -> Result<(), SystemError> {
        let Evaluation { force, stiffness, damping } = out;
        let output = if request.tangent {
            Output { force, stiffness: Some(stiffness), damping: Some(damping) }
        } else {
            Output { force, stiffness: None, damping: None }
        };
        self.timed(|s, ws| s.evaluate(ws, q, v, t, output)).map_err(|e| Box::new(e) as SystemError)
    }
    fn potential(&mut self, q: &[f64], force: &mut [f64]) -> Result<Option<f64>, SystemError> {
        self.timed(|s, ws| s.potential(ws, q, force)).map(Some).map_err(|e| Box::new(e) as SystemError)
    }
    fn accept_step(&mut self, q: &[f64], v: &[f64], t: f64) {
        // Not an evaluation: the crease turn counts only (no force, not counted or timed).
        self.system.accept_state(&mut self.ws, q, v, t);
    }
    fn dof_scale(&self, dof: usize) -> f64 {
        self.system.dof_scale(dof)
    }
    fn describe_dof(&self, dof: usize) -> String {
        self.system.describe_dof(dof)
    }
}
