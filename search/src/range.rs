//! Accepted ranges of numeric values, each stated once with its name and unit: the command
//! line's help and parser and the checks of file fields and messages all use the same one.
//! A range keeps every figure that follows from the value finite and the work bounded.

/// A closed range of accepted values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// What the value is, as a user would name it.
    pub name: &'static str,
    pub min: f64,
    pub max: f64,
    pub unit: &'static str,
}

/// A value outside its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{name} {shown}{unit} is outside {min}..={max}{unit}",
    name = range.name,
    shown = show(*value),
    unit = spaced(range.unit),
    min = range.min,
    max = range.max
)]
pub struct OutOfRange {
    pub range: Range,
    pub value: f64,
}

/// A unit after a number (none for plain numbers).
fn spaced(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// A number as a user typed it: in exponent form when plain digits would run long.
pub fn show(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-4..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

impl Range {
    pub const fn new(name: &'static str, min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            name,
            min,
            max,
            unit,
        }
    }

    /// `value` when it lies in the range (never NaN or infinite).
    pub fn check(&self, value: f64) -> Result<f64, OutOfRange> {
        if (self.min..=self.max).contains(&value) {
            Ok(value)
        } else {
            Err(OutOfRange {
                range: *self,
                value,
            })
        }
    }

    /// Parses a number and checks it, for a command-line parser.
    pub fn parse(&self, text: &str) -> Result<f64, String> {
        let value = text
            .trim()
            .parse::<f64>()
            .map_err(|_| format!("`{text}` is not a number"))?;
        self.check(value).map_err(|e| e.to_string())
    }

    /// `what` and the range, for a command line's help.
    pub fn help(&self, what: &str) -> String {
        format!("{what} ({}..={}{})", self.min, self.max, spaced(self.unit))
    }
}

/// Map scale. A ten-thousandth of a millimetre to a hundred metres a cell covers every map a
/// robot uses, and keeps metric coordinates of the largest map well inside f64's precision.
pub const RESOLUTION: Range = Range::new("resolution", 1e-4, 100.0, "m per cell");

/// The share of blocked cells of a random map.
pub const DENSITY: Range = Range::new("density", 0.0, 1.0, "");

/// Metric coordinates (map origins, start and goal in metres): a thousand kilometres either
/// way of the frame's origin.
pub const COORDINATE: Range = Range::new("coordinate", -1e6, 1e6, "m");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_or_not_numbers_are_refused_by_name() {
        assert_eq!(RESOLUTION.check(0.05), Ok(0.05));
        for bad in [0.0, -1.0, 1e308, f64::NAN, f64::INFINITY, 1e-300] {
            assert!(RESOLUTION.check(bad).is_err(), "{bad}");
        }
        let message = RESOLUTION.parse("1e200").unwrap_err();
        assert!(
            message.starts_with("resolution 1e200 m per cell"),
            "{message}"
        );
        assert!(RESOLUTION.parse("abc").is_err());
        assert!(RESOLUTION.help("Map scale").contains("0.0001..=100"));
    }
}
