//! Numbers and text as messages show them: short, one line.

use std::fmt;

/// A number as a message shows it: the shortest form that reads back to the same value, in
/// scientific notation when it would be long (1e300 is `1e300`, not 301 digits).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_written_short() {
        assert_eq!(Num(1e308).to_string(), "1e308");
        assert_eq!(Num(1e-45).to_string(), "1e-45");
        assert_eq!(Num(12.5).to_string(), "12.5");
        assert_eq!(Num(-0.25).to_string(), "-0.25");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
    }
}
