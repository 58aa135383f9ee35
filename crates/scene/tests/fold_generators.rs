//! Issue 12 acceptance: the paper's simple fold and 2 × 2-cell Miura-ori written as FOLD files
//! (from the generators' own geometry, [`origami_patterns::Pattern::to_fold`]) and read through
//! `[pattern] kind = "fold"` with `reference = "folded"` give the same model as the generators —
//! equal DOF counts — and a short generalized-α run gives the same histories: every node position
//! and every crease fold angle within 1e-6 of the run's range, and so the probes (marker, crease).
//!
//! The FOLD mesher takes one isotropic `element_size`, so the generator scenes here use square
//! elements (simple fold `[8, 4]` on 40 × 20 mm facets, 5 mm; Miura `[3, 3]` on 20 mm sides): the
//! paper's simple-fold mesh `[4, 4]` (5 × 10 mm elements) has no FOLD counterpart. The solver's
//! default Newton (full, 1e-10) is used; the histories agree to about 1e-8 of their range (even
//! at a 1e-7 tolerance), far inside 1e-6.

use ancf_assembly::Assembled;
use origami_patterns::{miura_ori, simple_fold, MiuraParameters, Pattern, SimpleFoldState};
use origami_scene::{build, parse, parse_in, BuiltScene};

mod common;

/// The FOLD edge (index) between the vertices at folded positions `p` and `q` (m).
fn edge_between(fold: &str, p: [f64; 3], q: [f64; 3]) -> usize {
    let frame = fold_format::Fold::parse(fold).unwrap().frame(0).unwrap();
    let at = |x: [f64; 3]| {
        let d = |v: &[f64; 3]| (0..3).map(|k| (v[k] - x[k]).abs()).fold(0.0, f64::max);
        frame.vertices().iter().position(|v| d(v) < 1e-12).expect("a vertex there")
    };
    let (a, b) = (at(p), at(q));
    frame.edges().iter().position(|e| e.vertices == [a, b] || e.vertices == [b, a]).expect("an edge there")
}

fn point(p: &Pattern, facet: usize, flat: [f64; 2]) -> [f64; 3] {
    let x = p.facets[facet].placement.point(flat);
    [x.x, x.y, x.z]
}

/// History of one run: times, every node position, every crease TSDA's fold angle.
struct History {
    times: Vec<f64>,
    positions: Vec<Vec<ancf_element::Vec3>>,
    angles: Vec<Vec<f64>>,
}

fn run(built: BuiltScene, steps: usize) -> History {
    let h = built.settings.integrator.time_step;
    let mut sys = Assembled::new(built.system);
    let states = common::integrate(&mut sys, h, steps);
    let system = &sys.system;
    let mut ws = system.workspace();
    let mut out = History { times: Vec::new(), positions: Vec::new(), angles: Vec::new() };
    for (t, q, v) in states {
        system.expand(&mut ws, &q, &v, t);
        let full = system.full_state(&ws);
        out.times.push(t);
        out.positions.push(system.model().nodes().iter().map(|n| full[n.position]).collect());
        let mut angles = Vec::new();
        system.fold_angles(full, &mut angles);
        out.angles.push(angles);
    }
    out
}

/// Index in `b` of every node of `a` (same reference position), and of every crease TSDA of `a`
/// (same node, same crease segment: the mean reference position of its crease nodes).
fn correspondence(a: &BuiltScene, b: &BuiltScene) -> (Vec<usize>, Vec<usize>) {
    let (ma, mb) = (a.system.model(), b.system.model());
    let nodes: Vec<usize> = ma
        .nodes()
        .iter()
        .map(|n| mb.nodes().iter().position(|m| (m.reference - n.reference).norm() < 1e-12).expect("a node there"))
        .collect();
    let centre = |m: &ancf_assembly::Model, seg: usize| {
        let on: Vec<_> =
            m.crease_nodes().iter().filter(|c| c.segment == seg).map(|c| m.nodes()[c.node].reference).collect();
        on.iter().sum::<ancf_element::Vec3>() / on.len() as f64
    };
    let creases = a
        .crease_connectors
        .iter()
        .map(|ca| {
            let cn = &ma.crease_nodes()[ca.crease_node];
            let key = centre(ma, cn.segment);
            b.crease_connectors
                .iter()
                .position(|cb| {
                    let dn = &mb.crease_nodes()[cb.crease_node];
                    dn.node == nodes[cn.node] && (centre(mb, dn.segment) - key).norm() < 1e-12
                })
                .expect("a crease TSDA there")
        })
        .collect();
    (nodes, creases)
}

