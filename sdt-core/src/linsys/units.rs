//! The physical kind of a channel: what an input or output signal is
//! measured in (SI), so that plots and reports can label axes and refuse to
//! mix channels of different kinds.

use std::fmt;

/// The SI unit of one input or output channel.
///
/// Models assembled from a description carry the unit of every channel
/// (a wrench input is N x3 then N m x3, an acceleration output m/s^2 x3
/// then rad/s^2 x3, ...); a model built from bare matrices has
/// [`Unit::Unknown`] channels. Channel inversion ([`invio`](crate::StateSpace::invio))
/// swaps the units of an inverted pair with its names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Unit {
    /// Force, N.
    Newton,
    /// Torque, N m.
    NewtonMetre,
    /// Linear acceleration, m/s^2.
    MetrePerSecondSquared,
    /// Angular acceleration, rad/s^2.
    RadianPerSecondSquared,
    /// Linear velocity, m/s.
    MetrePerSecond,
    /// Angular velocity, rad/s.
    RadianPerSecond,
    /// Displacement, m.
    Metre,
    /// Angle, rad.
    Radian,
    /// Not known (a model built from bare matrices, an uncertainty channel).
    #[default]
    Unknown,
}

impl Unit {
    /// The unit as printed on an axis: `N`, `N m`, `m/s^2`, `rad/s^2`,
    /// `m/s`, `rad/s`, `m`, `rad`, and `-` when unknown.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Newton => "N",
            Unit::NewtonMetre => "N m",
            Unit::MetrePerSecondSquared => "m/s^2",
            Unit::RadianPerSecondSquared => "rad/s^2",
            Unit::MetrePerSecond => "m/s",
            Unit::RadianPerSecond => "rad/s",
            Unit::Metre => "m",
            Unit::Radian => "rad",
            Unit::Unknown => "-",
        }
    }

    /// Whether the unit is known.
    pub fn is_known(self) -> bool {
        self != Unit::Unknown
    }

    /// The six units of a wrench in the order of its components (fx fy fz
    /// mx my mz): N x3, then N m x3.
    pub fn wrench() -> [Unit; 6] {
        let (f, m) = (Unit::Newton, Unit::NewtonMetre);
        [f, f, f, m, m, m]
    }

    /// The six units of a point's motion of time-derivative order `order`
    /// (0 acceleration, 1 rate, 2 attitude), x y z then rx ry rz:
    /// m/s^2 and rad/s^2, m/s and rad/s, or m and rad.
    pub fn motion(order: usize) -> [Unit; 6] {
        let (l, r) = match order {
            0 => (Unit::MetrePerSecondSquared, Unit::RadianPerSecondSquared),
            1 => (Unit::MetrePerSecond, Unit::RadianPerSecond),
            2 => (Unit::Metre, Unit::Radian),
            _ => (Unit::Unknown, Unit::Unknown),
        };
        [l, l, l, r, r, r]
    }

    /// The unit of a joint's motion of order `order` (0 rad/s^2, 1 rad/s,
    /// 2 rad).
    pub(crate) fn joint_motion(order: usize) -> Unit {
        match order {
            0 => Unit::RadianPerSecondSquared,
            1 => Unit::RadianPerSecond,
            2 => Unit::Radian,
            _ => Unit::Unknown,
        }
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// `n` unknown units.
pub(crate) fn unknown(n: usize) -> Vec<Unit> {
    vec![Unit::Unknown; n]
}
