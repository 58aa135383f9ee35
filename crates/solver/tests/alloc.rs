//! After the first step, the Newton loop (and the driver loop) allocates nothing.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ops::ControlFlow;

use common::{Chain, Forcing};
use solver::integrator::{
    simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark, NewtonOptions, NewtonStrategy,
};

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    // `try_with` keeps the allocator usable during thread teardown.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

fn system() -> Chain {
    let n = 39;
    let mut c = Chain::new(&vec![1.0; n], &vec![50.0; n]).with_mass_coupling(0.1);
    c.k3 = vec![300.0; n];
    c.c = vec![0.05; n];
    c.forcing = Forcing::Sine { dof: n - 1, amp: 5.0, omega: 7.0 };
    c
}

fn check(int: &mut dyn Integrator, sys: &mut Chain, label: &str) {
    let q0: Vec<f64> = (0..sys.n).map(|i| 0.01 * (i as f64).sin()).collect();
    let v0 = vec![0.0; sys.n];
    int.initialize(sys, 0.0, &q0, &v0).unwrap();
    int.step(sys, 1e-3).unwrap();
    // Direct stepping.
    let before = allocs();
    let mut iterations = 0;
    for _ in 0..50 {
        iterations += int.step(sys, 1e-3).unwrap().newton_iterations;
    }
    let direct = allocs() - before;
    // Through the driver: count between the first and the last observer call.
    let mut first = None;
    let mut last = 0;
    let mut steps = 0usize;
    let t0 = int.time();
    simulate(
        int,
        sys,
        &DriverOptions::new(t0 + 0.2, 2e-3),
        |_| {
            let now = allocs();
            first.get_or_insert(now);
            last = now;
            steps += 1;
            ControlFlow::Continue(())
        },
        |_| {},
    )
    .unwrap();
    let driver = last - first.unwrap();
    println!("{label}: {iterations} Newton iterations in 50 steps; allocations direct {direct}, driver {driver} over {steps} steps");
    assert!(iterations > 50, "{label}: the test should exercise several Newton iterations per step");
    assert_eq!(direct, 0, "{label}: allocations in direct stepping");
    assert_eq!(driver, 0, "{label}: allocations in the driver loop");
}

#[test]
fn newton_loop_does_not_allocate() {
    for strategy in [NewtonStrategy::Full, NewtonStrategy::MODIFIED] {
        let opts = NewtonOptions { strategy, ..Default::default() };
        for form in [GeneralizedAlphaForm::ArnoldBruls, GeneralizedAlphaForm::ChungHulbert] {
            let mut sys = system();
            let mut int = GeneralizedAlpha::new(&sys, 0.8, form, opts).unwrap();
            check(&mut int, &mut sys, &format!("{strategy:?} {form:?}"));
        }
        let mut sys = system();
        let mut int = Newmark::average_acceleration(&sys, opts).unwrap();
        check(&mut int, &mut sys, &format!("{strategy:?} Newmark"));
        let mut sys = system();
        let mut int = Newmark::energy_conserving(&sys, opts).unwrap();
        check(&mut int, &mut sys, &format!("{strategy:?} energy-conserving Newmark"));
    }
}

/// The corotated held solve (`solver::corotation`) allocates nothing either: the chain's 39 DOF
/// as 13 "vectors" in two groups, framed by their first four, the middle one shared.
#[test]
fn corotated_newton_loop_does_not_allocate() {
    use solver::corotation::Corotation;
    let triple = |v: usize| [3 * v, 3 * v + 1, 3 * v + 2];
    let corotation = Corotation {
        groups: 2,
        frame: vec![
            (0, triple(0), [1.0, 0.0]),
            (0, triple(1), [0.0, 1.0]),
            (1, triple(7), [1.0, 0.0]),
            (1, triple(8), [0.0, 1.0]),
        ],
        vectors: (0..13)
            .map(|v| {
                (
                    triple(v),
                    if v < 6 {
                        vec![0]
                    } else if v == 6 {
                        vec![0, 1]
                    } else {
                        vec![1]
                    },
                )
            })
            .collect(),
    };
    let opts = NewtonOptions { strategy: NewtonStrategy::MODIFIED, ..Default::default() };
    let mut sys = system();
    sys.corotation = Some(corotation);
    let mut int = GeneralizedAlpha::new(&sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, opts).unwrap();
    check(&mut int, &mut sys, "corotated modified Newton");
    // Held solves took place, not only fresh factorizations: with a corotation every held solve of
    // this scheme is corotated (newton.rs, solve_increment), so the corotated path ran.
    let c = int.counters();
    assert!(
        c.factorizations < c.newton_iterations,
        "{} factorizations, {} iterations",
        c.factorizations,
        c.newton_iterations
    );
}
