//! `+ - * /` on LFT models and constants.
//!
//! Every operator returns an [`Expr`], which is itself an operand, so
//! formulas chain freely and the first error (sizes that disagree, a
//! divisor that cannot be inverted) surfaces once, at
//! `((&m * 2.0) + &k / &m).build()?`.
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

/// An LFT expression built with operators: the LFT, or the first error
/// met while building it. Finish it with [`build`](Expr::build).
#[derive(Debug, Clone)]
#[must_use = "an expression does nothing until built"]
pub struct Expr(Result<Lft>);

impl Expr {
    /// The LFT, or the first error of the expression.
    pub fn build(self) -> Result<Lft> {
        self.0
    }
}

impl From<Lft> for Expr {
    fn from(lft: Lft) -> Self {
        Expr(Ok(lft))
    }
}

impl From<Result<Lft>> for Expr {
    fn from(result: Result<Lft>) -> Self {
        Expr(result)
    }
}

/// Anything that turns into an LFT operand. An operator applies to a
/// borrowed operand ([`with_lft`](Operand::with_lft)): a `&Lft` is not
/// copied (an assembled subtree is large, and a copy per product was a
/// pass over its whole matrix at every joint of a chain).
trait Operand {
    fn with_lft<R>(self, f: impl FnOnce(&Lft) -> Result<R>) -> Result<R>;
}
impl Operand for Lft {
    fn with_lft<R>(self, f: impl FnOnce(&Lft) -> Result<R>) -> Result<R> {
        f(&self)
    }
}
impl Operand for &Lft {
    fn with_lft<R>(self, f: impl FnOnce(&Lft) -> Result<R>) -> Result<R> {
        f(self)
    }
}
impl Operand for Expr {
    fn with_lft<R>(self, f: impl FnOnce(&Lft) -> Result<R>) -> Result<R> {
        f(&self.0?)
    }
}
impl Operand for f64 {
    fn with_lft<R>(self, f: impl FnOnce(&Lft) -> Result<R>) -> Result<R> {
        f(&Lft::scalar(self)?)
    }
}

macro_rules! binary_ops {
    ($($lhs:ty, $rhs:ty);* $(;)?) => {$(
        impl Add<$rhs> for $lhs {
            type Output = Expr;
            fn add(self, rhs: $rhs) -> Expr {
                Expr(self.with_lft(|l| rhs.with_lft(|r| l.try_add(r))))
            }
        }
        impl Sub<$rhs> for $lhs {
            type Output = Expr;
            fn sub(self, rhs: $rhs) -> Expr {
                Expr(self.with_lft(|l| rhs.with_lft(|r| l.try_sub(r))))
            }
        }
        impl Mul<$rhs> for $lhs {
            type Output = Expr;
            fn mul(self, rhs: $rhs) -> Expr {
                Expr(self.with_lft(|l| rhs.with_lft(|r| l.try_mul(r))))
            }
        }
        impl Div<$rhs> for $lhs {
            type Output = Expr;
            fn div(self, rhs: $rhs) -> Expr {
                Expr(self.with_lft(|l| rhs.with_lft(|r| l.try_div(r))))
            }
        }
    )*};
}

binary_ops! {
    Lft, Lft; Lft, &Lft; Lft, Expr; Lft, f64;
    &Lft, Lft; &Lft, &Lft; &Lft, Expr; &Lft, f64;
    Expr, Lft; Expr, &Lft; Expr, Expr; Expr, f64;
    f64, Lft; f64, &Lft; f64, Expr;
}

impl Neg for Lft {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr(self.scaled(-1.0))
    }
}
impl Neg for &Lft {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr(self.scaled(-1.0))
    }
}
impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr(self.0.and_then(|l| l.scaled(-1.0)))
    }
}
