//! Uncertain or varying parameters (BLOCKS.md section 2).

use crate::error::{Error, Result};

/// How a parameter's range is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `[lo, hi]`, physical units.
    Interval(f64, f64),
    /// Nominal plus or minus this percentage of `|nominal|`.
    Percent(f64),
    /// Nominal plus or minus this amount, physical units.
    PlusMinus(f64),
}

/// A named parameter with a nominal value and a range, in physical units
/// (SI; radians for angles).
///
/// Its LFT variable `v` is the parameter itself, or `sigma = tan(theta / 4)`
/// for an angle; the LFT carries the normalised `delta in [-1, 1]` with
/// `v = center + half_width * delta`, where `center` and `half_width` are
/// those of the variable's interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    name: String,
    nominal: f64,
    lo: f64,
    hi: f64,
    angle: bool,
}

impl Parameter {
    /// An ordinary parameter (mass, inertia entry, frequency, ...).
    pub fn new(name: &str, nominal: f64, range: Range) -> Result<Self> {
        Self::build(name, nominal, range, false)
    }

    /// A joint angle (rad): enters the LFT through `tan(theta / 4)`. The range
    /// must lie inside `(-2 pi, 2 pi)`, where `tan(theta / 4)` is finite and
    /// increasing.
    pub fn angle(name: &str, nominal: f64, range: Range) -> Result<Self> {
        let p = Self::build(name, nominal, range, true)?;
        let limit = 2.0 * std::f64::consts::PI;
        if p.lo <= -limit || p.hi >= limit {
            return Err(p.error(format!("angle range [{}, {}] rad must lie inside (-2 pi, 2 pi) where tan(theta/4) is finite", p.lo, p.hi)));
        }
        Ok(p)
    }

