//! Documented template scenes printed by `origami new KIND` (each passes `origami check`).

/// Template kinds.
pub const KINDS: [&str; 4] = ["plate", "simple-fold", "miura-ori", "pendulum"];

/// The template of a kind.
pub fn template(kind: &str) -> Option<&'static str> {
    Some(match kind {
        "plate" => include_str!("../templates/plate.toml"),
        "simple-fold" => include_str!("../templates/simple-fold.toml"),
        "miura-ori" => include_str!("../templates/miura-ori.toml"),
        "pendulum" => include_str!("../templates/pendulum.toml"),
        _ => return None,
    })
}
