//! Quantities with units as the command line writes them: `2kg`, `500g`,
//! `4s`, `1ms`, `12Nm`. Each parser returns the value in SI units, or a
//! message that names the text as given and the units it takes.
//!
//! ```
//! use delta_run::units;
//! assert_eq!(units::mass("500g"), Ok(0.5));
//! assert_eq!(units::time("250us"), Ok(250e-6));
//! assert!(units::time("4 parsecs").unwrap_err().contains("`4 parsecs`"));
//! ```

/// Parses a number with one of `units` (suffix, SI factor); a bare number
/// is in the first unit's SI base.
fn parse(s: &str, what: &str, units: &[(&str, f64)]) -> Result<f64, String> {
    let t = s.trim();
    let (num, factor) = units
        .iter()
        .find_map(|(u, f)| t.strip_suffix(u).map(|n| (n.trim(), *f)))
        .unwrap_or((t, 1.0));
    let allowed = units.iter().map(|u| u.0).collect::<Vec<_>>().join(", ");
    let v: f64 = num.parse().map_err(|_| {
        format!(
            "`{s}` is not a {what}: expected a number with a unit ({allowed}), e.g. 2{}",
            units[0].0
        )
    })?;
    if !v.is_finite() {
        return Err(format!("`{s}` is not a finite {what}"));
    }
    Ok(v * factor)
}

/// A mass in kg (`2kg`, `500g`, or a bare number of kg).
pub fn mass(s: &str) -> Result<f64, String> {
    parse(s, "mass", &[("kg", 1.0), ("g", 1e-3)])
}

/// A duration in s (`8s`, `500ms`, `250us`, or a bare number of seconds).
pub fn time(s: &str) -> Result<f64, String> {
    parse(s, "duration", &[("ms", 1e-3), ("us", 1e-6), ("s", 1.0)])
}

/// A torque in N·m (`12Nm`, `12N·m`, or a bare number of N·m).
pub fn torque(s: &str) -> Result<f64, String> {
    parse(s, "torque", &[("Nm", 1.0), ("N·m", 1.0)])
}

/// A torque rate in N·m/s (`2000Nm/s`, `2000N·m/s`, or a bare number).
pub fn torque_rate(s: &str) -> Result<f64, String> {
    parse(s, "torque rate", &[("Nm/s", 1.0), ("N·m/s", 1.0)])
}

/// A plain number.
pub fn number(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not finite"))
    }
}
