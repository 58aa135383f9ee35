//! The options of `cargo xtask validate` and the check of its `--only` filter.

/// What `cargo xtask validate` runs.
pub struct Options {
    pub quick: bool,
    pub update_references: bool,
    /// `--only fold`: the FOLD sections of the full run only.
    pub only_fold: bool,
    /// `--only payload-body`: the rigid-payload comparison only.
    pub payload_body_only: bool,
}

/// The filters `--only` takes.
const ONLY: [&str; 2] = ["fold", "payload-body"];

/// `--only` comes first with one filter of [`ONLY`] right after it, a filter only there, and
/// neither with `--quick` or `--update-references`.
pub fn only_ok(flags: &[&str]) -> bool {
    match flags.iter().position(|f| *f == "--only") {
        None => !flags.iter().any(|f| ONLY.contains(f)),
        Some(a) => a == 0 && flags.len() == 2 && ONLY.contains(&flags[1]),
    }
}

#[cfg(test)]
mod tests {
    use super::only_ok;

    #[test]
    fn only_takes_one_known_filter_alone() {
        assert!(only_ok(&[]));
        assert!(only_ok(&["--quick"]));
        assert!(only_ok(&["--only", "fold"]));
        assert!(only_ok(&["--only", "payload-body"]));
        assert!(!only_ok(&["--only"]));
        assert!(!only_ok(&["--only", "fold", "--quick"]));
        assert!(!only_ok(&["--quick", "--only", "fold"]));
        assert!(!only_ok(&["fold"]));
        assert!(!only_ok(&["--only", "--quick"]));
    }
}
