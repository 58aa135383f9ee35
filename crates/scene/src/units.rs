//! A small parser for quantities with units: `"0.127 mm"`, `"7.09 GPa"`, `"2e-5 N*mm*s/rad"`.
//!
//! Grammar: `number [unit-expression]`, where the expression is a sequence of factors joined by `*`
//! (or `·`) and `/`, read left to right (`N*mm*s/rad` = N·mm·s/rad, `kg/m^3`, `m/s^2`), and each
//! factor is a unit symbol with an optional integer power `^n` (`s^-2`). A leading `/` means
//! "one over" (`"2 /s"`). Symbols: `m`, `g`, `s`, `N`, `Pa`, `Hz`, `J`, `rad` (each with an SI
//! prefix `p n u µ m c k M G T`, e.g. `mm`, `kg`, `ms`, `kN`, `GPa`, `mrad`), and `deg` (or `°`),
//! unprefixed. A number without a unit is already SI.
//!
//! Dimensions are tracked as exponents of length, mass, time and angle. The angle is checked only
//! when the text names an angle unit: `"0.188 N"` is accepted where `N/rad` is expected (SI treats
//! the radian as dimensionless), but `"0.188 N*rad"` is not.

use std::fmt;

/// Physical dimension: exponents of length (m), mass (kg), time (s) and plane angle (rad).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dimension {
    /// Exponent of length.
    pub length: i32,
    /// Exponent of mass.
    pub mass: i32,
    /// Exponent of time.
    pub time: i32,
    /// Exponent of plane angle.
    pub angle: i32,
}

impl Dimension {
    /// A dimension from its exponents (length, mass, time, angle).
    pub const fn new(length: i32, mass: i32, time: i32, angle: i32) -> Self {
        Dimension { length, mass, time, angle }
    }
    /// Pure number.
    pub const NONE: Self = Self::new(0, 0, 0, 0);
    /// Length (m).
    pub const LENGTH: Self = Self::new(1, 0, 0, 0);
    /// Mass (kg).
    pub const MASS: Self = Self::new(0, 1, 0, 0);
    /// Time (s).
    pub const TIME: Self = Self::new(0, 0, 1, 0);
    /// Plane angle (rad).
    pub const ANGLE: Self = Self::new(0, 0, 0, 1);
    /// Frequency (1/s).
    pub const FREQUENCY: Self = Self::new(0, 0, -1, 0);
    /// Acceleration (m/s²).
    pub const ACCELERATION: Self = Self::new(1, 0, -2, 0);
    /// Force (N).
    pub const FORCE: Self = Self::new(1, 1, -2, 0);
    /// Moment (N·m).
    pub const MOMENT: Self = Self::new(2, 1, -2, 0);
    /// Pressure or modulus (Pa).
    pub const PRESSURE: Self = Self::new(-1, 1, -2, 0);
    /// Mass density (kg/m³).
    pub const DENSITY: Self = Self::new(-3, 1, 0, 0);
    /// Torsional stiffness (N·m/rad).
    pub const TORSIONAL_STIFFNESS: Self = Self::new(2, 1, -2, -1);
    /// Torsional stiffness per unit length (N/rad = N·m/rad/m).
    pub const TORSIONAL_STIFFNESS_PER_LENGTH: Self = Self::new(1, 1, -2, -1);
    /// Torsional damping (N·m·s/rad).
    pub const TORSIONAL_DAMPING: Self = Self::new(2, 1, -1, -1);
    /// Torsional damping per unit length (N·s/rad).
    pub const TORSIONAL_DAMPING_PER_LENGTH: Self = Self::new(1, 1, -1, -1);

    fn combine(self, other: Self, sign: i32) -> Self {
        Dimension {
            length: self.length + sign * other.length,
            mass: self.mass + sign * other.mass,
            time: self.time + sign * other.time,
            angle: self.angle + sign * other.angle,
        }
    }

    fn pow(self, n: i32) -> Self {
        Dimension::new(self.length * n, self.mass * n, self.time * n, self.angle * n)
    }

