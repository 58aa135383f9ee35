//! `origami run`: the CLI's side of a run — signals, the progress bar, summary.json and the final
//! line; the run itself is `origami_run::run_on_pool`.

use crate::{CliError, RunArgs};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use origami_run::{Observer, Rejection, RunOptions, RunStatus, RunSummary, StepEvent};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Set by Ctrl-C (SIGINT), SIGTERM or SIGHUP: the run stops after the step in progress, with
/// every result file flushed and summary.json written.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The first signal asks for a clean stop; a second one ends the process at once (exit 130).
fn stop_cleanly_on_signals() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        err_line!("\ninterrupt: stopping after the current step and writing the results (again to quit at once)");
    });
}

/// Progress bar (simulated time, step size, Newton iterations per step, ETA) and stop requests.
struct Progress {
    bar: ProgressBar,
    /// Resolution of the bar's position (the fraction done × this).
    ticks: u64,
    last_message: Option<Instant>,
}

impl Progress {
    fn new(quiet: bool) -> Self {
        let ticks = 10_000;
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::with_draw_target(Some(ticks), ProgressDrawTarget::stderr_with_hz(10));
            let style = ProgressStyle::with_template("[{bar:20}] {percent:>3}% ETA {eta:>3} {wide_msg}")
                .map(|s| s.progress_chars("#>-"))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        };
        Progress { bar, ticks, last_message: None }
    }
}

impl Observer for Progress {
    fn step(&mut self, e: &StepEvent) {
        self.bar.set_position((e.fraction * self.ticks as f64) as u64);
        if self.bar.is_hidden() || self.last_message.is_some_and(|t| t.elapsed() < Duration::from_millis(100)) {
            return;
        }
        self.last_message = Some(Instant::now());
        self.bar.set_message(if e.static_run {
            format!("load factor {:.4}, {} levels, {} Newton it. on the last", e.time, e.accepted, e.newton_iterations)
        } else {
            format!(
                "t={:.5} s h={:.1e} s {} Newton it./step, {} steps ({} rejected)",
                e.time, e.step_size, e.newton_iterations, e.accepted, e.rejected
            )
        });
    }
    fn rejection(&mut self, r: &Rejection) {
        if !self.bar.is_hidden() {
            self.bar.println(format!("rejected step at t = {:.6} s: {}", r.time, r.reason));
        }
    }
    fn stop_requested(&mut self) -> bool {
        INTERRUPTED.load(Ordering::SeqCst)
    }
}

/// Run a scene; returns the final line on success.
pub fn run(args: &RunArgs) -> Result<String, CliError> {
    let started = Instant::now();
    stop_cleanly_on_signals();
    let built = Arc::new(origami_run::load_scene(&args.scene, &args.set)?);
    let dir = args.out_dir();
    if !args.quiet {
        err_line!("{}", built.summary().trim_end());
    }
    let options = RunOptions { scene: args.scene.display().to_string(), out: dir.clone(), started };
    let mut progress = Progress::new(args.quiet);
    // On a rayon worker: the parallel assembly then costs fewer thread wake-ups (run_on_pool).
    let summary = origami_run::run_on_pool(&built, &options, &mut progress).map_err(|e| CliError::Run(e.to_string()));
    progress.bar.finish_and_clear();
    let summary = summary?;
    let written = summary.write(&dir);
    if let Some(w) = &summary.energy_balance.warning {
        err_line!("warning: {w}");
    }
    let line = final_line(&summary, &dir);
    match (summary.status, written) {
        (RunStatus::Completed, Ok(())) => Ok(format!("completed: {line}")),
        (RunStatus::Completed, Err(e)) => Err(CliError::Run(format!("writing summary.json failed: {e}"))),
        (RunStatus::Interrupted, _) => {
            Err(CliError::Interrupted(format!("interrupted at {line} (all output up to the last step is kept)")))
        }
        (RunStatus::Failed, _) => Err(CliError::Run(format!(
            "failed: {}\nstopped after {line} (all output up to the last good step is kept)",
            summary.failure.as_deref().unwrap_or("unknown")
        ))),
    }
}

/// `0.5 s simulated in 5000 steps (0 rejected), … results in DIR`.
fn final_line(s: &RunSummary, dir: &std::path::Path) -> String {
    let (unit, what) = if s.time_is_load_factor { ("load factor", "load levels") } else { ("s simulated", "steps") };
    format!(
        "{} {unit} in {} {what} ({} rejected), {} Newton iterations, wall time {:.2} s (output {:.2} s); results in {}",
        fmt_g(s.final_time),
        s.accepted_steps,
        s.rejected_steps,
        s.newton_iterations,
        s.wall_time_s.total,
        s.wall_time_s.output,
        dir.display()
    )
}

fn fmt_g(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}
