//! `Scene`: a scene text with its overrides (`Scene.set`, validated like `--set`), checked and
//! built by the run library, and run by [`crate::run`].

use crate::errors::{guarded, os_error, run_error, scene_error};
use origami_run::{IntegratorSummary, RunError};
use origami_scene::{BuiltScene, IntegratorKind, ProbeKind};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};
use std::path::{Path, PathBuf};

/// A scene: its TOML text, the folder a relative FOLD file is read from, and the overrides set
/// on it (applied in order, as `origami run --set` applies them).
#[pyclass(module = "ancf_origami", from_py_object)]
#[derive(Clone)]
pub struct Scene {
    /// The scene file's text, as read.
    pub text: String,
    /// How errors and the summary name the scene (the file, or `<string>`).
    pub name: String,
    /// Folder of a relative FOLD file.
    pub base: PathBuf,
    /// The overrides (dotted key, value text), in order.
    pub overrides: Vec<(String, String)>,
}

impl Scene {
    /// Apply the overrides and parse (without building): the errors `--set` gives.
    fn validate(&self, py: Python<'_>, overrides: &[(String, String)]) -> PyResult<()> {
        let scene_err = |e: &origami_scene::SceneError, set: Option<&(String, String)>| {
            scene_error(py, &self.name, &self.text, e, set)
        };
        let edited = origami_scene::apply_overrides(&self.text, overrides).map_err(|e| scene_err(&e, None))?;
        let parsed = guarded("reading the scene", || origami_scene::parse_in(&edited.text, &self.base))?;
        parsed.map(|_| ()).map_err(|e| {
            let set = edited.set_by(&e).cloned();
            scene_err(&edited.locate(e), set.as_ref())
        })
    }

    /// Validate and build the scene with its overrides (the GIL released while it builds).
    pub fn build(&self, py: Python<'_>) -> PyResult<BuiltScene> {
        let path = Path::new(&self.name);
        let built = py.detach(|| {
            guarded("building the scene", || {
                origami_run::load_scene_text(&self.text, path, &self.base, &self.overrides)
            })
        })?;
        built.map_err(|e: RunError| run_error(py, e))
    }
}

/// The text of an override value: a string as written in a scene file (`"0.2 mm"`, `"true"`,
/// `"[1, 2]"`) or a Python bool, int or float.
fn value_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = value.cast::<PyString>() {
        return s.extract::<String>();
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.to_string());
    }
    if value.is_instance_of::<PyInt>() || value.is_instance_of::<PyFloat>() {
        // repr: the shortest text that reads back as the same number (TOML reads it so too).
        return value.repr()?.extract::<String>();
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "a scene value is a str (as in the file, e.g. \"0.2 mm\"), bool, int or float, not {}",
        value.get_type().name()?
    )))
}