    fn build(name: &str, nominal: f64, range: Range, angle: bool) -> Result<Self> {
        let err = |reason: String| Error::Parameter {
            name: name.to_string(),
            reason,
        };
        if name.is_empty() {
            return Err(err("the name is empty".into()));
        }
        if !nominal.is_finite() {
            return Err(err(format!("nominal {nominal} is not finite")));
        }
        let (lo, hi) = match range {
            Range::Interval(lo, hi) => (lo, hi),
            Range::Percent(p) => {
                if !(p.is_finite() && p > 0.0) {
                    return Err(err(format!("percent = {p} must be positive and finite")));
                }
                let d = nominal.abs() * p / 100.0;
                (nominal - d, nominal + d)
            }
            Range::PlusMinus(d) => {
                if !(d.is_finite() && d > 0.0) {
                    return Err(err(format!("plus_minus = {d} must be positive and finite")));
                }
                (nominal - d, nominal + d)
            }
        };
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(err(format!("range [{lo}, {hi}] is not finite")));
        }
        if lo > hi {
            return Err(err(format!(
                "range [{lo}, {hi}] is reversed: give the lower bound first"
            )));
        }
        if lo == hi {
            // Only a percentage of a zero nominal gets here by a rule the
            // user may not see; an interval of zero width is plain.
            let hint = if matches!(range, Range::Percent(_)) {
                " (a percentage of a zero nominal has no width: use plus_minus, or a constant)"
            } else {
                " (a parameter needs a range of nonzero width: use a constant instead)"
            };
            return Err(err(format!("range [{lo}, {hi}] has zero width{hint}")));
        }
        if nominal < lo || nominal > hi {
            return Err(err(format!(
                "range [{lo}, {hi}] excludes the nominal {nominal}"
            )));
        }
        Ok(Parameter {
            name: name.to_string(),
            nominal,
            lo,
            hi,
            angle,
        })
    }

    fn error(&self, reason: String) -> Error {
        Error::Parameter {
            name: self.name.clone(),
            reason,
        }
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Nominal value (physical units).
    pub fn nominal(&self) -> f64 {
        self.nominal
    }
    /// Lower bound (physical units).
    pub fn lo(&self) -> f64 {
        self.lo
    }
    /// Upper bound (physical units).
    pub fn hi(&self) -> f64 {
        self.hi
    }
    /// Whether this is a joint angle (LFT variable `tan(theta / 4)`).
    pub fn is_angle(&self) -> bool {
        self.angle
    }

    /// The LFT variable for a physical value: the value, or `tan(value / 4)` for an angle.
    pub fn variable(&self, value: f64) -> f64 {
        if self.angle {
            (value / 4.0).tan()
        } else {
            value
        }
    }

    /// Centre of the LFT variable's interval.
    pub fn center(&self) -> f64 {
        0.5 * (self.variable(self.lo) + self.variable(self.hi))
    }

    /// Half-width of the LFT variable's interval.
    pub fn half_width(&self) -> f64 {
        0.5 * (self.variable(self.hi) - self.variable(self.lo))
    }

    /// Normalised `delta in [-1, 1]` of a physical value; an error if the
    /// value is not finite or lies outside the range (by more than 1e-12 of its width).
    pub fn normalise(&self, value: f64) -> Result<f64> {
        let slack = 1e-12 * (self.hi - self.lo);
        if !value.is_finite() || value < self.lo - slack || value > self.hi + slack {
            return Err(Error::OutOfRange {
                name: self.name.clone(),
                value,
                lo: self.lo,
                hi: self.hi,
            });
        }
        let delta =
            (self.variable(value.clamp(self.lo, self.hi)) - self.center()) / self.half_width();
        Ok(delta.clamp(-1.0, 1.0))
    }

    /// Physical value of a normalised `delta`.
    pub fn physical(&self, delta: f64) -> f64 {
        let v = self.center() + self.half_width() * delta;
        if self.angle {
            4.0 * v.atan()
        } else {
            v
        }
    }

    /// Normalised value of the nominal (0 for a symmetric range).
    pub fn nominal_delta(&self) -> f64 {
        (self.variable(self.nominal) - self.center()) / self.half_width()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_range_forms_normalise() {
        let m = Parameter::new("m", 1000.0, Range::Percent(20.0)).unwrap();
        assert_eq!((m.lo(), m.hi()), (800.0, 1200.0));
        assert!((m.normalise(1100.0).unwrap() - 0.5).abs() < 1e-15);
        let k = Parameter::new("k", 2.0, Range::PlusMinus(0.5)).unwrap();
        assert_eq!((k.lo(), k.hi()), (1.5, 2.5));
        let a = Parameter::new("a", 1.0, Range::Interval(0.0, 4.0)).unwrap();
        // Asymmetric: the centre (2) replaces the nominal.
        assert!((a.nominal_delta() + 0.5).abs() < 1e-15);
        assert!((a.physical(a.normalise(3.3).unwrap()) - 3.3).abs() < 1e-14);
    }

    #[test]
    fn angle_uses_tan_quarter() {
        let pi = std::f64::consts::PI;
        let t = Parameter::angle("theta", 0.0, Range::Interval(-pi, pi)).unwrap();
        assert!((t.center()).abs() < 1e-16);
        assert!((t.half_width() - 1.0).abs() < 1e-15);
        assert!((t.normalise(pi / 2.0).unwrap() - (pi / 8.0).tan()).abs() < 1e-15);
        assert!((t.physical(0.3) - 4.0 * 0.3f64.atan()).abs() < 1e-15);
        assert!(Parameter::angle("t", 0.0, Range::Interval(-7.0, 1.0)).is_err());
    }

    #[test]
    fn inadmissible_definitions_are_errors() {
        assert!(Parameter::new("m", 5.0, Range::Interval(6.0, 7.0)).is_err());
        assert!(Parameter::new("m", 0.0, Range::Percent(10.0)).is_err());
        // A reversed interval says so, with no word about percentages.
        let reversed = Parameter::new("m", 1.0, Range::Interval(2.0, 0.0))
            .unwrap_err()
            .to_string();
        assert_eq!(
            reversed,
            "parameter `m`: range [2, 0] is reversed: give the lower bound first"
        );
        let zero = Parameter::new("m", 0.0, Range::Percent(10.0))
            .unwrap_err()
            .to_string();
        assert!(zero.contains("a percentage of a zero nominal"), "{zero}");
        let flat = Parameter::new("m", 1.0, Range::Interval(1.0, 1.0))
            .unwrap_err()
            .to_string();
        assert!(
            flat.contains("zero width") && !flat.contains("percent"),
            "{flat}"
        );
        assert!(Parameter::new("m", f64::NAN, Range::PlusMinus(1.0)).is_err());
        assert!(Parameter::new("", 1.0, Range::PlusMinus(1.0)).is_err());
        let m = Parameter::new("m", 1.0, Range::PlusMinus(0.1)).unwrap();
        assert!(matches!(m.normalise(1.2), Err(Error::OutOfRange { .. })));
        assert!(matches!(
            m.normalise(f64::NAN),
            Err(Error::OutOfRange { .. })
        ));
    }
}