    /// Whether a quantity of dimension `self` may be used where `expected` is wanted: length,
    /// mass and time must agree; the angle must agree unless `self` has no angle at all.
    pub fn fits(self, expected: Dimension) -> bool {
        self.length == expected.length
            && self.mass == expected.mass
            && self.time == expected.time
            && (self.angle == expected.angle || self.angle == 0)
    }
}

impl fmt::Display for Dimension {
    /// SI spelling, e.g. `kg*m^-1*s^-2`, or `1` for a pure number.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = [("kg", self.mass), ("m", self.length), ("s", self.time), ("rad", self.angle)]
            .iter()
            .filter(|(_, e)| *e != 0)
            .map(|(u, e)| if *e == 1 { u.to_string() } else { format!("{u}^{e}") })
            .collect();
        if parts.is_empty() {
            write!(f, "1 (a pure number)")
        } else {
            write!(f, "{}", parts.join("*"))
        }
    }
}

/// A parsed quantity: its SI value and dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// Value in SI units (m, kg, s, rad and their products).
    pub value: f64,
    /// Dimension.
    pub dimension: Dimension,
    /// Whether the text named units (a bare number is SI of whatever dimension is wanted).
    pub has_units: bool,
}

/// Why a quantity text could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum UnitError {
    /// The text does not start with a number.
    NotANumber(String),
    /// A unit symbol is not known.
    UnknownUnit(String),
    /// The unit expression is malformed (empty factor, bad power, ...).
    Syntax(String),
    /// The value is NaN or infinite (after conversion).
    NotFinite(String),
    /// The units have another dimension than the one wanted.
    WrongDimension {
        /// The text.
        text: String,
        /// Its dimension.
        found: Dimension,
        /// The dimension wanted.
        expected: Dimension,
    },
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::NotANumber(t) => write!(f, "`{t}` does not start with a number"),
            UnitError::UnknownUnit(u) => write!(
                f,
                "unknown unit `{u}` (known: m, g, s, N, Pa, Hz, J, rad with SI prefixes p n u m c k M G T; deg)"
            ),
            UnitError::Syntax(m) => write!(f, "{m}"),
            UnitError::NotFinite(t) => write!(f, "`{t}` is not a finite number"),
            UnitError::WrongDimension { text, found, expected } => {
                write!(f, "`{text}` has dimension {found}, expected {expected}")
            }
        }
    }
}

impl std::error::Error for UnitError {}

const PREFIXES: &[(&str, f64)] = &[
    ("T", 1e12),
    ("G", 1e9),
    ("M", 1e6),
    ("k", 1e3),
    ("c", 1e-2),
    ("m", 1e-3),
    ("u", 1e-6),
    ("µ", 1e-6),
    ("μ", 1e-6),
    ("n", 1e-9),
    ("p", 1e-12),
];

/// (symbol, SI factor, dimension, takes a prefix)
const UNITS: &[(&str, f64, Dimension, bool)] = &[
    ("m", 1.0, Dimension::LENGTH, true),
    ("g", 1e-3, Dimension::MASS, true),
    ("s", 1.0, Dimension::TIME, true),
    ("N", 1.0, Dimension::FORCE, true),
    ("Pa", 1.0, Dimension::PRESSURE, true),
    ("Hz", 1.0, Dimension::FREQUENCY, true),
    ("J", 1.0, Dimension::new(2, 1, -2, 0), true),
    ("rad", 1.0, Dimension::ANGLE, true),
    ("deg", std::f64::consts::PI / 180.0, Dimension::ANGLE, false),
    ("°", std::f64::consts::PI / 180.0, Dimension::ANGLE, false),
];

fn unit(symbol: &str) -> Result<(f64, Dimension), UnitError> {
    if let Some(&(_, f, d, _)) = UNITS.iter().find(|u| u.0 == symbol) {
        return Ok((f, d));
    }
    for &(p, pf) in PREFIXES {
        if let Some(rest) = symbol.strip_prefix(p) {
            if let Some(&(_, f, d, _)) = UNITS.iter().find(|u| u.3 && u.0 == rest) {
                return Ok((pf * f, d));
            }
        }
    }
    Err(UnitError::UnknownUnit(symbol.to_string()))
}