#[pymethods]
impl Scene {
    /// Read the scene file `path` (TOML, docs/scene-format.md) and validate it; a relative FOLD
    /// file is read from the file's folder. Raises SceneError (with key and line) or OSError.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Scene> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| os_error(e.kind(), format!("cannot read scene file {}: {e}", path.display())))?;
        let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let scene = Scene { text, name: path.display().to_string(), base, overrides: Vec::new() };
        scene.validate(py, &[])?;
        Ok(scene)
    }

    /// A scene from TOML text; a relative FOLD file is read from `base_dir` (default: the
    /// current folder). Raises SceneError (with key and line).
    #[staticmethod]
    #[pyo3(name = "from_str", signature = (text, base_dir = None))]
    fn from_text(py: Python<'_>, text: String, base_dir: Option<PathBuf>) -> PyResult<Scene> {
        let scene =
            Scene { text, name: "<string>".to_string(), base: base_dir.unwrap_or_default(), overrides: Vec::new() };
        scene.validate(py, &[])?;
        Ok(scene)
    }

    /// Override one scene key (dotted, array entries 0-based: `supports[0].kind`) with a value
    /// written as in the file (`"0.2 mm"`, `"pinned"`, `"[4, 4]"`) or a bool, int or float. It is
    /// validated at once, exactly as `origami run --set KEY=VALUE`: a wrong key or value raises
    /// SceneError naming the key, and the scene stays as it was.
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut overrides = self.overrides.clone();
        overrides.push((key.to_string(), value_text(value)?));
        self.validate(py, &overrides)?;
        self.overrides = overrides;
        Ok(())
    }

    /// A copy with the same text and overrides (e.g. one per variant of a study).
    fn copy(&self) -> Scene {
        self.clone()
    }

    fn __copy__(&self) -> Scene {
        self.clone()
    }

    /// The overrides set so far, as (key, value text) pairs in order.
    #[getter]
    fn overrides(&self) -> Vec<(String, String)> {
        self.overrides.clone()
    }

    /// The scene text with the overrides applied (what a run reads).
    #[getter]
    fn text(&self, py: Python<'_>) -> PyResult<String> {
        origami_scene::apply_overrides(&self.text, &self.overrides)
            .map(|o| o.text)
            .map_err(|e| scene_error(py, &self.name, &self.text, &e, None))
    }

    /// The scene's name in errors and summaries (its file, or `<string>`).
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Validate and build the scene without running it; returns what `origami check` reports, as
    /// a dict: sizes (`dof_total`, `dof_free`, `plate_elements`, `crease_tsdas`, `connectors`),
    /// `effects` (on and assembled), `assembled` (the force terms), `integrator` (as in
    /// summary.json), `probes`, `notes`, `warnings` and, for a FOLD scene, `fold`.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let built = self.build(py)?;
        crate::results::json_to_python(py, &check_report(&self.name, &built).to_string())
    }

    /// Run the scene (see the type stubs for the whole contract): the GIL is released while it
    /// runs, Ctrl-C stops it cleanly after the step in progress (RunInterrupted, with the result
    /// so far), a failed step raises RunFailed (with time, residual and worst DOF). `out`: the
    /// output folder (probes.csv, energy.csv, summary.json, frames); None: a temporary folder,
    /// without frames, removed once the tables are read. `progress`: True prints a progress line
    /// to stderr, a callable gets a dict per update (about 5 a second).
    #[pyo3(signature = (out = None, progress = None))]
    fn run(
        &self,
        py: Python<'_>,
        out: Option<PathBuf>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<crate::results::RunResult>> {
        crate::run::run(py, self, out, progress)
    }

    fn __repr__(&self) -> String {
        let sets: Vec<String> = self.overrides.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if sets.is_empty() {
            format!("Scene({:?})", self.name)
        } else {
            format!("Scene({:?}, set=[{}])", self.name, sets.join(", "))
        }
    }
}

/// The check report of a built scene, as JSON (the fields `origami check` prints).
fn check_report(name: &str, built: &BuiltScene) -> serde_json::Value {
    let s = &built.system;
    let settings = &built.settings.integrator;
    let static_run = matches!(settings.kind, IntegratorKind::Static { .. });
    // The limit in force when the scene leaves it unset (as the run's summary reports it).
    let max_backtracks = settings.max_backtracks.unwrap_or(if static_run {
        solver::statics::LineSearch::default().max_backtracks
    } else {
        solver::integrator::NewtonOptions::default().max_backtracks
    });
    let probes: Vec<serde_json::Value> = built
        .probes
        .iter()
        .map(|p| {
            let kind = match p.kind {
                ProbeKind::Position => "position",
                ProbeKind::FoldAngle => "fold-angle",
            };
            serde_json::json!({ "name": p.name, "kind": kind, "nodes": p.nodes.len() })
        })
        .collect();
    serde_json::json!({
        "scene": name,
        "title": built.title,
        "dof_total": s.dof_total(),
        "dof_free": s.dof_free(),
        "plate_elements": s.model().elements().len() - built.bodies.len(),
        "crease_tsdas": built.crease_connectors.len(),
        "connectors": s.model().connectors().len(),
        "nodes": s.model().nodes().len(),
        "effects": built.effects,
        "assembled": s.effects(),
        "integrator": IntegratorSummary::new(settings, max_backtracks),
        "probes": probes,
        "notes": built.notes,
        "warnings": built.warnings,
        "fold": built.fold.as_ref().map(|f| f.report()),
    })
}
