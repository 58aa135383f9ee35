//! The recording of accepted states (on the writer thread): a probes row, an energy row and, when
//! due, a VTU frame per state.

use crate::body_frames::BodyFrames;
use crate::energy::{BalanceMonitor, PowerIntegrals};
use crate::error::{Result, RunError};
use crate::files::{self, Csv, Frame, Series};
use ancf_assembly::{System, Workspace};
use ancf_element::{ElasticEnergy, Vec3};
use origami_scene::{BuiltBody, BuiltScene, ProbeKind, ResolvedBodyProbe, ResolvedProbe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The header of energy.csv.
pub const ENERGY_HEADER: [&str; 9] =
    ["time", "kinetic", "membrane", "bending", "crease", "gravity", "dissipated", "actuator_work", "total_balance"];

/// What the recording reports when the run ends (summary fields).
#[derive(Clone, Debug, Default)]
pub struct Recorded {
    /// The energy-balance monitor.
    pub balance: BalanceMonitor,
    /// Data rows of probes.csv.
    pub probe_rows: usize,
    /// Data rows of energy.csv.
    pub energy_rows: usize,
    /// VTU frames written.
    pub frames: usize,
    /// The writer's busy time (energies, frame fields, files).
    pub busy: Duration,
    /// The files' part of it.
    pub files: Duration,
}

/// Frame files and the series index.
struct Frames {
    dir: PathBuf,
    on: bool,
    interval: Option<f64>,
    next: f64,
    count: usize,
    series: Option<Series>,
    last_t: Option<f64>,
    cells: Vec<[usize; 4]>,
    reference_area: Vec<f64>,
    node_angle: Vec<f64>,
    node_angle_count: Vec<usize>,
    element_energy: Vec<ElasticEnergy>,
    bodies: BodyFrames,
}

/// The recording itself.
pub struct Recording<'a> {
    scene: &'a BuiltScene,
    system: &'a System,
    probes: &'a [ResolvedProbe],
    body_probes: &'a [ResolvedBodyProbe],
    bodies: &'a [BuiltBody],
    ws: Workspace,
    probes_csv: Csv,
    energy_csv: Csv,
    row: Vec<f64>,
    crease_angles: Vec<f64>,
    power: PowerIntegrals,
    balance: BalanceMonitor,
    frames: Frames,
    last_state: Option<(f64, Vec<f64>, Vec<f64>)>,
    busy: Duration,
    file_time: Duration,
    last_flush: Instant,
}

/// Column of the smallest self-contact gap (m), last in probes.csv when self-contact is on.
pub const SELF_CONTACT_GAP_COLUMN: &str = "self_contact.min_gap";

/// The probes.csv header: `time`, then `name.x/.y/.z` per position probe and `name.fold_angle`,
/// then `name.x/.y/.z` per body-point probe, then `self_contact.min_gap` with self-contact on.
fn probe_header(probes: &[ResolvedProbe], body_probes: &[ResolvedBodyProbe], self_contact: bool) -> Vec<String> {
    let mut header = vec!["time".to_string()];
    for p in probes {
        match p.kind {
            ProbeKind::Position => header.extend(["x", "y", "z"].map(|c| format!("{}.{c}", p.name))),
            ProbeKind::FoldAngle => header.push(format!("{}.fold_angle", p.name)),
        }
    }
    for p in body_probes {
        header.extend(["x", "y", "z"].map(|c| format!("{}.{c}", p.name)));
    }
    if self_contact {
        header.push(SELF_CONTACT_GAP_COLUMN.to_string());
    }
    header
}

