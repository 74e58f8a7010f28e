//! The generated C of random spacecraft with dense modal couplings
//! (`sdt-bench/src/dense_spacecraft.rs`, the same generator as the
//! benchmarks): their loop is one dense group of 32 occurrences of `theta`
//! and 3 of `m_hub`, evaluated through low-rank factors and a Schur basis.
//! `NAME_eval` agrees with the runtime's LFT evaluation to
//! max(1e-12, 10 cond eps) relative (`cond` the exact 1-norm condition
//! number of `I - D22 Delta`) at the nominal, at the corners of the range
//! (theta = +-pi, the bounds of `m_hub`), at theta = 0 and at random points;
//! and its status says singular (bit 2) at a value of `m_hub` (outside the
//! range) where the loop is singular, and not at a point nearby where it is
//! merely badly conditioned, where it still agrees with a dense `F_u`.
//! Skipped (with a note) where `gcc` is not installed, except in CI.

mod common;
#[allow(dead_code)]
#[path = "../sdt-bench/src/dense_spacecraft.rs"]
mod dense_spacecraft;

use std::f64::consts::PI;
use std::fmt::Write as _;

use common::cc::{gcc_available, run_harness};
use nalgebra::DMatrix;
use rand::Rng;
use sdt::assembly;

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}

/// `[A B; C D]` of the LFT `m` (rows `[xd; y; z]`, columns `[x; u; w]`)
/// closed with `w = diag(delta) z` by a dense inverse, and the exact
/// 1-norm condition number of `I - D22 Delta`.
fn dense_f_u(m: &DMatrix<f64>, no: usize, nc: usize, delta: &[f64]) -> (DMatrix<f64>, f64) {
    let nw = delta.len();
    let dm = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(delta));
    let m12 = m.view((0, nc), (no, nw));
    let m21 = m.view((no, 0), (nw, nc));
    let m22 = m.view((no, nc), (nw, nw));
    let loop_matrix = DMatrix::identity(nw, nw) - m22 * &dm;
    let norm1 = |x: &DMatrix<f64>| {
        (0..x.ncols())
            .map(|j| x.column(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    match loop_matrix.clone().try_inverse() {
        Some(inv) => {
            let cond = norm1(&loop_matrix) * norm1(&inv);
            (m.view((0, 0), (no, nc)) + m12 * &dm * inv * m21, cond)
        }
        None => (m.view((0, 0), (no, nc)).clone_owned(), f64::INFINITY),
    }
}

/// The C harness: status, then A, B, C, D (`%.17g`) at each point
/// `(theta, m_hub)`.
fn harness(name: &str, points: &[(f64, f64)]) -> String {
    let mut main = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\n\
         static void print(const double *x, int n)\n{{\n    int i;\n    for (i = 0; i < n; ++i) {{\n        printf(\"%.17g\\n\", x[i]);\n    }}\n}}\n\n\
         int main(void)\n{{\n    {name}_params_t p;\n    {name}_ss_t ss;\n"
    );
    for (theta, m_hub) in points {
        let _ = writeln!(
            main,
            "    p.theta = {theta:e};\n    p.m_hub = {m_hub:e};\n    \
             printf(\"%d\\n\", {name}_eval(&p, &ss));\n    \
             print(&ss.a[0][0], {name}_NX * {name}_NX);\n    print(&ss.b[0][0], {name}_NX * {name}_NU);\n    \
             print(&ss.c[0][0], {name}_NY * {name}_NX);\n    print(&ss.d[0][0], {name}_NY * {name}_NU);"
        );
    }
    main.push_str("    return 0;\n}\n");
    main
}

#[test]
fn generated_c_of_dense_spacecraft_agrees_with_the_lft() {
    if !gcc_available() {
        eprintln!("gcc not found: the dense spacecraft C test is skipped");
        return;
    }
    for seed in 1..=3u64 {
        let name = dense_spacecraft::name(seed);
        let dir =
            std::env::temp_dir().join(format!("sdt-codegen-dense-{}-{seed}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, dense_spacecraft::toml(seed)).unwrap();
        let model = assembly::load(&file).unwrap();
        let lft = &model.lft;
        let (nx, nu, ny) = (lft.nx(), lft.nu(), lft.ny());
        let (no, nc) = (nx + ny, nx + nu);
        let (h, c) = sdt::codegen::c(&model).unwrap();
        assert!(
            c.contains("low-rank"),
            "{name}: the dense loop is evaluated through its low-rank factors"
        );
        std::fs::write(dir.join(format!("{name}.h")), h).unwrap();
        std::fs::write(dir.join(format!("{name}.c")), c).unwrap();

        // Normalised values per occurrence at physical (theta, m_hub).
        let blocks = lft.blocks();
        let delta = |theta: f64, m_hub: f64| -> Vec<f64> {
            let mut out = Vec::new();
            for b in blocks {
                let p = &b.parameter;
                let v = match p.name() {
                    "theta" => (theta / 4.0).tan(),
                    _ => m_hub,
                };
                out.extend(std::iter::repeat_n(
                    (v - p.center()) / p.half_width(),
                    b.occurrences,
                ));
            }
            out
        };
        let m = lft.m();

        let mut rng = common::rng(seed);
        let mut inside = vec![
            (0.0, 1000.0),
            (PI, 800.0),
            (-PI, 800.0),
            (PI, 1200.0),
            (-PI, 1200.0),
            (0.0, 800.0),
            (0.0, 1200.0),
        ];
        for _ in 0..8 {
            inside.push((rng.gen_range(-PI..=PI), rng.gen_range(800.0..=1200.0)));
        }
        // A singular loop: at theta = 0.7 the dominant occurrences are
        // solved (their block has no real eigenvalue, so I - d_t D22[t][t]
        // is regular for every real d_t); the loop is singular where
        // 1 / d_m is a real eigenvalue of the Schur complement
        // X = Noo + d_t D22[o][t] (I - d_t D22[t][t])^-1 D22[t][o].
        let theta_s = 0.7;
        let d_t = delta(theta_s, 1000.0);
        let nw = d_t.len();
        let occ_m: Vec<usize> = (0..nw).filter(|&i| d_t[i] == 0.0).collect();
        let occ_t: Vec<usize> = (0..nw).filter(|&i| d_t[i] != 0.0).collect();
        let dt = d_t[occ_t[0]];
        let d22 = m.view((no, nc), (nw, nw)).clone_owned();
        let sub =
            |r: &[usize], c: &[usize]| DMatrix::from_fn(r.len(), c.len(), |i, j| d22[(r[i], c[j])]);
        let ntt = sub(&occ_t, &occ_t);
        let inv = (DMatrix::identity(occ_t.len(), occ_t.len()) - ntt * dt)
            .try_inverse()
            .unwrap();
        let x = sub(&occ_m, &occ_m) + sub(&occ_m, &occ_t) * inv * sub(&occ_t, &occ_m) * dt;
        let lambda = x
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im.abs() <= 1e-12 * l.re.abs() && l.re != 0.0)
            .map(|l| l.re)
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        assert!(lambda != 0.0, "{name}: a real eigenvalue of X");
        let m_block = blocks
            .iter()
            .find(|b| b.parameter.name() == "m_hub")
            .unwrap();
        let m_of = |d_m: f64| m_block.parameter.center() + m_block.parameter.half_width() * d_m;
        let singular = (theta_s, m_of(1.0 / lambda));
        let near = (theta_s, m_of(1.0 / lambda * (1.0 + 1e-5)));

        let mut points = inside.clone();
        points.push(singular);
        points.push(near);
        let mut numbers = run_harness(&dir, &name, &harness(&name, &points)).into_iter();
        let mut next = || numbers.next().unwrap();
        let mut worst = 0.0f64;
        for (k, &(theta, m_hub)) in points.iter().enumerate() {
            let status = next() as i32;
            let got = {
                let mut g = DMatrix::zeros(no, nc);
                for (r0, c0, rows, cols) in [
                    (0, 0, nx, nx),
                    (0, nx, nx, nu),
                    (nx, 0, ny, nx),
                    (nx, nx, ny, nu),
                ] {
                    for i in 0..rows {
                        for j in 0..cols {
                            g[(r0 + i, c0 + j)] = next();
                        }
                    }
                }
                g
            };
            let d = delta(theta, m_hub);
            let (reference, cond) = dense_f_u(&m, no, nc, &d);
            let out_of_range = !(800.0..=1200.0).contains(&m_hub);
            if k < inside.len() {
                // The runtime's LFT path, the reference of the contract.
                let sys = lft.eval(&[("theta", theta), ("m_hub", m_hub)]).unwrap();
                let mut runtime = DMatrix::zeros(no, nc);
                runtime.view_mut((0, 0), (nx, nx)).copy_from(sys.a());
                runtime.view_mut((0, nx), (nx, nu)).copy_from(sys.b());
                runtime.view_mut((nx, 0), (ny, nx)).copy_from(sys.c());
                runtime.view_mut((nx, nx), (ny, nu)).copy_from(sys.d());
                let tol = (10.0 * cond * f64::EPSILON).max(1e-12);
                let err = rel(&got, &runtime);
                worst = worst.max(err / tol);
                assert_eq!(status, 0, "{name} at ({theta}, {m_hub})");
                assert!(
                    err <= tol,
                    "{name} at ({theta}, {m_hub}): {err:e} > {tol:e} (cond {cond:e})"
                );
            } else if (theta, m_hub) == singular {
                assert!(cond > 1e12, "{name}: the loop is singular (cond {cond:e})");
                assert_eq!(
                    status & 2,
                    2,
                    "{name} at m_hub = {m_hub} (cond {cond:e}): singular"
                );
            } else {
                assert!(cond < 1e10, "{name}: near, cond {cond:e}");
                let expected = if out_of_range { 1 } else { 0 };
                assert_eq!(
                    status, expected,
                    "{name} at m_hub = {m_hub} (cond {cond:e}): not singular"
                );
                let tol = (10.0 * cond * f64::EPSILON).max(1e-12);
                let err = rel(&got, &reference);
                assert!(
                    err <= tol,
                    "{name} at m_hub = {m_hub}: {err:e} > {tol:e} (cond {cond:e})"
                );
                eprintln!(
                    "{name}: near the singular m_hub = {m_hub}: cond {cond:.3e}, error {err:.3e}"
                );
            }
        }
        assert!(numbers.next().is_none(), "all output read");
        eprintln!("{name}: largest error / tolerance {worst:.3e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
