//! Real Schur form of a Hessenberg matrix by the Francis double-shift QR
//! iteration, as LAPACK's `dlahqr` does it (the full Schur form is kept up
//! to date; deflation by the Ahues-Tisseur test; exceptional shifts every
//! ten iterations without deflation), with one addition: when convergence
//! is slow, shifts from the eigenvalues of the trailing 4x4 window
//! ([`window_shifts`]). The orthogonal transformations are applied to the
//! rows of `B` and the columns of `C` as they are made, so the Schur
//! vectors are never formed.

use super::sqrt;

/// Iterations without deflation before an exceptional shift.
const EXCEPTIONAL_SHIFT_EVERY: usize = 10;

/// Iterations without deflation from which the shifts may come from the
/// trailing 4x4 window ([`window_shifts`]).
const WINDOW_SHIFTS_FROM: usize = 2;

/// Reduces `h` (upper Hessenberg, `nx x nx` row-major) in place to upper
/// quasi-triangular `T = Z^T H Z` (diagonal blocks 1x1, or 2x2 with a zero
/// below them elsewhere), with `b <- Z^T b` (`nx x nu`) and `c <- c Z`
/// (`ny x nx`).
///
/// Returns `false` if the iteration did not converge; `h` is then still an
/// upper Hessenberg matrix orthogonally similar to the input, with `b` and
/// `c` transformed alike, so the system it describes is unchanged.
#[inline]
pub fn reduce(
    h: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    nx: usize,
    nu: usize,
    ny: usize,
) -> bool {
    let n = nx;
    let h = &mut h[..n * n];
    let b = &mut b[..n * nu];
    let c = &mut c[..ny * n];
    if n < 3 {
        // 1x1 and 2x2 matrices are their own quasi-triangular form.
        return true;
    }
    let ulp = f64::EPSILON;
    let small = f64::MIN_POSITIVE * (n as f64 / ulp);
    let max_iterations = 30 * n.max(10);
    let mut since_deflation = 0usize;
    // The second double shift of the window, for the next iteration.
    let mut pending: Option<[f64; 4]> = None;
    // The active window is rows and columns l..=i.
    let mut i = n - 1;
    loop {
        let mut l = 0;
        let mut converged = false;
        for _ in 0..=max_iterations {
            l = deflation_point(h, n, i, small, ulp);
            if l > 0 {
                h[l * n + l - 1] = 0.0;
            }
            if l + 1 >= i {
                converged = true;
                break;
            }
            since_deflation += 1;
            // Shifts from the trailing 4x4 window when convergence is slow
            // and that window is nearer to splitting off than the trailing
            // 2x2, its second pair on the next iteration.
            let shifts = if since_deflation >= WINDOW_SHIFTS_FROM
                && !since_deflation.is_multiple_of(EXCEPTIONAL_SHIFT_EVERY)
                && i - l >= 5
                && (pending.is_some()
                    || h[(i - 3) * n + i - 4].abs() < h[(i - 1) * n + i - 2].abs())
            {
                match pending.take() {
                    Some(next) => next,
                    None => match window_shifts(h, n, i) {
                        Some((first, second)) => {
                            pending = Some(second);
                            first
                        }
                        None => shifts(h, n, l, i, since_deflation),
                    },
                }
            } else {
                pending = None;
                shifts(h, n, l, i, since_deflation)
            };
            let (m, v) = start_of_bulge(h, n, l, i, shifts, ulp);
            chase_bulge(h, b, c, n, nu, l, m, i, v);
        }
        if !converged {
            return false;
        }
        // Rows l..=i now hold a 1x1 (l == i) or a 2x2 (l == i - 1) block.
        since_deflation = 0;
        if l < 2 {
            return true;
        }
        i = l - 1;
    }
}

/// The largest `k <= i` whose subdiagonal `h[k * n + k-1]` is negligible (`0` if
/// none is): the active block is then `k..=i`.
fn deflation_point(h: &[f64], n: usize, i: usize, small: f64, ulp: f64) -> usize {
    let mut k = i;
    while k > 0 {
        let sub = h[k * n + k - 1].abs();
        if sub <= small {
            break;
        }
        let mut tst = h[(k - 1) * n + k - 1].abs() + h[k * n + k].abs();
        if tst == 0.0 {
            if k >= 2 {
                tst += h[(k - 1) * n + k - 2].abs();
            }
            if k < i {
                tst += h[(k + 1) * n + k].abs();
            }
        }
        if sub <= ulp * tst {
            // Ahues and Tisseur (LAWN 122): a conservative small-subdiagonal test.
            let ab = sub.max(h[(k - 1) * n + k].abs());
            let ba = sub.min(h[(k - 1) * n + k].abs());
            let diff = (h[(k - 1) * n + k - 1] - h[k * n + k]).abs();
            let aa = h[k * n + k].abs().max(diff);
            let bb = h[k * n + k].abs().min(diff);
            let s = aa + ab;
            if ba * (ab / s) <= small.max(ulp * (bb * (aa / s))) {
                break;
            }
        }
        k -= 1;
    }
    k
}