/// Build both scenes, check the models agree, run both and compare the histories; `marker` is a
/// node (generator numbering) whose position history is compared on its own range too.
fn compare(generator: &str, fold: BuiltScene, steps: usize, marker: usize) {
    let gen = build(&parse(generator).unwrap()).unwrap();
    assert_eq!(gen.system.dof_total(), fold.system.dof_total(), "DOF");
    assert_eq!(gen.system.dof_free(), fold.system.dof_free(), "free DOF");
    assert_eq!(gen.system.model().elements().len(), fold.system.model().elements().len());
    assert_eq!(gen.crease_connectors.len(), fold.crease_connectors.len());
    let (nodes, creases) = correspondence(&gen, &fold);
    for (i, c) in gen.crease_connectors.iter().enumerate() {
        let d = &fold.crease_connectors[creases[i]];
        assert!((c.rest_angle - d.rest_angle).abs() < 1e-12, "crease {i}: rest {} vs {}", c.rest_angle, d.rest_angle);
        assert!((c.stiffness.unwrap() - d.stiffness.unwrap()).abs() <= 1e-12 * c.stiffness.unwrap(), "crease {i}");
    }
    let (ha, hb) = (run(gen, steps), run(fold, steps));
    assert_eq!(ha.times, hb.times);
    let range = |series: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = series.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
        hi - lo
    };
    // Positions: every node and coordinate, against the largest range of the motion.
    let motion =
        (0..nodes.len() * 3).map(|k| range(&mut ha.positions.iter().map(|p| p[k / 3][k % 3]))).fold(0.0, f64::max);
    let steps_by = |count: usize| (0..ha.times.len()).flat_map(move |t| (0..count).map(move |i| (t, i)));
    let largest = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0, f64::max);
    let apart =
        largest(&mut steps_by(nodes.len()).map(|(t, n)| (ha.positions[t][n] - hb.positions[t][nodes[n]]).amax()));
    assert!(motion > 0.0);
    assert!(apart <= 1e-6 * motion, "positions differ by {apart:e} m, range {motion:e} m");
    // The marker: its distance travelled, against the largest difference of its position.
    let travel = ha.positions.iter().map(|p| (p[marker] - ha.positions[0][marker]).norm()).fold(0.0, f64::max);
    let d = (0..ha.times.len()).map(|t| (ha.positions[t][marker] - hb.positions[t][nodes[marker]]).norm());
    let d = d.fold(0.0, f64::max);
    assert!(d <= 1e-6 * travel, "marker: {d:e} m against a travel of {travel:e} m");
    // Fold angles: every crease TSDA, and their mean (the fold-angle probe of the scenes).
    let turn = (0..creases.len()).map(|c| range(&mut ha.angles.iter().map(|a| a[c]))).fold(0.0, f64::max);
    let worst = largest(&mut steps_by(creases.len()).map(|(t, c)| (ha.angles[t][c] - hb.angles[t][creases[c]]).abs()));
    assert!(turn > 0.0);
    assert!(worst <= 1e-6 * turn, "fold angles differ by {worst:e} rad, range {turn:e} rad");
    let mean = |a: &[f64]| a.iter().sum::<f64>() / a.len() as f64;
    let r = range(&mut ha.angles.iter().map(|a| mean(a)));
    let d = (0..ha.times.len()).map(|t| (mean(&ha.angles[t]) - mean(&hb.angles[t])).abs()).fold(0.0, f64::max);
    assert!(d <= 1e-6 * r, "mean fold angle: {d:e} against a range of {r:e}");
    println!(
        "{steps} steps: positions within {apart:e} m (range {motion:e} m), fold angles within {worst:e} rad (range \
         {turn:e} rad), mean fold angle within {d:e} rad (range {r:e} rad)"
    );
}

