//! The FOLD edge assignments (`edges_assignment`): B M V F U C J.

use std::fmt;

/// An edge's role (FOLD 1.2 `edges_assignment`). The spec writes one uppercase letter; this reader
/// also accepts the lowercase letter (some hand-written files use it) and nothing else.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Assignment {
    /// `B`: border of the sheet (one face).
    Boundary,
    /// `M`: mountain crease (fold angle ≤ 0).
    Mountain,
    /// `V`: valley crease (fold angle ≥ 0).
    Valley,
    /// `F`: flat crease, present but not folded.
    Flat,
    /// `U`: unassigned or unknown crease (also the default when `edges_assignment` is absent).
    Unassigned,
    /// `C`: cut (slit): a free edge on each side (FOLD 1.2).
    Cut,
    /// `J`: join: the two faces are one facet, no crease (FOLD 1.2).
    Join,
}

impl Assignment {
    /// All seven, in the order B M V F U C J.
    pub const ALL: [Assignment; 7] = [
        Assignment::Boundary,
        Assignment::Mountain,
        Assignment::Valley,
        Assignment::Flat,
        Assignment::Unassigned,
        Assignment::Cut,
        Assignment::Join,
    ];

    /// The FOLD letter (uppercase).
    pub fn letter(self) -> char {
        match self {
            Assignment::Boundary => 'B',
            Assignment::Mountain => 'M',
            Assignment::Valley => 'V',
            Assignment::Flat => 'F',
            Assignment::Unassigned => 'U',
            Assignment::Cut => 'C',
            Assignment::Join => 'J',
        }
    }

    /// The assignment for a FOLD string: one letter, upper- or lowercase.
    pub fn from_fold(text: &str) -> Option<Assignment> {
        let mut chars = text.chars();
        let c = chars.next()?;
        if chars.next().is_some() {
            return None;
        }
        Assignment::ALL.into_iter().find(|a| a.letter() == c.to_ascii_uppercase())
    }

    /// M, V, F or U: a crease line of the sheet (gets crease springs downstream).
    pub fn is_crease(self) -> bool {
        matches!(self, Assignment::Mountain | Assignment::Valley | Assignment::Flat | Assignment::Unassigned)
    }

    /// B or C: a free edge of the material (the scene's `boundary` set).
    pub fn is_free_edge(self) -> bool {
        matches!(self, Assignment::Boundary | Assignment::Cut)
    }

    /// Whether a fold angle of `degrees` has the sign the spec asks for this assignment:
    /// M ≤ 0, V ≥ 0, F = 0; B, U, C and J are not checked.
    pub fn angle_sign_ok(self, degrees: f64) -> bool {
        match self {
            Assignment::Mountain => degrees <= 0.0,
            Assignment::Valley => degrees >= 0.0,
            Assignment::Flat => degrees == 0.0,
            _ => true,
        }
    }
}

impl fmt::Display for Assignment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.letter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_round_trip_and_lowercase_is_accepted() {
        for a in Assignment::ALL {
            assert_eq!(Assignment::from_fold(&a.letter().to_string()), Some(a));
            assert_eq!(Assignment::from_fold(&a.letter().to_ascii_lowercase().to_string()), Some(a));
        }
        for bad in ["", "X", "MM", "mountain", " M", "Ｍ"] {
            assert_eq!(Assignment::from_fold(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn classes() {
        let creases: String = Assignment::ALL.iter().filter(|a| a.is_crease()).map(|a| a.letter()).collect();
        assert_eq!(creases, "MVFU");
        let free: String = Assignment::ALL.iter().filter(|a| a.is_free_edge()).map(|a| a.letter()).collect();
        assert_eq!(free, "BC");
        assert!(!Assignment::Mountain.angle_sign_ok(90.0));
        assert!(Assignment::Valley.angle_sign_ok(90.0));
        assert!(!Assignment::Flat.angle_sign_ok(-1.0));
        assert!(Assignment::Boundary.angle_sign_ok(-1.0));
    }
}
