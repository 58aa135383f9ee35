//! A free PET plate above the ground and a driver that records every accepted step.
#![allow(dead_code)]

use ancf_assembly::{mesh_sheet, Assembled, FlatFacet, Model, RigidPlacement, System};
use ancf_element::{GaussOrder, PlateSection, PlateSettings, Vec3};
use contact::{Friction, GroundSpec, NormalLaw, Plane, PlateSurface};
use solver::integrator::{simulate, DriverOptions, Integrator, Newmark, NewtonOptions, RunStats};
use std::ops::ControlFlow;

/// PET sheet of the seed (E, ν, t, ρ).
pub const THICKNESS: f64 = 1.27e-4;
pub const DENSITY: f64 = 1384.0;
pub const G: f64 = 9.81;

pub fn section() -> PlateSection {
    PlateSection::new(7.09e9, 0.187, THICKNESS, DENSITY).unwrap()
}

/// A `side × side` square sheet of `n × n` plates lying flat at height `z0` (mid-surface).
pub fn square_sheet(side: f64, n: usize, z0: f64) -> (Model, Vec<PlateSurface>) {
    let facet = FlatFacet {
        origin: [0.0, 0.0],
        edge_a: [side, 0.0],
        edge_b: [0.0, side],
        elements: [n, n],
        placement: RigidPlacement { translation: Vec3::new(0.0, 0.0, z0), ..RigidPlacement::identity() },
    };
    let mesh = mesh_sheet(&[facet], &[]).unwrap();
    let plates = PlateSurface::of_sheet(&mesh);
    (Model::from_sheet(mesh, section(), PlateSettings::default()).unwrap(), plates)
}

/// The ground z = 0 with stiffness `k` (N/m³), damping `c` (N·s/m³), smoothing 1 % of t and
/// friction `mu` (slip velocity 1e-4 m/s).
pub fn ground(k: f64, c: f64, mu: f64) -> GroundSpec {
    GroundSpec {
        plane: Plane::new(Vec3::zeros(), Vec3::z()).unwrap(),
        law: NormalLaw::new(k, c, 0.01 * THICKNESS).unwrap(),
        friction: Friction::new(mu, 1e-4).unwrap(),
        order: GaussOrder::G4,
        thickness: THICKNESS,
    }
}

/// Every accepted state `(t, q, v)` and the run statistics.
pub struct History {
    pub states: Vec<(f64, Vec<f64>, Vec<f64>)>,
    pub stats: RunStats,
}

/// Runs `system` from `(q0, v0)` with the energy-decaying mean-value scheme (α = `alpha`) at
/// constant step `h` to `t_end`.
pub fn run(system: &System, q0: &[f64], v0: &[f64], alpha: f64, h: f64, t_end: f64) -> History {
    let mut asm = Assembled::new(system);
    let mut int = Newmark::energy_decaying(&asm, alpha, NewtonOptions::default()).unwrap();
    int.initialize(&mut asm, 0.0, q0, v0).unwrap();
    let mut states = vec![(0.0, q0.to_vec(), v0.to_vec())];
    let stats = simulate(
        &mut int,
        &mut asm,
        &DriverOptions::new(t_end, h),
        |r| {
            states.push((r.t, r.q.to_vec(), r.v.to_vec()));
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    History { states, stats }
}

/// Total mechanical energy (kinetic + elastic + contact + gravity) of every recorded state.
pub fn energies(system: &System, h: &History) -> Vec<f64> {
    let mut ws = system.workspace();
    h.states
        .iter()
        .map(|(t, q, v)| {
            let e = system.energy(&mut ws, q, v, *t).unwrap();
            e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential
        })
        .collect()
}

/// Mean of component `c` of every free position DOF (the sheet's mean position or velocity).
pub fn mean_position_component(system: &System, x: &[f64], c: usize) -> f64 {
    let m = system.model();
    let ids: Vec<usize> = m.nodes().iter().filter_map(|n| system.free_index(n.position, c)).collect();
    ids.iter().map(|&i| x[i]).sum::<f64>() / ids.len() as f64
}
