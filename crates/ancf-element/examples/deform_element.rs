//! Load one PET thin-plate element, deform it (stretch, shear, bend, twist, rigid rotation) and print
//! its membrane and bending energy, with the analytic value where one exists.
//!
//! Run: `cargo run --release -p ancf-element --example deform_element`
use ancf_element::{Element, PlateSection, PlateSettings, ThinPlate, Vec3};
use nalgebra::{Matrix3, Rotation3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // PET sheet of the seed's case studies, SI units; a 20 mm × 10 mm element.
    let section = PlateSection::new(7.09e9, 0.187, 1.27e-4, 1384.0)?;
    let (a, b) = (0.020, 0.010);
    let reference = ThinPlate::flat_reference(a, b);
    let plate = ThinPlate::new(a, b, &reference, section, PlateSettings::default())?;
    let stiffness = section.youngs_modulus * section.thickness / (1.0 - section.poisson_ratio.powi(2));
    println!(
        "ANCF thin plate {a} m × {b} m, E = {} Pa, ν = {}, t = {} m",
        section.youngs_modulus, section.poisson_ratio, section.thickness
    );
    println!("{:<34} {:>14} {:>14} {:>14}", "state", "membrane [J]", "bending [J]", "analytic [J]");

    let deform = |f: Matrix3<f64>, rot: Matrix3<f64>| {
        let mut e = reference;
        for n in 0..4 {
            e[3 * n] = rot * f * reference[3 * n];
            e[3 * n + 1] = rot * f * reference[3 * n + 1];
            e[3 * n + 2] = rot * f * reference[3 * n + 2];
        }
        e
    };
    let show = |name: &str, e: &[Vec3; 12], exact: Option<f64>| {
        let u = plate.energy(e);
        let exact = exact.map_or("-".to_string(), |x| format!("{x:.6e}"));
        println!("{name:<34} {:>14.6e} {:>14.6e} {exact:>14}", u.membrane, u.bending);
    };
    let id = Matrix3::identity();
    let rot = *Rotation3::from_euler_angles(0.3, -1.2, 2.0).matrix();
    show("reference", &reference, Some(0.0));
    show("rigid rotation", &deform(id, rot), Some(0.0));
    let eps = 0.5 * (1.01f64.powi(2) - 1.0);
    let stretch = Matrix3::new(1.01, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    show("1 % stretch along x (rotated)", &deform(stretch, rot), Some(0.5 * stiffness * a * b * eps * eps));
    let g = 0.01;
    let shear = Matrix3::new(1.0, g, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let shear_eps = nalgebra::Vector3::new(0.0, 0.5 * g * g, g);
    let shear_exact = 0.5 * section.thickness * a * b * shear_eps.dot(&(section.membrane_matrix() * shear_eps));
    show("1 % in-plane shear", &deform(shear, id), Some(shear_exact));
    // Bend onto a cylinder of radius R about the y axis.
    let radius = 0.1;
    let mut bent = reference;
    for n in 0..4 {
        let x = reference[3 * n];
        let th = x.x / radius;
        bent[3 * n] = Vec3::new(radius * th.sin(), x.y, radius * (1.0 - th.cos()));
        bent[3 * n + 1] = Vec3::new(th.cos(), 0.0, th.sin());
    }
    show("cylinder R = 0.1 m", &bent, Some(0.5 * section.flexural_rigidity() * a * b / (radius * radius)));
    // Twist: w = c x y lifts node 3.
    let c = 0.5;
    let mut twisted = reference;
    for n in 0..4 {
        let x = reference[3 * n];
        twisted[3 * n].z = c * x.x * x.y;
        twisted[3 * n + 1].z = c * x.y;
        twisted[3 * n + 2].z = c * x.x;
    }
    let kappa = nalgebra::Vector3::new(0.0, 0.0, 2.0 * c);
    let twist_exact = 0.5 * section.thickness * a * b * kappa.dot(&(section.bending_matrix() * kappa));
    show("twist w = 0.5 x y (small)", &twisted, Some(twist_exact));
    Ok(())
}