/// Length of the leading decimal number of `s` (sign, digits, point, exponent).
fn number_len(s: &str) -> usize {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let mut n = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        n += digits(&mut i);
    }
    if n == 0 {
        return 0;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            i = j;
            digits(&mut i);
        }
    }
    i
}

/// Parse a unit expression (without the number) into its SI factor and dimension.
pub fn parse_units(expr: &str) -> Result<(f64, Dimension), UnitError> {
    let expr = expr.trim();
    if expr.is_empty() {
        return Ok((1.0, Dimension::NONE));
    }
    let mut factor = 1.0;
    let mut dim = Dimension::NONE;
    let mut sign = 1;
    let mut rest = expr;
    if let Some(r) = rest.strip_prefix('/') {
        sign = -1;
        rest = r;
    }
    let mut count = 0;
    loop {
        count += 1;
        if count > 32 {
            return Err(UnitError::Syntax(format!("unit expression `{expr}` is too long")));
        }
        let end = rest.find(['*', '/', '·']).unwrap_or(rest.len());
        let token = rest[..end].trim();
        if token.is_empty() {
            return Err(UnitError::Syntax(format!("empty unit factor in `{expr}`")));
        }
        let (symbol, power) = match token.split_once('^') {
            Some((s, p)) => {
                let p = p.trim();
                let n: i32 =
                    p.parse().ok().filter(|n: &i32| (-12..=12).contains(n) && *n != 0).ok_or_else(|| {
                        UnitError::Syntax(format!("bad power `^{p}` in `{expr}` (integer in -12..=12)"))
                    })?;
                (s.trim(), n)
            }
            None => (token, 1),
        };
        if symbol.is_empty() || symbol.contains(char::is_whitespace) {
            return Err(UnitError::Syntax(format!("bad unit factor `{token}` in `{expr}` (join units with * or /)")));
        }
        let (f, d) = unit(symbol)?;
        let n = sign * power;
        factor *= f.powi(n);
        dim = dim.combine(d.pow(power), sign);
        if end == rest.len() {
            break;
        }
        let op = rest[end..].chars().next().unwrap_or('*');
        sign = if op == '/' { -1 } else { 1 };
        rest = &rest[end + op.len_utf8()..];
    }
    Ok((factor, dim))
}

/// Parse `"number (units)"` into an SI value and its dimension.
pub fn parse_quantity(text: &str) -> Result<Quantity, UnitError> {
    let t = text.trim();
    let n = number_len(t);
    if n == 0 {
        return Err(UnitError::NotANumber(text.to_string()));
    }
    let value: f64 = t[..n].parse().map_err(|_| UnitError::NotANumber(text.to_string()))?;
    let has_units = !t[n..].trim().is_empty();
    let (factor, dimension) = parse_units(&t[n..])?;
    let value = value * factor;
    if !value.is_finite() {
        return Err(UnitError::NotFinite(text.to_string()));
    }
    Ok(Quantity { value, dimension, has_units })
}

