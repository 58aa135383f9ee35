//! The assembly hot path (residual + tangent evaluation) allocates nothing after set-up.
use ancf_assembly::{CreaseCoefficient, CreaseSpec, Distribution, Model, Output, SupportKind, System};
use ancf_element::{PlateSection, PlateSettings, Vec3};
use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { SystemAlloc.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn evaluation_allocates_nothing_after_setup() {
    let section = PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).unwrap();
    let pm = origami_patterns::simple_fold(40.0, 20.0, origami_patterns::SimpleFoldState::FoldAngle(1.0), [4, 4])
        .unwrap()
        .mesh()
        .unwrap();
    let mut model = Model::from_sheet(pm.mesh.clone(), section, PlateSettings::default()).unwrap();
    model
        .add_crease_tsdas(&CreaseSpec {
            stiffness: CreaseCoefficient::PerLength { value: 0.188, distribution: Distribution::Even },
            damping: CreaseCoefficient::PerNode(2e-5),
            actuator: tsda::Actuation::Ramp { start_time: 0.0, end_time: 1.0, start_moment: 0.0, end_moment: -0.1 },
        })
        .unwrap();
    for &n in pm.set("top-edge").unwrap() {
        model.support(n, SupportKind::Clamped).unwrap();
    }
    model.set_gravity(Vec3::new(0.0, 0.0, -9810.0)).unwrap();
    model.add_point_force(pm.set("bottom-edge-mid").unwrap()[0], Arc::new(|t| Vec3::new(0.0, 0.0, -t))).unwrap();
    let system = System::new(model).unwrap();
    let q = system.reference_free();
    let v = vec![0.01; q.len()];
    // Measured inside a rayon pool: called from outside one, every parallel evaluation injects
    // its job into rayon's global queue, which allocates a block per 63 jobs (rayon's own,
    // amortised, not this crate's: it made this test fail now and then). Inside the pool the jobs
    // go onto the workers' deques, so a count of zero says the element work allocates nothing.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for parallel in [false, true] {
        let (evaluations, potentials) = pool.install(|| count_allocations(&system, &q, &v, parallel));
        assert_eq!(evaluations, 0, "parallel = {parallel}: {evaluations} allocations in 5 evaluations");
        assert_eq!(potentials, 0, "parallel = {parallel}: {potentials} allocations in 5 potential evaluations");
    }
}

/// Allocations during 5 residual + tangent evaluations and during 5 potential evaluations, after
/// a warm-up evaluation.
fn count_allocations(system: &System, q: &[f64], v: &[f64], parallel: bool) -> (usize, usize) {
    let nnz = system.row_idx().len();
    let (mut f, mut k, mut c) = (vec![0.0; q.len()], vec![0.0; nnz], vec![0.0; nnz]);
    let mut ws = system.workspace();
    ws.parallel = parallel;
    let mut run = |t: f64| {
        let out = Output { force: &mut f, stiffness: Some(&mut k), damping: Some(&mut c) };
        system.evaluate(&mut ws, q, v, t, out).unwrap();
    };
    run(0.0); // warm-up
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for i in 0..5 {
        run(0.1 * i as f64);
    }
    let evaluations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    // The potential and conservative force (energy-conserving integration) likewise.
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..5 {
        system.potential(&mut ws, q, &mut f).unwrap();
    }
    (evaluations, ALLOCATIONS.load(Ordering::Relaxed) - before)
}