/// The two shifts `(re1, im1, re2, im2)`: the eigenvalues of the trailing
/// 2x2 block of the window (a real pair is replaced by twice the one
/// nearer `h[i * n + i]`), or an exceptional shift after ten iterations without
/// deflation.
fn shifts(h: &[f64], n: usize, l: usize, i: usize, since: usize) -> [f64; 4] {
    let (mut h11, mut h12, mut h21, mut h22);
    if since.is_multiple_of(2 * EXCEPTIONAL_SHIFT_EVERY) {
        let s = h[i * n + i - 1].abs() + h[(i - 1) * n + i - 2].abs();
        h11 = 0.75 * s + h[i * n + i];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else if since.is_multiple_of(EXCEPTIONAL_SHIFT_EVERY) {
        let s = h[(l + 1) * n + l].abs() + h[(l + 2) * n + l + 1].abs();
        h11 = 0.75 * s + h[l * n + l];
        h12 = -0.4375 * s;
        h21 = s;
        h22 = h11;
    } else {
        h11 = h[(i - 1) * n + i - 1];
        h21 = h[i * n + i - 1];
        h12 = h[(i - 1) * n + i];
        h22 = h[i * n + i];
    }
    let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
    if s == 0.0 {
        return [0.0; 4];
    }
    h11 /= s;
    h21 /= s;
    h12 /= s;
    h22 /= s;
    let tr = (h11 + h22) / 2.0;
    let det = (h11 - tr) * (h22 - tr) - h12 * h21;
    let rtdisc = sqrt(det.abs());
    if det >= 0.0 {
        [tr * s, rtdisc * s, tr * s, -rtdisc * s]
    } else {
        let (r1, r2) = (tr + rtdisc, tr - rtdisc);
        let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
            r1
        } else {
            r2
        };
        [r * s, 0.0, r * s, 0.0]
    }
}

/// The eigenvalues of the 2x2 `[[a, b], [c, d]]` (scaled as in [`shifts`])
/// as a double shift `(re1, im1, re2, im2)`: a complex pair, or the two
/// real eigenvalues.
fn pair_shifts(a: f64, b: f64, c: f64, d: f64) -> [f64; 4] {
    let s = a.abs() + b.abs() + c.abs() + d.abs();
    if s == 0.0 {
        return [0.0; 4];
    }
    let (a, b, c, d) = (a / s, b / s, c / s, d / s);
    let tr = (a + d) / 2.0;
    let det = (a - tr) * (d - tr) - b * c;
    let rtdisc = sqrt(det.abs());
    if det >= 0.0 {
        [tr * s, rtdisc * s, tr * s, -rtdisc * s]
    } else {
        [(tr + rtdisc) * s, 0.0, (tr - rtdisc) * s, 0.0]
    }
}