/// Parse a quantity and check that it has the `expected` dimension (see [`Dimension::fits`]; a
/// bare number is SI and fits any dimension); returns the SI value.
pub fn convert(text: &str, expected: Dimension) -> Result<f64, UnitError> {
    let q = parse_quantity(text)?;
    if !q.has_units || q.dimension.fits(expected) {
        Ok(q.value)
    } else {
        Err(UnitError::WrongDimension { text: text.to_string(), found: q.dimension, expected })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn good_units() {
        let cases: &[(&str, f64, Dimension)] = &[
            ("0.127 mm", 0.127e-3, Dimension::LENGTH),
            ("7.09 GPa", 7.09e9, Dimension::PRESSURE),
            ("1384 kg/m^3", 1384.0, Dimension::DENSITY),
            ("60 deg", 60f64.to_radians(), Dimension::ANGLE),
            ("60°", 60f64.to_radians(), Dimension::ANGLE),
            ("2e-5 N*mm*s/rad", 2e-8, Dimension::TORSIONAL_DAMPING),
            ("0.1 ms", 1e-4, Dimension::TIME),
            ("5.43 g", 5.43e-3, Dimension::MASS),
            ("0.188 N/rad", 0.188, Dimension::TORSIONAL_STIFFNESS_PER_LENGTH),
            ("0.1 N*mm/rad", 1e-4, Dimension::TORSIONAL_STIFFNESS),
            ("9.81 m/s^2", 9.81, Dimension::ACCELERATION),
            ("-9.81 m*s^-2", -9.81, Dimension::ACCELERATION),
            ("4 cm", 0.04, Dimension::LENGTH),
            ("3 kN", 3e3, Dimension::FORCE),
            ("2 MPa", 2e6, Dimension::PRESSURE),
            ("1.5 Hz", 1.5, Dimension::FREQUENCY),
            ("2 /s", 2.0, Dimension::FREQUENCY),
            ("20 mrad", 0.02, Dimension::ANGLE),
            ("3 um", 3e-6, Dimension::LENGTH),
            ("1 mm^2", 1e-6, Dimension::new(2, 0, 0, 0)),
            ("+.5e1 s", 5.0, Dimension::TIME),
            ("0.5", 0.5, Dimension::NONE),
            ("1e3kg", 1e3, Dimension::MASS),
        ];
        for &(text, v, d) in cases {
            let q = parse_quantity(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_relative_eq!(q.value, v, max_relative = 1e-14);
            assert_eq!(q.dimension, d, "{text}");
        }
    }

    #[test]
    fn bad_units() {
        assert!(matches!(parse_quantity("mm"), Err(UnitError::NotANumber(_))));
        assert!(matches!(parse_quantity(""), Err(UnitError::NotANumber(_))));
        assert!(matches!(parse_quantity("nan"), Err(UnitError::NotANumber(_))));
        assert!(matches!(parse_quantity("3 furlong"), Err(UnitError::UnknownUnit(_))));
        assert!(matches!(parse_quantity("3 kdeg"), Err(UnitError::UnknownUnit(_))));
        assert!(matches!(parse_quantity("3 xm"), Err(UnitError::UnknownUnit(_))));
        assert!(matches!(parse_quantity("3 m^"), Err(UnitError::Syntax(_))));
        assert!(matches!(parse_quantity("3 m^1000"), Err(UnitError::Syntax(_))));
        assert!(matches!(parse_quantity("3 m**s"), Err(UnitError::Syntax(_))));
        assert!(matches!(parse_quantity("3 m s"), Err(UnitError::Syntax(_))));
        assert!(matches!(parse_quantity("3 N/"), Err(UnitError::Syntax(_))));
        assert!(matches!(parse_quantity("1e308 TPa"), Err(UnitError::NotFinite(_))));
        assert!(matches!(parse_quantity("1e400"), Err(UnitError::NotFinite(_))));
    }

    #[test]
    fn dimension_checks() {
        assert_relative_eq!(convert("0.127 mm", Dimension::LENGTH).unwrap(), 1.27e-4);
        assert!(matches!(convert("7 kg", Dimension::LENGTH), Err(UnitError::WrongDimension { .. })));
        assert!(matches!(convert("7 GPa", Dimension::DENSITY), Err(UnitError::WrongDimension { .. })));
        assert!(matches!(convert("60 mm", Dimension::ANGLE), Err(UnitError::WrongDimension { .. })));
        // The radian may be left out, but not put in the wrong place.
        assert_relative_eq!(convert("0.188 N", Dimension::TORSIONAL_STIFFNESS_PER_LENGTH).unwrap(), 0.188);
        assert!(convert("0.188 N*rad", Dimension::TORSIONAL_STIFFNESS_PER_LENGTH).is_err());
        // Plain numbers are SI, of any dimension.
        assert_eq!(convert("2", Dimension::PRESSURE).unwrap(), 2.0);
        let e = convert("7 kg", Dimension::LENGTH).unwrap_err().to_string();
        assert!(e.contains("kg") && e.contains("expected m"), "{e}");
        assert_eq!(Dimension::PRESSURE.to_string(), "kg*m^-1*s^-2");
    }
}