/// Write `fold` to a temporary folder and build the scene `text` (which names `pattern.fold`).
fn fold_built(test: &str, fold: &str, text: &str) -> BuiltScene {
    let dir = std::env::temp_dir().join(format!("origami-fold-generators-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pattern.fold"), fold).unwrap();
    let built = build(&parse_in(text, &dir).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    built
}

const SIMPLE_FOLD_REST: &str = r#"
[creases]
stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad"
distribution = "even"

[[supports]]
nodes = "TOP"
kind = "clamped"

[[masses]]
nodes = "BOTTOM"
mass = "5.43 g"

[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true

[integrator]
kind = "generalized-alpha"
rho_inf = 0.8
time_step = "0.25 ms"
duration = "5 ms"
"#;

#[test]
fn simple_fold_as_fold_runs_as_the_generator() {
    let (l, w) = (0.04, 0.02);
    let pattern = simple_fold(l, w, SimpleFoldState::FoldAngle(60f64.to_radians()), [8, 4]).unwrap();
    let fold = pattern.to_fold("simple fold");
    let top = edge_between(&fold, point(&pattern, 0, [0.0, l]), point(&pattern, 0, [w, l]));
    let bottom = edge_between(&fold, point(&pattern, 1, [0.0, -l]), point(&pattern, 1, [w, -l]));
    let generator = format!(
        "{}\n[pattern]\nkind = \"simple-fold\"\nfacet_length = \"40 mm\"\nfacet_width = \"20 mm\"\n\
         fold_angle = \"60 deg\"\nelements_per_facet = [8, 4]\n{}",
        common::PET_SHEET,
        SIMPLE_FOLD_REST.replace("TOP", "top-edge").replace("BOTTOM", "bottom-edge")
    );
    let fold_scene = format!(
        "{}\n[pattern]\nkind = \"fold\"\nfile = \"pattern.fold\"\nreference = \"folded\"\nelement_size = \"5.001 mm\"\n{}",
        common::PET_SHEET,
        SIMPLE_FOLD_REST.replace("TOP", &format!("edge-{top}")).replace("BOTTOM", &format!("edge-{bottom}"))
    );
    let built = fold_built("simple", &fold, &fold_scene);
    let gen = build(&parse(&generator).unwrap()).unwrap();
    let marker = gen.node_sets["bottom-edge-mid"][0];
    drop(gen);
    compare(&generator, built, 20, marker);
}

const MIURA_REST: &str = r#"
[creases]
stiffness_per_length = "0.188 N/rad"
damping_per_length = "1e-3 N*s/rad"
distribution = "tributary"
actuator = { kind = "table", points = [[0, 0], ["0.1 s", "-0.05 N*mm"], ["0.2 s", 0]] }

[[supports]]
nodes = "CORNER00"
kind = "pinned"

[[supports]]
nodes = "CORNER10"
kind = "pinned"

[effects]
gravity = true
crease_springs = true
crease_damping = true
crease_actuation = true

[integrator]
kind = "generalized-alpha"
rho_inf = 0.8
time_step = "0.5 ms"
duration = "5 ms"
"#;

#[test]
fn miura_2x2_as_fold_runs_as_the_generator() {
    let pattern = miura_ori(&MiuraParameters::paper_2x2()).unwrap();
    let fold = pattern.to_fold("Miura-ori 2x2");
    let frame = fold_format::Fold::parse(&fold).unwrap().frame(0).unwrap();
    let vertex = |x: [f64; 3]| {
        let d = |v: &[f64; 3]| (0..3).map(|k| (v[k] - x[k]).abs()).fold(0.0, f64::max);
        frame.vertices().iter().position(|v| d(v) < 1e-12).expect("a vertex there")
    };
    let corner10 = pattern.facets[3].origin;
    let corner10 = [corner10[0] + pattern.facets[3].edge_a[0], corner10[1] + pattern.facets[3].edge_a[1]];
    let (c00, c10) = (vertex(point(&pattern, 0, pattern.facets[0].origin)), vertex(point(&pattern, 3, corner10)));
    let generator = format!(
        "{}gauss_order = 3\n[pattern]\nkind = \"miura-ori\"\ncells = [2, 2]\na = \"20 mm\"\nb = \"20 mm\"\n\
         gamma = \"60 deg\"\nzigzag_fold_angle = \"80 deg\"\nelements_per_facet = [3, 3]\n{}",
        common::PET_SHEET,
        MIURA_REST.replace("CORNER00", "corner-00").replace("CORNER10", "corner-10")
    );
    let fold_scene = format!(
        "{}gauss_order = 3\n[pattern]\nkind = \"fold\"\nfile = \"pattern.fold\"\nreference = \"folded\"\n\
         element_size = \"6.7 mm\"\n{}",
        common::PET_SHEET,
        MIURA_REST.replace("CORNER00", &format!("vertex-{c00}")).replace("CORNER10", &format!("vertex-{c10}"))
    );
    let built = fold_built("miura", &fold, &fold_scene);
    let gen = build(&parse(&generator).unwrap()).unwrap();
    assert_eq!(gen.node_sets["corner-10"].len(), 1);
    let marker = gen.node_sets["corner-11"][0];
    drop(gen);
    compare(&generator, built, 10, marker);
}
