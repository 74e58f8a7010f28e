//! `+ - * /` on LFT models and constants.
//!
//! Every operator returns `Result<Lft>` (sizes may disagree, a divisor may
//! not be invertible), and `Result<Lft>` is itself an operand, so
//! expressions chain and the error surfaces once: `((&m * 2.0) + &k)?`
//! (Rust's orphan rule forbids `Result<Lft>` with `f64` or with another
//! `Result<Lft>`: write `(expr)? + 2.0` there).
//! A 1x1 operand of `*` or `/` with a matrix operand acts as a scalar.
//! `a * b` is the matrix product (`b` acts first); `a / b = a * b^-1`, with
//! `b^-1` the inversion of all of `b`'s channels (its feed-through at
//! `Delta = 0` must be invertible).

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::model::Lft;
use crate::error::{Error, Result};

impl Lft {
    /// `self + other` (same sizes).
    pub fn try_add(&self, other: &Lft) -> Result<Lft> {
        self.parallel(other)
    }

    /// `self - other` (same sizes).
    pub fn try_sub(&self, other: &Lft) -> Result<Lft> {
        self.difference(other)
    }

    /// Product `self * other`: matrix product, or scalar times matrix if one side is 1x1.
    pub fn try_mul(&self, other: &Lft) -> Result<Lft> {
        let scalar = |l: &Lft| l.nu == 1 && l.ny == 1;
        if scalar(self) && !scalar(other) {
            // s M: repeat s on the smaller side of M.
            return if other.nu <= other.ny {
                self.repeated(other.nu)?.series(other)
            } else {
                other.series(&self.repeated(other.ny)?)
            };
        }
        if scalar(other) && !scalar(self) {
            return other.try_mul(self);
        }
        other.series(self)
    }

    /// Inverse (all channels inverted); the model must be square.
    pub fn try_inv(&self) -> Result<Lft> {
        if self.nu != self.ny {
            return Err(Error::dimension(
                "LFT inverse",
                format!("a {}x{} model is not square", self.ny, self.nu),
            ));
        }
        self.invio(&(0..self.nu).collect::<Vec<_>>())
    }

    /// `self * other^-1`, or division by a scalar if `other` is 1x1.
    pub fn try_div(&self, other: &Lft) -> Result<Lft> {
        self.try_mul(&other.try_inv()?)
    }
}

/// Anything that turns into an LFT operand.
trait Operand {
    fn into_lft(self) -> Result<Lft>;
}
impl Operand for Lft {
    fn into_lft(self) -> Result<Lft> {
        Ok(self)
    }
}
impl Operand for &Lft {
    fn into_lft(self) -> Result<Lft> {
        Ok(self.clone())
    }
}
impl Operand for Result<Lft> {
    fn into_lft(self) -> Result<Lft> {
        self
    }
}
impl Operand for f64 {
    fn into_lft(self) -> Result<Lft> {
        Lft::scalar(self)
    }
}

macro_rules! binary_ops {
    ($($lhs:ty, $rhs:ty);* $(;)?) => {$(
        impl Add<$rhs> for $lhs {
            type Output = Result<Lft>;
            fn add(self, rhs: $rhs) -> Result<Lft> {
                self.into_lft()?.try_add(&rhs.into_lft()?)
            }
        }
        impl Sub<$rhs> for $lhs {
            type Output = Result<Lft>;
            fn sub(self, rhs: $rhs) -> Result<Lft> {
                self.into_lft()?.try_sub(&rhs.into_lft()?)
            }
        }
        impl Mul<$rhs> for $lhs {
            type Output = Result<Lft>;
            fn mul(self, rhs: $rhs) -> Result<Lft> {
                self.into_lft()?.try_mul(&rhs.into_lft()?)
            }
        }
        impl Div<$rhs> for $lhs {
            type Output = Result<Lft>;
            fn div(self, rhs: $rhs) -> Result<Lft> {
                self.into_lft()?.try_div(&rhs.into_lft()?)
            }
        }
    )*};
}

binary_ops! {
    Lft, Lft; Lft, &Lft; Lft, Result<Lft>; Lft, f64;
    &Lft, Lft; &Lft, &Lft; &Lft, Result<Lft>; &Lft, f64;
    Result<Lft>, Lft; Result<Lft>, &Lft;
    f64, Lft; f64, &Lft;
}

impl Neg for Lft {
    type Output = Result<Lft>;
    fn neg(self) -> Result<Lft> {
        self.scaled(-1.0)
    }
}
impl Neg for &Lft {
    type Output = Result<Lft>;
    fn neg(self) -> Result<Lft> {
        self.scaled(-1.0)
    }
}