/// Frames of an earlier run into the same folder would not belong to this series.
fn remove_old_frames(dir: &Path) {
    let _ = std::fs::remove_file(dir.join("series.pvd"));
    if let Ok(entries) = std::fs::read_dir(dir.join("frames")) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if name.starts_with("frame_") && (name.ends_with(".vtu") || name.ends_with(".tmp")) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

impl Frames {
    fn new(built: &BuiltScene, dir: &Path, static_run: bool) -> Result<Self> {
        let model = built.system.model();
        let nodes = model.nodes();
        // The plates: every element but the rigid bodies (added after them).
        let plates = model.elements().len() - built.bodies.len();
        let cells: Vec<[usize; 4]> = model.elements()[..plates]
            .iter()
            .map(|e| {
                let mut c = [0usize; 4];
                for (k, n) in e.nodes.iter().take(4).enumerate() {
                    c[k] = *n;
                }
                c
            })
            .collect();
        let reference_area = cells
            .iter()
            .map(|c| {
                let p = |k: usize| nodes.get(c[k]).map_or(Vec3::zeros(), |n| n.reference);
                0.5 * (p(2) - p(0)).cross(&(p(3) - p(1))).norm()
            })
            .collect();
        let on = built.settings.output.vtk;
        remove_old_frames(dir);
        if on {
            std::fs::create_dir_all(dir.join("frames")).map_err(RunError::io(dir.join("frames")))?;
        }
        Ok(Frames {
            dir: dir.to_path_buf(),
            on,
            interval: if static_run { None } else { built.settings.output.frame_interval },
            next: f64::NEG_INFINITY,
            count: 0,
            series: None,
            last_t: None,
            cells,
            reference_area,
            node_angle: vec![0.0; nodes.len()],
            node_angle_count: vec![0; nodes.len()],
            element_energy: Vec::new(),
            bodies: BodyFrames::new(built),
        })
    }

    /// Whether a frame is due at `t` (and, if so, when the next one is).
    fn due(&mut self, t: f64) -> bool {
        let due = self.on
            && match self.interval {
                None => true,
                Some(dt) => t >= self.next - 1e-9 * dt,
            };
        if let (true, Some(dt)) = (due, self.interval) {
            self.next = ((t / dt + 1e-9).floor() + 1.0) * dt;
        }
        due
    }

    /// The mean fold angle of the crease nodes at each node (0 elsewhere).
    fn node_angles(&mut self, system: &System, crease_angles: &[f64]) {
        self.node_angle.iter_mut().for_each(|a| *a = 0.0);
        self.node_angle_count.iter_mut().for_each(|a| *a = 0);
        for (cn, a) in system.model().crease_nodes().iter().zip(crease_angles) {
            if cn.node < self.node_angle.len() && a.is_finite() {
                self.node_angle[cn.node] += a;
                self.node_angle_count[cn.node] += 1;
            }
        }
        for (a, &c) in self.node_angle.iter_mut().zip(&self.node_angle_count) {
            if c > 0 {
                *a /= c as f64;
            }
        }
    }

    /// Write a frame of the workspace's current full state and list it in the series; returns the
    /// time spent on the files.
    fn write(&mut self, system: &System, ws: &mut Workspace, crease_angles: &[f64], t: f64) -> Result<Duration> {
        let full = system.full_state(ws).to_vec();
        let nodes = system.model().nodes();
        let mut points = Vec::with_capacity(nodes.len());
        let mut disp = Vec::with_capacity(nodes.len());
        for n in nodes {
            let x = full.get(n.position).copied().unwrap_or(n.reference);
            points.push([x[0], x[1], x[2]]);
            disp.push([x[0] - n.reference[0], x[1] - n.reference[1], x[2] - n.reference[2]]);
        }
        self.node_angles(system, crease_angles);
        system.element_energies(&full, ws, &mut self.element_energy);
        self.element_energy.truncate(self.cells.len());
        let membrane: Vec<f64> = self.element_energy.iter().map(|e| e.membrane).collect();
        let bending: Vec<f64> = self.element_energy.iter().map(|e| e.bending).collect();
        let density: Vec<f64> = self
            .element_energy
            .iter()
            .zip(&self.reference_area)
            .map(|(e, a)| if *a > 0.0 { (e.membrane + e.bending) / a } else { 0.0 })
            .collect();
        let frame = Frame {
            points: &points,
            displacement: &disp,
            fold_angle: &self.node_angle,
            cells: &self.cells,
            strain_energy_density: &density,
            membrane_energy: &membrane,
            bending_energy: &bending,
        };
        let start = Instant::now();
        let name = format!("frames/frame_{:05}.vtu", self.count);
        files::write_file(&self.dir.join(&name), files::vtu(&frame, t).as_bytes())?;
        let series = match &mut self.series {
            Some(s) => s,
            None => self.series.insert(Series::create(&self.dir.join("series.pvd"))?),
        };
        series.add(t, &name)?;
        self.bodies.write(&self.dir, self.count, &full, t)?;
        self.count += 1;
        self.last_t = Some(t);
        Ok(start.elapsed())
    }
}

impl<'a> Recording<'a> {
    /// Create probes.csv and energy.csv in `dir` (and `frames/` when frames are on).
    pub fn new(built: &'a BuiltScene, dir: &Path, static_run: bool) -> Result<Self> {
        let system = &built.system;
        let probes_csv = Csv::create(
            &dir.join("probes.csv"),
            &probe_header(&built.probes, &built.body_probes, !built.self_contact.is_empty()),
        )?;
        let energy_csv = Csv::create(&dir.join("energy.csv"), &ENERGY_HEADER.map(String::from))?;
        Ok(Recording {
            scene: built,
            system,
            probes: &built.probes,
            body_probes: &built.body_probes,
            bodies: &built.bodies,
            ws: system.workspace(),
            probes_csv,
            energy_csv,
            row: Vec::new(),
            crease_angles: Vec::new(),
            power: PowerIntegrals::default(),
            balance: BalanceMonitor::default(),
            frames: Frames::new(built, dir, static_run)?,
            last_state: None,
            busy: Duration::ZERO,
            file_time: Duration::ZERO,
            last_flush: Instant::now(),
        })
    }

    /// Record one accepted state: a probes row, an energy row and, when due, a frame.
    pub fn record(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<()> {
        let start = Instant::now();
        let e = self.system.energy(&mut self.ws, q, v, t)?;
        self.power.add(t, e.dissipated_power, e.external_power);
        self.compute_crease_angles();
        self.probe_row(t);
        let files = Instant::now();
        self.probes_csv.row(&self.row)?;
        self.file_time += files.elapsed();
        let (dissipated, work) = (self.power.dissipated, self.power.work);
        let total =
            e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential + dissipated - work;
        let mechanical = e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential;
        let terms = [e.kinetic, e.membrane + e.bending, e.connector_potential, e.gravity_potential, dissipated, work];
        self.balance.add(t, mechanical, work, total, terms);
        let files = Instant::now();
        self.energy_csv.row(&[
            t,
            e.kinetic,
            e.membrane,
            e.bending,
            e.connector_potential,
            e.gravity_potential,
            dissipated,
            work,
            total,
        ])?;
        self.file_time += files.elapsed();
        self.keep_last_state(t, q, v);
        let due = self.frames.due(t);
        if due {
            self.file_time += self.frames.write(self.system, &mut self.ws, &self.crease_angles, t)?;
        }
        // The tables reach the disk in step with the frames, and at least every FLUSH_INTERVAL.
        if due || self.last_flush.elapsed() >= files::FLUSH_INTERVAL {
            self.flush_tables()?;
        }
        self.busy += start.elapsed();
        Ok(())
    }

    /// The probes row of the workspace's current full state into `self.row`.
    fn probe_row(&mut self, t: f64) {
        let full = self.system.full_state(&self.ws);
        let nodes = self.system.model().nodes();
        self.row.clear();
        self.row.push(t);
        for p in self.probes {
            match p.kind {
                ProbeKind::Position => {
                    let mut m = [0.0; 3];
                    for &n in &p.nodes {
                        if let Some(x) = nodes.get(n).and_then(|n| full.get(n.position)) {
                            for c in 0..3 {
                                m[c] += x[c];
                            }
                        }
                    }
                    let k = p.nodes.len().max(1) as f64;
                    self.row.extend(m.map(|c| c / k));
                }
                ProbeKind::FoldAngle => {
                    let vals: Vec<f64> =
                        p.crease_nodes.iter().filter_map(|&i| self.crease_angles.get(i)).copied().collect();
                    let mean = if vals.is_empty() { f64::NAN } else { vals.iter().sum::<f64>() / vals.len() as f64 };
                    self.row.push(mean);
                }
            }
        }
        for p in self.body_probes {
            let x = self.bodies[p.body].placed.point(full, p.initial);
            self.row.extend([x.x, x.y, x.z]);
        }
        if !self.scene.self_contact.is_empty() {
            // No pair near each other: NaN (the gap is then above the pairs' box margin).
            self.row.push(self.scene.self_contact_gap(full).unwrap_or(f64::NAN));
        }
    }

    fn keep_last_state(&mut self, t: f64, q: &[f64], v: &[f64]) {
        match &mut self.last_state {
            Some((lt, lq, lv)) if lq.len() == q.len() => {
                *lt = t;
                lq.copy_from_slice(q);
                lv.copy_from_slice(v);
            }
            _ => self.last_state = Some((t, q.to_vec(), v.to_vec())),
        }
    }

    /// What the summary reports of the recording.
    pub fn recorded(&mut self) -> Recorded {
        Recorded {
            balance: std::mem::take(&mut self.balance),
            probe_rows: self.probes_csv.rows(),
            energy_rows: self.energy_csv.rows(),
            frames: self.frames.count,
            busy: self.busy,
            files: self.file_time,
        }
    }

    /// Write the buffered CSV rows to disk.
    fn flush_tables(&mut self) -> Result<()> {
        let files = Instant::now();
        let r = self.probes_csv.flush().and(self.energy_csv.flush());
        self.last_flush = Instant::now();
        self.file_time += files.elapsed();
        r
    }

    /// Fold angle of every crease node of the current full state (in the workspace), in
    /// [`ancf_assembly::Model::crease_nodes`] order — also at crease nodes without a crease TSDA
    /// (a free hinge), which [`System::fold_angles`] (one angle per TSDA) does not cover.
    ///
    /// Past ±180° the angle keeps counting (200°, not −160°): each is taken on the branch nearest
    /// to the previous record's, as the crease TSDAs do (bit for bit the geometric value while no
    /// turn is crossed).
    fn compute_crease_angles(&mut self) {
        let full = self.system.full_state(&self.ws);
        let crease_nodes = self.system.model().crease_nodes();
        self.crease_angles.resize(crease_nodes.len(), f64::NAN);
        for (cn, angle) in crease_nodes.iter().zip(self.crease_angles.iter_mut()) {
            let [t, a, b] = [&cn.tangent, &cn.transverse_a, &cn.transverse_b].map(|s| s.value(full));
            let raw = tsda::fold_angle(&t, &a, &b).unwrap_or(f64::NAN);
            *angle = tsda::unwrap_near(raw, *angle);
        }
    }

    /// Write the last recorded state as a frame if it is not one already (the last frame), and
    /// flush the tables: called at the end of every run, completed, failed or interrupted.
    pub fn finish(&mut self) -> Result<()> {
        let start = Instant::now();
        let frame = match self.last_state.take() {
            Some((t, q, v)) if self.frames.on && self.frames.last_t != Some(t) => {
                self.system.expand(&mut self.ws, &q, &v, t);
                self.compute_crease_angles();
                let r = self.frames.write(self.system, &mut self.ws, &self.crease_angles, t);
                self.last_state = Some((t, q, v));
                r.map(|files| self.file_time += files)
            }
            last => {
                self.last_state = last;
                Ok(())
            }
        };
        let tables = self.flush_tables();
        self.busy += start.elapsed();
        frame.and(tables)
    }
}
