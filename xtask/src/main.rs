//! `cargo xtask <verb>`: project automation.
//!
//! * `ci` — the checks CI runs: `cargo fmt --check`, `cargo clippy --all-targets -- -D warnings`,
//!   and the test suite.
//!
//! The validation, work-precision and stress verbs arrive with their issues (#6, #7).
use std::process::{Command, ExitCode};

fn run(args: &[&str]) -> bool {
    eprintln!("$ cargo {}", args.join(" "));
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(args)
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn main() -> ExitCode {
    let verb = std::env::args().nth(1);
    match verb.as_deref() {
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
        other => {
            eprintln!("usage: cargo xtask ci\n(unknown verb: {other:?})");
            ExitCode::from(2)
        }
    }
}