/// Two double shifts (first, second) from the four eigenvalues of the
/// trailing 4x4 window `h[i-3..=i][i-3..=i]`, computed by the same
/// iteration on a copy: the pairs of its Schur form from the top (a
/// complex pair, or two real eigenvalues). When two pairs of close
/// eigenvalues (the modes of twin appendages) sit at the bottom, the
/// trailing 2x2 alone gives shifts that alternate between them and
/// convergence is linear; the window resolves both (on `sc_ten_mode_arrays`,
/// 20 % fewer reflectors). `None` if the copy does not converge.
fn window_shifts(h: &[f64], n: usize, i: usize) -> Option<([f64; 4], [f64; 4])> {
    let ulp = f64::EPSILON;
    let small = f64::MIN_POSITIVE * (4.0 / ulp);
    let mut w = [0.0f64; 16];
    for r in 0..4 {
        for c in 0..4 {
            if c + 1 >= r {
                w[r * 4 + c] = h[(i - 3 + r) * n + i - 3 + c];
            }
        }
    }
    // As `reduce` on the 4x4 (nothing else transformed).
    let (mut none_b, mut none_c) = ([0.0f64; 1], [0.0f64; 1]);
    let mut top = 3usize;
    let mut since = 0usize;
    let mut its = 0usize;
    while top >= 2 {
        if its > 30 * 10 {
            return None;
        }
        its += 1;
        let l = deflation_point(&w, 4, top, small, ulp);
        if l > 0 {
            w[l * 4 + l - 1] = 0.0;
        }
        if l + 1 >= top {
            if l == 0 {
                break;
            }
            top = l - 1;
            since = 0;
            continue;
        }
        since += 1;
        let rt = shifts(&w, 4, l, top, since);
        let (m, v) = start_of_bulge(&w, 4, l, top, rt, ulp);
        chase_bulge(&mut w, &mut none_b, &mut none_c, 4, 0, l, m, top, v);
    }
    // The eigenvalues from the top, the pairs of its 2x2 blocks together.
    let (mut re, mut im) = ([0.0f64; 4], [0.0f64; 4]);
    let (mut k, mut count) = (0usize, 0usize);
    while k < 4 {
        if k < 3 && w[(k + 1) * 4 + k] != 0.0 {
            let rt = pair_shifts(
                w[k * 4 + k],
                w[k * 4 + k + 1],
                w[(k + 1) * 4 + k],
                w[(k + 1) * 4 + k + 1],
            );
            re[count] = rt[0];
            im[count] = rt[1];
            re[count + 1] = rt[2];
            im[count + 1] = rt[3];
            count += 2;
            k += 2;
        } else {
            re[count] = w[k * 4 + k];
            count += 1;
            k += 1;
        }
    }
    // Two shifts that are a conjugate pair or both real: with a lone real
    // eigenvalue above a complex pair (real, pair, real), the two reals
    // together.
    Some(if im[0] == 0.0 && im[1] != 0.0 {
        ([re[1], im[1], re[2], im[2]], [re[0], 0.0, re[3], 0.0])
    } else {
        ([re[0], im[0], re[1], im[1]], [re[2], im[2], re[3], im[3]])
    })
}

/// Where the double-shift step starts: the largest `m` in `l..=i-2` at
/// which two consecutive subdiagonals are small enough to start the bulge
/// there, and the first column of `(H - s1)(H - s2)` (scaled) at `m`.
fn start_of_bulge(
    h: &[f64],
    n: usize,
    l: usize,
    i: usize,
    [rt1r, rt1i, rt2r, rt2i]: [f64; 4],
    ulp: f64,
) -> (usize, [f64; 3]) {
    let mut m = i - 2;
    loop {
        let s = (h[m * n + m] - rt2r).abs() + rt2i.abs() + h[(m + 1) * n + m].abs();
        let h21s = h[(m + 1) * n + m] / s;
        let mut v = [
            h21s * h[m * n + m + 1] + (h[m * n + m] - rt1r) * ((h[m * n + m] - rt2r) / s)
                - rt1i * (rt2i / s),
            h21s * (h[m * n + m] + h[(m + 1) * n + m + 1] - rt1r - rt2r),
            h21s * h[(m + 2) * n + m + 1],
        ];
        let s = v[0].abs() + v[1].abs() + v[2].abs();
        for x in v.iter_mut() {
            *x /= s;
        }
        if m == l {
            return (m, v);
        }
        let h00 = h[m * n + m - 1].abs() * (v[1].abs() + v[2].abs());
        let h11 = v[0].abs()
            * (h[(m - 1) * n + m - 1].abs() + h[m * n + m].abs() + h[(m + 1) * n + m + 1].abs());
        if h00 <= ulp * h11 {
            return (m, v);
        }
        m -= 1;
    }
}

