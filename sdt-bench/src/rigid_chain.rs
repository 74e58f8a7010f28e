//! The assembly-scaling chain: a free rigid hub carrying a serial chain of
//! `n` rigid links on revolute joints, each held by a hinge mechanism
//! (spring and damper), with one configuration-angle parameter per joint
//! (`q{k}`, an angle: `tan(theta / 4)` in the LFT, 16 occurrences per
//! joint) or one angle `q0` shared by every joint.
//!
//! * hub: 200 kg, points `B` (base, origin) and `A` at `[0, 0.6, 0]` m;
//! * link `l{k}`: 3 kg, 1 m long along `y` (root `P`, tip `C`), centre of
//!   mass at mid-length; its joint axis cycles through `x`, `z` and
//!   `[0, 0.6, 0.8]` (parent frame), stiffness 50 N m/rad, damping
//!   0.5 N m s/rad, nominal angle 0.2 rad, range `[-3.1, 3.1]` rad;
//! * inputs: the wrench on the hub at `B` (6) and the root joint's torque;
//!   output: the hub acceleration at `B` (6).
//!
//! So `nx = 2 n`, `nu = 7`, `ny = 6`. This file only builds text.

/// The chain lengths the assembly benchmark covers.
pub const SIZES: [usize; 7] = [2, 4, 8, 16, 32, 64, 150];

/// Hub mass (kg) and its inertia about its centre of mass, at `B` (kg m^2).
pub const HUB_MASS: f64 = 200.0;
/// Diagonal of the hub's inertia (kg m^2, principal axes `x`, `y`, `z`).
pub const HUB_INERTIA: [f64; 3] = [30.0, 25.0, 35.0];
/// Position of the hub's joint point `A` (m, hub frame).
pub const HUB_A: [f64; 3] = [0.0, 0.6, 0.0];
/// Link mass (kg).
pub const LINK_MASS: f64 = 3.0;
/// Diagonal of a link's inertia about its centre of mass (kg m^2).
pub const LINK_INERTIA: [f64; 3] = [0.3, 0.02, 0.3];
/// Link length (m): the tip `C` is at `[0, LINK_LENGTH, 0]`, the centre of
/// mass at half of it.
pub const LINK_LENGTH: f64 = 1.0;
/// Nominal joint angle (rad).
pub const ANGLE: f64 = 0.2;

/// Axis of joint `k` (unit, parent frame).
pub fn axis(k: usize) -> [f64; 3] {
    match k % 3 {
        0 => [1.0, 0.0, 0.0],
        1 => [0.0, 0.0, 1.0],
        _ => [0.0, 0.6, 0.8],
    }
}

/// Model name of the chain of `n` links (`rigid_chain_8`, `rigid_chain_8_shared`).
pub fn name(n: usize, shared: bool) -> String {
    if shared {
        format!("rigid_chain_{n}_shared")
    } else {
        format!("rigid_chain_{n}")
    }
}

/// The model description (TOML) of the chain of `n >= 1` links; with
/// `shared`, every joint takes the angle `q0`.
pub fn toml(n: usize, shared: bool) -> String {
    let v = |x: [f64; 3]| format!("[{:?}, {:?}, {:?}]", x[0], x[1], x[2]);
    let mut s = format!("name = \"{}\"\n\n", name(n, shared));
    for k in 0..if shared { 1 } else { n } {
        s += &format!("[params.q{k}]\nnominal = {ANGLE:?}\nrange = [-3.1, 3.1]\nangle = true\n\n");
    }
    let [jx, jy, jz] = HUB_INERTIA;
    s += &format!(
        "[bodies.hub]\nkind = \"rigid\"\nmass = {HUB_MASS:?}\n\
         inertia = [[{jx:?}, 0, 0], [0, {jy:?}, 0], [0, 0, {jz:?}]]\ncom = [0, 0, 0]\n\
         points = {{ B = [0, 0, 0], A = {} }}\n\n",
        v(HUB_A)
    );
    let [lx, ly, lz] = LINK_INERTIA;
    for k in 0..n {
        s += &format!(
            "[bodies.l{k}]\nkind = \"rigid\"\nmass = {LINK_MASS:?}\n\
             inertia = [[{lx:?}, 0, 0], [0, {ly:?}, 0], [0, 0, {lz:?}]]\ncom = [0, {:?}, 0]\n\
             points = {{ P = [0, 0, 0], C = [0, {LINK_LENGTH:?}, 0] }}\n\n",
            0.5 * LINK_LENGTH
        );
        let parent = if k == 0 {
            "hub.A".to_string()
        } else {
            format!("l{}.C", k - 1)
        };
        s += &format!(
            "[joints.j{k}]\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"l{k}.P\"\n\
             axis = {}\nangle = \"q{}\"\nmechanism = {{ stiffness = 50, damping = 0.5 }}\n\n",
            v(axis(k)),
            if shared { 0 } else { k }
        );
    }
    s += "[base]\nbody = \"hub\"\npoint = \"B\"\nfree = true\n\n\
          [[inputs]]\nname = \"W_B\"\nwrench = \"hub.B\"\n\n\
          [[inputs]]\nname = \"Cm0\"\ntorque = \"j0\"\n\n\
          [[outputs]]\nname = \"Xdd_B\"\naccel = \"hub.B\"\n";
    s
}
