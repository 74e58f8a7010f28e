//! Diagonal balancing of the state matrix (Parlett and Reinsch; EISPACK
//! `balanc` without permutations): `A <- D^-1 A D`, `B <- D^-1 B`,
//! `C <- C D` with `D` a diagonal of powers of two (exact in floating
//! point), so that each row and column of `A` have similar norms. A
//! structural model in `(q, dq/dt)` coordinates has `|A|` about `w_max^2`
//! for poles of size `w_max`; balanced, about `w_max`, which keeps the
//! rounding errors of the reductions in scale with the poles.

/// Sweeps at most (each halves or doubles a scale factor at most 64 times).
const MAX_SWEEPS: usize = 32;

/// Balances the system `(a, b, c)` (row-major: `a` is `nx x nx`, `b` is
/// `nx x nu`, `c` is `ny x nx`) in place; the transfer function is
/// unchanged. `d[..nx]` receives the diagonal of `D`.
#[inline]
pub fn balance(
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    nx: usize,
    nu: usize,
    ny: usize,
    d: &mut [f64],
) {
    balance_row_major(&mut a[..nx * nx], nx, d);
    for (i, di) in d[..nx].iter().enumerate() {
        for x in b[i * nu..(i + 1) * nu].iter_mut() {
            *x /= di;
        }
    }
    for r in 0..ny {
        for (x, di) in c[r * nx..(r + 1) * nx].iter_mut().zip(&d[..nx]) {
            *x *= di;
        }
    }
}

/// `a <- D^-1 a D` in place for the `n x n` row-major `a`, the diagonal of
/// `D` (powers of two) into `d[..n]`; the caller scales `B` by `D^-1` and
/// `C` by `D`. Does nothing if the lengths do not match.
pub fn balance_row_major(a: &mut [f64], n: usize, d: &mut [f64]) {
    if a.len() != n * n || d.len() < n {
        return;
    }
    d[..n].fill(1.0);
    for _ in 0..MAX_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            let (mut col, mut row) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    col += a[j * n + i].abs();
                    row += a[i * n + j].abs();
                }
            }
            let Some(f) = factor(col, row) else {
                continue;
            };
            converged = false;
            d[i] *= f;
            for x in a[i * n..(i + 1) * n].iter_mut() {
                *x /= f;
            }
            for r in 0..n {
                a[r * n + i] *= f;
            }
        }
        if converged {
            return;
        }
    }
}

/// The power of two `f` that brings column norm `col * f` and row norm
/// `row / f` together, if it reduces their sum by 5 % at least.
fn factor(col: f64, row: f64) -> Option<f64> {
    if !(col > 0.0 && row > 0.0 && col.is_finite() && row.is_finite()) {
        return None;
    }
    let (mut c, mut f) = (col, 1.0f64);
    let sum = col + row;
    for _ in 0..64 {
        if c >= row / 2.0 {
            break;
        }
        f *= 2.0;
        c *= 4.0;
    }
    for _ in 0..64 {
        if c < row * 2.0 {
            break;
        }
        f /= 2.0;
        c /= 4.0;
    }
    ((c + row) / f < 0.95 * sum).then_some(f)
}
