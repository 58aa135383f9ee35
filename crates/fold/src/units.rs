//! `frame_unit`: what one file unit of length is.
//!
//! FOLD 1.2 defines `"unit"` (no physical meaning, the same as leaving the key out), `"in"`, `"pt"`
//! (1/72 in), `"m"`, `"cm"`, `"mm"`, `"um"` and `"nm"`. This reader also accepts them in any ASCII
//! case and `"µm"` / `"μm"` for `"um"`. Any other string is kept as [`FrameUnit::Custom`] and, like
//! `"unit"`, has no length in metres: a scene must then say `unit = ...` itself.

use std::fmt;

/// The unit of a frame's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum FrameUnit {
    /// `"unit"` or no `frame_unit`: lengths have no physical meaning.
    Unit,
    /// `"in"`: inch, 25.4 mm.
    Inch,
    /// `"pt"`: PostScript point, 1/72 in.
    Point,
    /// `"m"`: metre.
    Metre,
    /// `"cm"`: centimetre.
    Centimetre,
    /// `"mm"`: millimetre.
    Millimetre,
    /// `"um"`: micrometre.
    Micrometre,
    /// `"nm"`: nanometre.
    Nanometre,
    /// Any other string (not understood: no length in metres).
    Custom(String),
}

impl FrameUnit {
    /// The unit for a `frame_unit` value (`None` = key absent).
    pub fn from_fold(text: Option<&str>) -> FrameUnit {
        let Some(text) = text else { return FrameUnit::Unit };
        match text.to_ascii_lowercase().as_str() {
            "unit" => FrameUnit::Unit,
            "in" => FrameUnit::Inch,
            "pt" => FrameUnit::Point,
            "m" => FrameUnit::Metre,
            "cm" => FrameUnit::Centimetre,
            "mm" => FrameUnit::Millimetre,
            "um" | "µm" | "μm" => FrameUnit::Micrometre,
            "nm" => FrameUnit::Nanometre,
            _ => FrameUnit::Custom(text.to_string()),
        }
    }

    /// Length of one file unit in metres, for the physical units; `None` for `"unit"`, an absent
    /// `frame_unit` and custom strings.
    pub fn metres(&self) -> Option<f64> {
        match self {
            FrameUnit::Inch => Some(0.0254),
            FrameUnit::Point => Some(0.0254 / 72.0),
            FrameUnit::Metre => Some(1.0),
            FrameUnit::Centimetre => Some(1e-2),
            FrameUnit::Millimetre => Some(1e-3),
            FrameUnit::Micrometre => Some(1e-6),
            FrameUnit::Nanometre => Some(1e-9),
            FrameUnit::Unit | FrameUnit::Custom(_) => None,
        }
    }

    /// The spec's spelling (`"unit"`, `"mm"`, ...; a custom string as found).
    pub fn as_str(&self) -> &str {
        match self {
            FrameUnit::Unit => "unit",
            FrameUnit::Inch => "in",
            FrameUnit::Point => "pt",
            FrameUnit::Metre => "m",
            FrameUnit::Centimetre => "cm",
            FrameUnit::Millimetre => "mm",
            FrameUnit::Micrometre => "um",
            FrameUnit::Nanometre => "nm",
            FrameUnit::Custom(s) => s,
        }
    }
}

impl fmt::Display for FrameUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Length of one file unit in metres for a `frame_unit` value; `None` when it is `"unit"`, absent
/// or not a FOLD unit (then the scene must give `unit = ...`).
pub fn metres_per_unit(frame_unit: Option<&str>) -> Option<f64> {
    FrameUnit::from_fold(frame_unit).metres()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn physical_units_in_metres() {
        let cases = [("m", 1.0), ("cm", 0.01), ("mm", 0.001), ("um", 1e-6), ("nm", 1e-9), ("in", 0.0254)];
        for (text, metres) in cases {
            assert_relative_eq!(metres_per_unit(Some(text)).unwrap(), metres, max_relative = 1e-15);
        }
        assert_relative_eq!(metres_per_unit(Some("pt")).unwrap(), 0.352_777_777_8e-3, max_relative = 1e-9);
        assert_eq!(FrameUnit::from_fold(Some("MM")), FrameUnit::Millimetre);
        assert_eq!(FrameUnit::from_fold(Some("µm")), FrameUnit::Micrometre);
    }

    #[test]
    fn unitless_and_custom_have_no_length() {
        assert_eq!(metres_per_unit(None), None);
        assert_eq!(metres_per_unit(Some("unit")), None);
        assert_eq!(metres_per_unit(Some("furlong")), None);
        assert_eq!(FrameUnit::from_fold(Some("furlong")).as_str(), "furlong");
        assert_eq!(FrameUnit::from_fold(None).to_string(), "unit");
    }
}
