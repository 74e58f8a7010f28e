//! The status of a generated entry point (CODEGEN.md, Status): bit flags
//! combined by OR, `0` for success; the same values as the C `int`.

use core::fmt;
use core::ops::{BitOr, BitOrAssign};

/// What a generated entry point says about its result: bit flags combined
/// by OR ([`Status::OK`], no flag, is success).
///
/// | bit | constant | meaning |
/// | --- | --- | --- |
/// | 1 | [`Status::OUT_OF_RANGE`] | a parameter lies outside its declared range (the model is still evaluated) |
/// | 2 | [`Status::SINGULAR`] | singular or ill-conditioned: a loop solve whose condition estimate exceeds [`CONDITION_LIMIT`](super::CONDITION_LIMIT), or `j w` at a pole |
/// | 4 | [`Status::NOT_FINITE`] | a result is not finite |
/// | 8 | [`Status::BAD_ARGUMENT`] | a bad argument (a step that is not positive and finite, a frequency that is not finite, an output slice shorter than the frequencies); nothing is computed |
#[must_use = "the status says whether the result may be used"]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Status(u32);

impl Status {
    /// Success: no flag set.
    pub const OK: Status = Status(0);
    /// A parameter lies outside its declared range or is not a number
    /// (the model is still evaluated at the values given).
    pub const OUT_OF_RANGE: Status = Status(1);
    /// Singular or ill-conditioned: a pivot of a loop solve vanished or its
    /// condition estimate exceeds [`CONDITION_LIMIT`](super::CONDITION_LIMIT),
    /// or `j w` is numerically a pole; the results may be meaningless.
    pub const SINGULAR: Status = Status(2);
    /// A result holds an infinity or a NaN.
    pub const NOT_FINITE: Status = Status(4);
    /// A bad argument; nothing is computed (the outputs are left as they were).
    pub const BAD_ARGUMENT: Status = Status(8);

    /// All flags defined above.
    const ALL: u32 = 15;

    /// The flags as the C `int` of the same entry point.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// The status of the C `int` `bits` (undefined bits dropped).
    pub const fn from_bits(bits: u32) -> Status {
        Status(bits & Self::ALL)
    }

    /// No flag set: the result may be used as it is.
    pub const fn is_ok(self) -> bool {
        self.0 == 0
    }

    /// Every flag of `other` is set in `self` (always true for [`Status::OK`]).
    pub const fn contains(self, other: Status) -> bool {
        self.0 & other.0 == other.0
    }

    /// `self | other`, usable in const contexts.
    pub const fn union(self, other: Status) -> Status {
        Status(self.0 | other.0)
    }

    /// [`Status::NOT_FINITE`] unless every value is finite (`f64` or `f32`).
    pub fn finite<T: super::Real>(values: &[T]) -> Status {
        // One pass without early exit, in four lanes, so that it vectorises.
        let mut lanes = [true; 4];
        let chunks = values.chunks_exact(4);
        let rest = chunks.remainder();
        for q in chunks {
            for l in 0..4 {
                lanes[l] &= q[l].is_finite();
            }
        }
        let mut all = (lanes[0] & lanes[1]) & (lanes[2] & lanes[3]);
        for x in rest {
            all &= x.is_finite();
        }
        if all {
            Status::OK
        } else {
            Status::NOT_FINITE
        }
    }
}

impl BitOr for Status {
    type Output = Status;
    fn bitor(self, other: Status) -> Status {
        self.union(other)
    }
}

impl BitOrAssign for Status {
    fn bitor_assign(&mut self, other: Status) {
        *self = self.union(other);
    }
}

impl fmt::Display for Status {
    /// `ok`, or the flags set joined by ` | ` (`singular | not finite`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_ok() {
            return f.write_str("ok");
        }
        let names = [
            (Status::OUT_OF_RANGE, "out of range"),
            (Status::SINGULAR, "singular"),
            (Status::NOT_FINITE, "not finite"),
            (Status::BAD_ARGUMENT, "bad argument"),
        ];
        let mut first = true;
        for (flag, name) in names {
            if self.contains(flag) {
                if !first {
                    f.write_str(" | ")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Status;

    #[test]
    fn flags_combine_by_or() {
        let s = Status::OUT_OF_RANGE | Status::NOT_FINITE;
        assert_eq!(s.bits(), 5);
        assert!(s.contains(Status::NOT_FINITE) && !s.contains(Status::SINGULAR));
        assert!(!s.is_ok() && Status::OK.is_ok() && s.contains(Status::OK));
        let mut t = Status::OK;
        t |= Status::BAD_ARGUMENT;
        assert_eq!(t, Status::from_bits(8 | 64));
        assert_eq!(Status::finite(&[1.0, f64::MAX]), Status::OK);
        assert_eq!(Status::finite(&[1.0, f64::NAN]), Status::NOT_FINITE);
        assert_eq!(Status::finite(&[f64::NEG_INFINITY]), Status::NOT_FINITE);
    }
}