/// One implicit double-shift QR step on the window `m..=i` (inside
/// `l..=i`): a 3x3 (last 2x2) reflector is made from `v` and chased down
/// the subdiagonal, each applied to the whole rows and columns of `h`.
#[allow(clippy::too_many_arguments)]
fn chase_bulge(
    h: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    n: usize,
    nu: usize,
    l: usize,
    m: usize,
    i: usize,
    mut v: [f64; 3],
) {
    for k in m..i {
        let nr = 3.min(i - k + 1);
        if k > m {
            for r in 0..nr {
                v[r] = h[(k + r) * n + k - 1];
            }
        }
        let (beta, t1) = reflector(&mut v, nr);
        if k > m {
            h[k * n + k - 1] = beta;
            h[(k + 1) * n + k - 1] = 0.0;
            if k + 1 < i {
                h[(k + 2) * n + k - 1] = 0.0;
            }
        } else if m > l {
            // LAPACK's form of h[k][k-1] = -h[k][k-1], safe when v underflows.
            h[k * n + k - 1] *= 1.0 - t1;
        }
        let v2 = v[1];
        let t2 = t1 * v2;
        if nr == 3 {
            let v3 = v[2];
            let t3 = t1 * v3;
            // Along the three rows (contiguous, so that it vectorises).
            let (r0, rest) = h[k * n..(k + 3) * n].split_at_mut(n);
            let (r1, r2) = rest.split_at_mut(n);
            rows3(&mut r0[k..], &mut r1[k..], &mut r2[k..], v2, v3, t1, t2, t3);
            let (r0, rest) = b[k * nu..(k + 3) * nu].split_at_mut(nu);
            let (r1, r2) = rest.split_at_mut(nu);
            rows3(r0, r1, r2, v2, v3, t1, t2, t3);
            for row in h.chunks_exact_mut(n).take((k + 3).min(i) + 1) {
                let s = row[k] + v2 * row[k + 1] + v3 * row[k + 2];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
                row[k + 2] -= s * t3;
            }
            for row in c.chunks_exact_mut(n) {
                let s = row[k] + v2 * row[k + 1] + v3 * row[k + 2];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
                row[k + 2] -= s * t3;
            }
        } else if nr == 2 {
            let (r0, r1) = h[k * n..(k + 2) * n].split_at_mut(n);
            rows2(&mut r0[k..], &mut r1[k..], v2, t1, t2);
            let (r0, r1) = b[k * nu..(k + 2) * nu].split_at_mut(nu);
            rows2(r0, r1, v2, t1, t2);
            for row in h.chunks_exact_mut(n).take(i + 1) {
                let s = row[k] + v2 * row[k + 1];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
            }
            for row in c.chunks_exact_mut(n) {
                let s = row[k] + v2 * row[k + 1];
                row[k] -= s * t1;
                row[k + 1] -= s * t2;
            }
        }
    }
}

/// A 3x3 reflector `(1, v2, v3)`, `(t1, t2, t3)` applied to three rows.
#[allow(clippy::too_many_arguments)]
#[inline]
fn rows3(
    r0: &mut [f64],
    r1: &mut [f64],
    r2: &mut [f64],
    v2: f64,
    v3: f64,
    t1: f64,
    t2: f64,
    t3: f64,
) {
    for ((x0, x1), x2) in r0.iter_mut().zip(r1.iter_mut()).zip(r2.iter_mut()) {
        let s = *x0 + v2 * *x1 + v3 * *x2;
        *x0 -= s * t1;
        *x1 -= s * t2;
        *x2 -= s * t3;
    }
}

/// A 2x2 reflector `(1, v2)`, `(t1, t2)` applied to two rows.
#[inline]
fn rows2(r0: &mut [f64], r1: &mut [f64], v2: f64, t1: f64, t2: f64) {
    for (x0, x1) in r0.iter_mut().zip(r1.iter_mut()) {
        let s = *x0 + v2 * *x1;
        *x0 -= s * t1;
        *x1 -= s * t2;
    }
}

