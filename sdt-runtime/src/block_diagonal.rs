//! Block diagonalisation of a real Schur form (Bavely and Stewart, 1979):
//! the leading group of diagonal blocks is split from the rest by the
//! non-orthogonal similarity `[[I, X], [0, I]]`, `X` solving a Sylvester
//! equation; when `X` would be large (close or defective eigenvalues), the
//! next diagonal block joins the group instead. The bound on `X` keeps the
//! transformation well conditioned, so the frequency response computed
//! from the blocks keeps its accuracy.

/// Largest entry of a decoupling `X` accepted (`cond([[I, X], [0, I]])` is
/// about `(1 + |X|)^2`).
const MAX_COUPLING: f64 = 100.0;

/// Size of the diagonal block of quasi-triangular `t` starting at `i`.
pub fn block_size(t: &[f64], n: usize, i: usize) -> usize {
    if i + 1 < n && t[(i + 1) * n + i] != 0.0 {
        2
    } else {
        1
    }
}

/// Splits quasi-triangular `t` (`nx x nx` row-major) into diagonal groups,
/// transforming `b` (rows, `nx x nu`) and `c` (columns, `ny x nx`) alike,
/// and writes the groups as `(start, size)` into `groups[..nx]`; returns
/// their number. Entries of `t` coupling two groups are zero afterwards.
/// `x` (`nx x nx`) is work space.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn split(
    t: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    nx: usize,
    nu: usize,
    ny: usize,
    x: &mut [f64],
    groups: &mut [(usize, usize)],
) -> usize {
    let n = nx;
    let t = &mut t[..n * n];
    let b = &mut b[..n * nu];
    let c = &mut c[..ny * n];
    let x = &mut x[..n * n];
    let mut count = 0;
    let mut start = 0;
    while start < n {
        let mut end = start + block_size(t, n, start);
        while end < n && !solve_coupling(t, n, start, end, x) {
            end += block_size(t, n, end);
        }
        if end < n {
            apply(t, b, c, n, nu, x, start, end);
        }
        groups[count] = (start, end - start);
        count += 1;
        start = end;
    }
    count
}

/// Solves `T11 X - X T22 = -T12` for the coupling of rows `r0..r1` with
/// the trailing rows `r1..`, `X` into `x[r0..r1][r1..]` (LAPACK `dtrsyl`
/// order: block columns of `T22` left to right, block rows of `T11` bottom
/// up, each a Kronecker system of order at most 4). `x[r0..r1][r1..]`
/// first holds `-T12`; once a block column of `X` is solved, its product
/// with the rows of `T22` to its right is added to the columns still to
/// solve, along contiguous rows. Returns `false` if a system is singular
/// or an entry of `X` exceeds [`MAX_COUPLING`].
fn solve_coupling(t: &[f64], n: usize, r0: usize, r1: usize, x: &mut [f64]) -> bool {
    for row in r0..r1 {
        for (xr, tr) in x[row * n + r1..(row + 1) * n]
            .iter_mut()
            .zip(&t[row * n + r1..(row + 1) * n])
        {
            *xr = -tr;
        }
    }
    let mut j = r1;
    while j < n {
        let nj = block_size(t, n, j);
        let mut i_end = r1;
        while i_end > r0 {
            let ni = if i_end >= r0 + 2 && t[(i_end - 1) * n + i_end - 2] != 0.0 {
                2
            } else {
                1
            };
            let i = i_end - ni;
            let mut rhs = [[0.0f64; 2]; 2];
            for p in 0..ni {
                for q in 0..nj {
                    let (row, col) = (i + p, j + q);
                    let mut s = x[row * n + col];
                    for k in i_end..r1 {
                        s -= t[row * n + k] * x[k * n + col];
                    }
                    rhs[p][q] = s;
                }
            }
            let Some(y) = small_sylvester(t, n, i, ni, j, nj, rhs) else {
                return false;
            };
            for p in 0..ni {
                for q in 0..nj {
                    // Also refuses NaN.
                    if y[p][q].abs().partial_cmp(&MAX_COUPLING) != Some(core::cmp::Ordering::Less) {
                        return false;
                    }
                    x[(i + p) * n + j + q] = y[p][q];
                }
            }
            i_end = i;
        }
        // The right-hand sides of the later columns: += X[.., j..j+nj] T22[j..j+nj, j+nj..].
        for row in r0..r1 {
            let xr = &mut x[row * n..(row + 1) * n];
            let (solved, later) = xr.split_at_mut(j + nj);
            for q in 0..nj {
                let f = solved[j + q];
                for (l, tq) in later
                    .iter_mut()
                    .zip(&t[(j + q) * n + j + nj..(j + q + 1) * n])
                {
                    *l += f * tq;
                }
            }
        }
        j += nj;
    }
    true
}

