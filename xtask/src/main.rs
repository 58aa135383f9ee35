//! `cargo xtask <verb>`: project automation.
//!
//! * `ci` — the checks CI runs: `cargo fmt --check`, `cargo clippy --all-targets -- -D warnings`,
//!   and the test suite.
//! * `validate [--quick] [--update-references] [--only fold|payload-body]` — the paper's validation cases through the
//!   `origami` CLI: figures in `validation/figures/` and `docs/validation.md`; `--quick` runs coarse
//!   meshes over short spans and compares them with `validation/reference/` (exit 1 on drift);
//!   `--update-references` regenerates those references.
//! * `work-precision [--quick] [--sizes]` — error against a reference versus wall time for mesh,
//!   time step, integrator, Newton variant and quadrature; cost against size (`--sizes`: only
//!   that); results appended to
//!   `docs/performance.md` and figures in `validation/figures/`.
//! * `stress` — the numerical-stability stress scenes of `validation/stress/`; every criterion is
//!   evaluated from the runs and `docs/robustness.md` is written (exit 1 if one fails); it ends
//!   with the full fuzz run.
//! * `contact-cost` — the closed-flat fold with contact off and on (self, ground, both) through
//!   the release CLI in one run: the per-step and per-evaluation cost table of
//!   `docs/performance.md` ("Contact cost"), on stdout.
//! * `fuzz [--inputs N] [--seed S] [--threads T] [--replay FILE]` — 10⁶ generated and mutated
//!   scene texts and FOLD files through the readers, the model build and the mesher under
//!   `catch_unwind`; findings in `target/fuzz-findings/`, the fuzz section of `docs/robustness.md`.
//! * `speed [--baseline REV] [--quick]` — wall time of the paper scenes through `origami run`, and
//!   with `--baseline` the same scenes by an older commit built in the same run: speed-up ratios
//!   and history agreement in `docs/speed.md`.
//! * `peers [--quick] [--steps]` — the Dufva–Shabana and the seed's soft plate pendulum in
//!   `origami run` and in Exudyn (installed from PyPI into `target/peers-venv`; not in CI), same
//!   mesh and step in one run: time ratios and corner-history agreement in `docs/performance.md`;
//!   `--quick`: 4×4 only; `--steps`: also accuracy against cost at fixed steps.
use std::process::{Command, ExitCode};

mod contact_cost;
mod data;
mod fold_validation;
mod fuzz;
mod numerics;
mod payload_body;
mod peers;
mod peers_exudyn;
mod peers_spec;
mod plot;
mod report;
mod runner;
mod sizes;
mod speed;
mod stress;
mod validate;
mod workprec;

const USAGE: &str =
    "usage: cargo xtask ci | validate [--quick] [--update-references] [--only fold|payload-body] | work-precision [--quick] [--sizes] | stress [--payload-body] | fuzz \
     [--inputs N] [--seed S] [--threads T] [--replay FILE] | speed [--baseline REV [--baseline-bin PATH]] [--quick] \
     | peers [--quick] [--steps] | contact-cost";

fn run(args: &[&str]) -> bool {
    eprintln!("$ cargo {}", args.join(" "));
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(args)
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn finish(r: Result<bool, String>) -> ExitCode {
    match r {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flags: Vec<&str> = args.iter().skip(1).map(String::as_str).collect();
    let known = |allowed: &[&str]| flags.iter().all(|f| allowed.contains(f));
    match args.first().map(String::as_str) {
        Some("ci") => {
            let ok = run(&["fmt", "--all", "--", "--check"])
                && run(&["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"])
                && run(&["test", "--workspace"]);
            if ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Some("validate")
            if known(&["--quick", "--update-references", "--only", "fold", "payload-body"])
                && validate::only_ok(&flags) =>
        {
            finish(validate::main(validate::Options {
                quick: flags.contains(&"--quick"),
                update_references: flags.contains(&"--update-references"),
                only_fold: flags.contains(&"fold"),
                payload_body_only: flags.contains(&"payload-body"),
            }))
        }
        Some("work-precision") if known(&["--quick", "--sizes"]) => finish(workprec::main(workprec::Options {
            quick: flags.contains(&"--quick"),
            sizes: flags.contains(&"--sizes"),
        })),
        Some("stress") if known(&["--payload-body"]) => finish(stress::main(flags.contains(&"--payload-body"))),
        Some("fuzz") => finish(fuzz::main(&flags)),
        Some("contact-cost") if flags.is_empty() => finish(contact_cost::main()),
        Some("peers") if known(&["--quick", "--steps"]) => {
            finish(peers::main(peers::Options { quick: flags.contains(&"--quick"), steps: flags.contains(&"--steps") }))
        }
        Some("speed") => {
            let mut opts = speed::Options { baseline: None, quick: false, baseline_bin: None };
            let mut it = flags.iter();
            while let Some(&f) = it.next() {
                match (f, it.clone().next()) {
                    ("--quick", _) => opts.quick = true,
                    ("--baseline", Some(&rev)) if !rev.starts_with("--") => {
                        opts.baseline = Some(rev.to_string());
                        it.next();
                    }
                    ("--baseline-bin", Some(&bin)) if !bin.starts_with("--") => {
                        opts.baseline_bin = Some(bin.into());
                        it.next();
                    }
                    _ => {
                        eprintln!("{USAGE}\n(unknown or incomplete option {f:?})");
                        return ExitCode::from(2);
                    }
                }
            }
            finish(speed::main(opts))
        }
        other => {
            eprintln!("{USAGE}\n(unknown verb or option: {other:?} {flags:?})");
            ExitCode::from(2)
        }
    }
}