/// Householder reflector `I - tau [1; u] [1; u]^T` mapping `v[..n]` to
/// `(beta, 0, ..)` (LAPACK `dlarfg`): `u` is written to `v[1..n]`; returns
/// `(beta, tau)` (`tau = 0` when `v[1..n]` is already zero).
#[inline]
fn reflector(v: &mut [f64; 3], n: usize) -> (f64, f64) {
    let alpha = v[0];
    let mut xnorm2 = 0.0;
    for x in &v[1..n] {
        xnorm2 += x * x;
    }
    if xnorm2 == 0.0 {
        return (alpha, 0.0);
    }
    // The entries are those of a bulge, far from overflow: no hypot.
    let norm = sqrt(alpha * alpha + xnorm2);
    let beta = if alpha >= 0.0 { -norm } else { norm };
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for x in v[1..n].iter_mut() {
        *x *= scale;
    }
    v[0] = beta;
    (beta, tau)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hessenberg;

    /// Twin lightly damped pairs (two appendages with nearly equal modes,
    /// the case of the window shifts) and a few others, in a dense
    /// orthogonal basis: the Schur form is quasi-triangular, orthogonally
    /// similar to `A` (through `B = I` and `C = I`, which end as `Z^T`
    /// and `Z`), and its blocks carry the eigenvalues the model was built
    /// with.
    #[test]
    fn twin_modes_reach_the_schur_form() {
        const N: usize = 12;
        // (natural frequency, damping ratio) of each pair.
        let modes = [
            (10.0, 0.005),
            (10.001, 0.005),
            (40.0, 0.002),
            (40.0005, 0.002),
            (3.0, 0.01),
            (120.0, 0.001),
        ];
        let mut a = [0.0f64; N * N];
        for (k, &(w, z)) in modes.iter().enumerate() {
            let i = 2 * k;
            a[i * N + i + 1] = 1.0;
            a[(i + 1) * N + i] = -w * w;
            a[(i + 1) * N + i + 1] = -2.0 * z * w;
        }
        // A dense orthogonal basis: a product of Householder reflectors
        // from a fixed pseudo-random sequence, applied as Q A Q^T.
        let mut x = 0.4242f64;
        let mut next = || {
            x = (x * 7.13 + 0.291).fract();
            x - 0.5
        };
        for _ in 0..4 {
            let v: Vec<f64> = (0..N).map(|_| next()).collect();
            let vv: f64 = v.iter().map(|t| t * t).sum();
            // Rows: A <- (I - 2 v v^T / vv) A, then columns likewise.
            for c in 0..N {
                let s: f64 = (0..N).map(|r| v[r] * a[r * N + c]).sum::<f64>() * 2.0 / vv;
                for r in 0..N {
                    a[r * N + c] -= s * v[r];
                }
            }
            for r in 0..N {
                let s: f64 = (0..N).map(|c| a[r * N + c] * v[c]).sum::<f64>() * 2.0 / vv;
                for c in 0..N {
                    a[r * N + c] -= s * v[c];
                }
            }
        }
        let mut t = a;
        let mut b = [0.0f64; N * N];
        let mut c = [0.0f64; N * N];
        for k in 0..N {
            b[k * N + k] = 1.0;
            c[k * N + k] = 1.0;
        }
        let (mut work, mut work_u) = ([0.0f64; 2 * N], [0.0f64; N]);
        hessenberg::reduce(&mut t, &mut b, &mut c, N, N, N, &mut work, &mut work_u);
        assert!(reduce(&mut t, &mut b, &mut c, N, N, N));
        let norm = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
        // Quasi-triangular: nothing below the subdiagonal, no two
        // consecutive nonzero subdiagonals.
        for r in 0..N {
            for k in 0..r.saturating_sub(1) {
                assert_eq!(t[r * N + k], 0.0, "t[{r}][{k}]");
            }
        }
        for r in 2..N {
            assert!(t[r * N + r - 1] == 0.0 || t[(r - 1) * N + r - 2] == 0.0);
        }
        // T = Z^T A Z with Z^T = b, Z = c, and Z^T Z = I.
        for r in 0..N {
            for k in 0..N {
                let mut za = 0.0;
                let mut zz = 0.0;
                for p in 0..N {
                    let mut az = 0.0;
                    for q in 0..N {
                        az += a[p * N + q] * c[q * N + k];
                    }
                    za += b[r * N + p] * az;
                    zz += b[r * N + p] * c[p * N + k];
                }
                assert!((za - t[r * N + k]).abs() <= 1e-12 * norm, "T[{r}][{k}]");
                let id = if r == k { 1.0 } else { 0.0 };
                assert!((zz - id).abs() <= 1e-13, "Z^T Z [{r}][{k}]");
            }
        }
        // The eigenvalues of the 2x2 blocks (all pairs are complex):
        // -z w +- j w sqrt(1 - z^2), each found once.
        let mut found = [false; 6];
        let mut k = 0;
        while k < N {
            assert!(
                k + 1 < N && t[(k + 1) * N + k] != 0.0,
                "a real eigenvalue at {k}"
            );
            let (p, q, r, s) = (
                t[k * N + k],
                t[k * N + k + 1],
                t[(k + 1) * N + k],
                t[(k + 1) * N + k + 1],
            );
            let re = (p + s) / 2.0;
            let im = sqrt(((p - s) * (p - s) / 4.0 + q * r).abs());
            let j = modes
                .iter()
                .position(|&(w, z)| {
                    let (er, ei) = (-z * w, w * sqrt(1.0 - z * z));
                    ((re - er).powi(2) + (im - ei).powi(2)).sqrt() <= 1e-9 * w
                })
                .unwrap_or_else(|| panic!("block {k}: {re} +- {im} j is not an eigenvalue"));
            assert!(!found[j], "mode {j} found twice");
            found[j] = true;
            k += 2;
        }
    }
}
