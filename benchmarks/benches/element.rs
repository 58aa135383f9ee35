//! One thin-plate element: energy, force, and force + tangent at each offered Gauss order.
//! Run: `cargo bench -p ancf-benchmarks --bench element`.
use ancf_benchmarks::deformed_plate;
use ancf_element::{Element, GaussOrder, Vec3};

fn main() {
    divan::main();
}

const ORDERS: [usize; 3] = [3, 4, 5];

#[divan::bench(args = ORDERS)]
fn energy(bencher: divan::Bencher, n: usize) {
    let (plate, e) = deformed_plate(GaussOrder::new(n).unwrap());
    bencher.bench_local(|| plate.energy(divan::black_box(&e)));
}

#[divan::bench(args = ORDERS)]
fn force(bencher: divan::Bencher, n: usize) {
    let (plate, e) = deformed_plate(GaussOrder::new(n).unwrap());
    let mut f = [Vec3::zeros(); 12];
    bencher.bench_local(|| plate.internal_force(divan::black_box(&e), &mut f));
}

#[divan::bench(args = ORDERS)]
fn force_and_tangent(bencher: divan::Bencher, n: usize) {
    let (plate, e) = deformed_plate(GaussOrder::new(n).unwrap());
    let mut f = [Vec3::zeros(); 12];
    let mut k = vec![0.0; 36 * 36];
    bencher.bench_local(|| plate.internal_force_and_tangent(divan::black_box(&e), &mut f, &mut k));
}