/// `A Y - Y B = R` for the diagonal blocks `A = t[i..i+ni][i..i+ni]`,
/// `B = t[j..j+nj][j..j+nj]` (orders 1 or 2), by Gaussian elimination
/// with partial pivoting on the Kronecker form (growth at most 8 at
/// order 4; the bound on `Y` checked by the caller catches what a small
/// pivot would spoil); `None` when a pivot is below `4 eps` times the
/// largest entry. Row exchanges only and one division per pivot: the
/// splitting makes a few hundred of these systems per preparation.
fn small_sylvester(
    t: &[f64],
    n_t: usize,
    i: usize,
    ni: usize,
    j: usize,
    nj: usize,
    rhs: [[f64; 2]; 2],
) -> Option<[[f64; 2]; 2]> {
    // Unknown y[p][q] is number p + ni q.
    let n = ni * nj;
    let mut k = [[0.0f64; 4]; 4];
    let mut r = [0.0f64; 4];
    for q in 0..nj {
        for p in 0..ni {
            let eq = p + ni * q;
            r[eq] = rhs[p][q];
            for pp in 0..ni {
                k[eq][pp + ni * q] += t[(i + p) * n_t + i + pp];
            }
            for qq in 0..nj {
                k[eq][p + ni * qq] -= t[(j + qq) * n_t + j + q];
            }
        }
    }
    let mut norm = 0.0f64;
    for row in &k {
        for v in row {
            norm = norm.max(v.abs());
        }
    }
    let limit = norm * f64::EPSILON * 4.0;
    let mut inv = [0.0f64; 4];
    for s in 0..n {
        let mut pr = s;
        for a in s + 1..n {
            if k[a][s].abs() > k[pr][s].abs() {
                pr = a;
            }
        }
        // Also refuses NaN.
        if k[pr][s].abs().partial_cmp(&limit) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        k.swap(s, pr);
        r.swap(s, pr);
        inv[s] = 1.0 / k[s][s];
        for a in s + 1..n {
            let l = k[a][s] * inv[s];
            for b in s + 1..n {
                k[a][b] -= l * k[s][b];
            }
            r[a] -= l * r[s];
        }
    }
    let mut z = [0.0f64; 4];
    for s in (0..n).rev() {
        let mut v = r[s];
        for b in s + 1..n {
            v -= k[s][b] * z[b];
        }
        z[s] = v * inv[s];
    }
    let mut y = [[0.0f64; 2]; 2];
    for (unknown, zs) in z[..n].iter().enumerate() {
        y[unknown % ni][unknown / ni] = *zs;
    }
    Some(y)
}

/// Applies the splitting similarity of rows `r0..r1` from the rest:
/// `T12 <- 0`, `B1 <- B1 - X B2`, `C2 <- C2 + C1 X`.
#[allow(clippy::too_many_arguments)]
fn apply(
    t: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    n: usize,
    nu: usize,
    x: &[f64],
    r0: usize,
    r1: usize,
) {
    // Rows r0..r1 of B from the rows r1.. (disjoint slices, so that the
    // loop along a row vectorises).
    let (b1, b2) = b.split_at_mut(r1 * nu);
    for i in r0..r1 {
        t[i * n + r1..(i + 1) * n].fill(0.0);
        if nu == 0 {
            continue;
        }
        let bi = &mut b1[i * nu..(i + 1) * nu];
        for (xij, bj) in x[i * n + r1..(i + 1) * n].iter().zip(b2.chunks_exact(nu)) {
            if *xij != 0.0 {
                for (bu, bju) in bi.iter_mut().zip(bj) {
                    *bu -= xij * bju;
                }
            }
        }
    }
    // Along the rows of C (contiguous).
    for row in c.chunks_exact_mut(n) {
        let (head, tail) = row.split_at_mut(r1);
        for i in r0..r1 {
            let ci = head[i];
            for (cj, xij) in tail.iter_mut().zip(&x[i * n + r1..(i + 1) * n]) {
                *cj += ci * xij;
            }
        }
    }
}
