//! The rigid chain of the assembly benchmark (`sdt-bench`'s
//! `rigid_chain`: a free hub carrying `n` links on revolute joints with
//! hinge springs, one angle parameter per joint), assembled and checked
//! against the rigid composite computed independently here: with the
//! springs holding the joints, the static response `G(0) = D - C A^-1 B`
//! of the hub acceleration to the wrench on the hub is `M_B^-1`, the
//! inverse of the whole structure's 6x6 direct dynamic model at `B` in the
//! nominal configuration (BLOCKS.md section 1: the free base's static
//! inverse model is `+M^-1`).

use std::path::Path;

use nalgebra::{DMatrix, Matrix3, Vector3};
use sdt::assembly;

#[path = "../sdt-bench/src/rigid_chain.rs"]
#[allow(dead_code)]
mod rigid_chain;

/// Rotation by `theta` about the unit axis `v` (Rodrigues), independent of the library.
fn rot(v: Vector3<f64>, theta: f64) -> Matrix3<f64> {
    let k = skew(&v);
    Matrix3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos())
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `D_B = tau_GB^T diag(m I, J_G) tau_GB` of one body, hub frame, `g = BG`.
fn direct_model_at_b(m: f64, j_g: &Matrix3<f64>, g: &Vector3<f64>) -> DMatrix<f64> {
    // tau_GB = [[I, [GB]x], [0, I]], GB = -g.
    let gb = skew(&(-g));
    let mut tau = DMatrix::<f64>::identity(6, 6);
    tau.view_mut((0, 3), (3, 3)).copy_from(&gb);
    let mut d_g = DMatrix::<f64>::zeros(6, 6);
    d_g.view_mut((0, 0), (3, 3))
        .copy_from(&(Matrix3::identity() * m));
    d_g.view_mut((3, 3), (3, 3)).copy_from(j_g);
    tau.transpose() * d_g * tau
}

/// The rigid composite `M_B` of the chain of `n` links at the nominal angles.
fn composite(n: usize) -> DMatrix<f64> {
    let diag = |x: [f64; 3]| Matrix3::from_diagonal(&Vector3::from(x));
    let mut m = direct_model_at_b(
        rigid_chain::HUB_MASS,
        &diag(rigid_chain::HUB_INERTIA),
        &Vector3::zeros(),
    );
    let (mut r, mut p) = (Matrix3::identity(), Vector3::from(rigid_chain::HUB_A));
    let along = Vector3::new(0.0, rigid_chain::LINK_LENGTH, 0.0);
    for k in 0..n {
        // The axis is in the parent frame; the link frame is R_parent P_v(theta).
        r *= rot(Vector3::from(rigid_chain::axis(k)), rigid_chain::ANGLE);
        let g = p + r * along * 0.5;
        let j_g = r * diag(rigid_chain::LINK_INERTIA) * r.transpose();
        m += direct_model_at_b(rigid_chain::LINK_MASS, &j_g, &g);
        p += r * along;
    }
    m
}

/// Assembles the chain of `n` links and returns the largest entry of
/// `G(0) M_B - I` over the hub channels, and the Delta size.
fn static_error(n: usize) -> (f64, usize) {
    let file = format!("{}.toml", rigid_chain::name(n, false));
    let spec = sdt::spec::ModelSpec::from_toml(&rigid_chain::toml(n, false), &file).unwrap();
    let model = assembly::build(&spec, &file, Path::new(".")).unwrap();
    let lft = &model.lft;
    assert_eq!((lft.nx(), lft.nu(), lft.ny()), (2 * n, 7, 6));
    for k in 0..n {
        assert_eq!(
            model.occurrences(&format!("q{k}")),
            lft.blocks()[k].occurrences
        );
    }
    let sys = lft.nominal().unwrap();
    let a_inv_b = sys.a().clone().lu().solve(sys.b()).unwrap();
    let g0 = sys.d() - sys.c() * a_inv_b;
    let hub = g0.view((0, 0), (6, 6)).clone_owned();
    let err = (hub * composite(n) - DMatrix::identity(6, 6)).amax();
    (err, lft.delta_size())
}

/// Short chains: the static response is the rigid composite's inverse to
/// round-off of the solve with `A` (a conditioning of at most about 1e6
/// here: stiffness 50 N m/rad against link inertias about the joints of
/// up to a few hundred kg m^2).
#[test]
fn short_chains_hold_the_rigid_composite() {
    for n in [1, 3, 8] {
        let (err, nw) = static_error(n);
        assert!(err < 1e-9, "n = {n}: |G(0) M_B - I| = {err:e} (Delta {nw})");
    }
}

/// A long chain (24 links, a Delta of about 400) assembles, its loop
/// checked link by link, and still holds the rigid composite.
#[test]
fn a_long_chain_holds_the_rigid_composite() {
    let (err, nw) = static_error(24);
    assert!(err < 1e-8, "|G(0) M_B - I| = {err:e} (Delta {nw})");
}

/// The 150-link chain (a Delta of 2400) assembles and holds the rigid
/// composite. Minutes of assembly today, so outside the default run:
/// `cargo test --release --test chain_assembly -- --ignored`.
#[test]
#[ignore = "minutes: run with --ignored"]
fn the_150_link_chain_assembles_and_holds_the_rigid_composite() {
    let (err, nw) = static_error(150);
    assert_eq!(nw, 2400);
    assert!(err < 1e-6, "|G(0) M_B - I| = {err:e}");
}
