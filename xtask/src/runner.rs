//! Building the `origami` CLI and running scene variants through it.

use crate::data::{self, Summary, Table};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The workspace root (parent of the xtask crate).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) => {
            let p = PathBuf::from(d);
            if p.is_absolute() {
                p
            } else {
                root().join(p)
            }
        }
        None => root().join("target"),
    }
}

/// `cargo build --release -p origami-cli`; the binary's path.
pub fn build_cli() -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    eprintln!("$ cargo build --release -p origami-cli");
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", "origami-cli"])
        .current_dir(root())
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("building origami-cli failed".into());
    }
    let bin = target_dir().join("release").join("origami");
    if !bin.exists() {
        return Err(format!("{} not found after the build", bin.display()));
    }
    Ok(bin)
}

/// One finished run.
#[derive(Clone, Debug)]
pub struct Run {
    pub label: String,
    pub dir: PathBuf,
    pub probes: Table,
    pub summary: Summary,
    /// Wall time measured around the child process (s).
    pub wall: f64,
    /// Peak resident set size of the child (kB), when measurable.
    pub peak_rss_kb: Option<u64>,
    /// User + system CPU time of the child (s), when measurable (less sensitive to a busy machine).
    pub cpu_s: Option<f64>,
}

impl Run {
    /// Vertical displacement history of the scene's position probe.
    pub fn vertical(&self, probe: &str, axis: usize) -> Result<(Vec<f64>, Vec<f64>), String> {
        data::vertical_history(&self.probes, probe, axis)
    }
    /// Wall time of the CLI's own run (its summary), else the measured one.
    pub fn wall_time(&self) -> f64 {
        if self.summary.wall_time_s.total.is_finite() {
            self.summary.wall_time_s.total
        } else {
            self.wall
        }
    }
}

/// Runs scene variants, once each (results cached by the scene text).
pub struct Runner {
    pub bin: PathBuf,
    pub work: PathBuf,
    cache: HashMap<String, Run>,
    counter: usize,
    time_v: bool,
    pub total_runs: usize,
    pub total_wall: f64,
}

impl Runner {
    pub fn new(bin: PathBuf, work: PathBuf) -> Result<Runner, String> {
        std::fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
        let time_v =
            Command::new("/usr/bin/time").args(["-v", "true"]).output().map(|o| o.status.success()).unwrap_or(false);
        Ok(Runner { bin, work, cache: HashMap::new(), counter: 0, time_v, total_runs: 0, total_wall: 0.0 })
    }

    /// Run `scene` (a full scene table); `label` names the output folder and the progress line.
    pub fn run(&mut self, label: &str, scene: &toml::Table) -> Result<Run, String> {
        let text = toml::to_string(scene).map_err(|e| format!("cannot write scene {label}: {e}"))?;
        if let Some(r) = self.cache.get(&text) {
            let mut r = r.clone();
            r.label = label.to_string();
            return Ok(r);
        }
        self.counter += 1;
        let slug: String =
            label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '_' }).collect();
        let dir = self.work.join(format!("{:03}-{slug}", self.counter));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let scene_path = dir.join("scene.toml");
        std::fs::write(&scene_path, &text).map_err(|e| format!("cannot write {}: {e}", scene_path.display()))?;
        let out = dir.join("out");
        eprint!("  run {label} … ");
        let start = Instant::now();
        let mut cmd = if self.time_v {
            let mut c = Command::new("/usr/bin/time");
            c.arg("-v").arg(&self.bin);
            c
        } else {
            Command::new(&self.bin)
        };
        cmd.arg("run").arg(&scene_path).arg("--out").arg(&out).arg("--quiet");
        let output = cmd.output().map_err(|e| format!("cannot run {}: {e}", self.bin.display()))?;
        let wall = start.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        let peak_rss_kb = stderr
            .lines()
            .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
            .and_then(|v| v.trim().parse::<u64>().ok());
        let field = |name: &str| {
            stderr.lines().find_map(|l| l.trim().strip_prefix(name)).and_then(|v| v.trim().parse::<f64>().ok())
        };
        let cpu_s = match (field("User time (seconds):"), field("System time (seconds):")) {
            (Some(u), Some(s)) => Some(u + s),
            _ => None,
        };
        let summary = std::fs::read_to_string(out.join("summary.json"))
            .map_err(|e| format!("{label}: no summary.json ({e}); stderr:\n{stderr}"))
            .and_then(|t| Summary::from_json(&t).map_err(|e| format!("{label}: {e}")))?;
        if !output.status.success() || summary.status != origami_run::RunStatus::Completed {
            eprintln!("FAILED ({wall:.1} s)");
            return Err(format!(
                "{label}: the run failed ({}): {}",
                summary.status,
                summary.failure.clone().unwrap_or_else(|| stderr.lines().take(5).collect::<Vec<_>>().join(" / "))
            ));
        }
        let probes = Table::read(&out.join("probes.csv"))?;
        eprintln!(
            "{:.1} s ({} DOF, {} steps, {} Newton its, {} factorizations)",
            wall, summary.dof_free, summary.accepted_steps, summary.newton_iterations, summary.factorizations
        );
        self.total_runs += 1;
        self.total_wall += wall;
        let run = Run { label: label.to_string(), dir: out, probes, summary, wall, peak_rss_kb, cpu_s };
        self.cache.insert(text, run.clone());
        Ok(run)
    }
}

/// Load a base scene from `validation/scenes/`; returns the table and its path.
pub fn base_scene(name: &str) -> Result<(toml::Table, String), String> {
    let path = root().join("validation").join("scenes").join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let rel = path.strip_prefix(root()).map(|p| p.display().to_string()).unwrap_or_else(|_| path.display().to_string());
    Ok((table, rel))
}

/// Frames (`frames/*.vtu`) of a run, sorted by file name.
pub fn frames(run: &Run) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(run.dir.join("frames"))
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "vtu")).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// `git rev-parse HEAD` (and whether the tree has local changes).
pub fn commit() -> String {
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(root())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let dirty = Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .current_dir(root())
        .output()
        .ok()
        .map(|o| !o.stdout.is_empty())
        .unwrap_or(false);
    if dirty {
        format!("{head} (with uncommitted changes)")
    } else {
        head
    }
}

/// CPU model and core count from /proc/cpuinfo.
pub fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name").and_then(|r| r.split_once(':')).map(|(_, m)| m.trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = info.lines().filter(|l| l.starts_with("processor")).count();
    let mem = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| m.lines().find_map(|l| l.strip_prefix("MemTotal:").map(|v| v.trim().to_string())))
        .and_then(|v| v.split_whitespace().next().and_then(|k| k.parse::<f64>().ok()))
        .map(|kb| format!(", {:.0} GiB", kb / 1048576.0))
        .unwrap_or_default();
    format!("{model}, {cores} cores{mem}")
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock.
pub fn today() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = (secs / 86400) as i64;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    format!("{:04}-{:02}-{:02}", if m <= 2 { y + 1 } else { y }, m, d)
}
