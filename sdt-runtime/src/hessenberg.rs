//! Householder reduction of `(A, B, C)` to upper Hessenberg form.

use super::{dot, sqrt};

/// Overwrites `h` (holding `A`, `nx x nx` row-major) with `H = Q^T A Q`
/// upper Hessenberg, `b` (`nx x nu`) with `Q^T B` and `c` (`ny x nx`) with
/// `C Q`, `Q` orthogonal (never formed: each Householder reflector is
/// applied to `h`, `b` and `c` as it is made). `work` (`2 nx` values) and
/// `work_u` (`nu` values) are work space, untouched when `nx < 3`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn reduce(
    h: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    nx: usize,
    nu: usize,
    ny: usize,
    work: &mut [f64],
    work_u: &mut [f64],
) {
    let n = nx;
    if n < 3 {
        // Already upper Hessenberg.
        return;
    }
    let (v, s) = work[..2 * n].split_at_mut(n);
    let sb = &mut work_u[..nu];
    let h = &mut h[..n * n];
    let b = &mut b[..n * nu];
    let c = &mut c[..ny * n];
    for k in 0..n.saturating_sub(2) {
        let mut norm2 = 0.0;
        for i in k + 1..n {
            norm2 += h[i * n + k] * h[i * n + k];
        }
        let x0 = h[(k + 1) * n + k];
        let tail = norm2 - x0 * x0;
        if tail == 0.0 {
            continue;
        }
        let norm = sqrt(norm2);
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        for i in 0..n {
            v[i] = if i > k { h[i * n + k] } else { 0.0 };
        }
        v[k + 1] = x0 - alpha;
        let beta = 2.0 / (tail + v[k + 1] * v[k + 1]);
        // H <- P H (rows k+1..), Q^T B <- P Q^T B; row by row, so that the
        // inner loops run along contiguous rows.
        s.fill(0.0);
        sb.fill(0.0);
        for i in k + 1..n {
            let vi = v[i];
            for (sj, hij) in s[k..].iter_mut().zip(&h[i * n + k..(i + 1) * n]) {
                *sj += vi * hij;
            }
            for (sj, bij) in sb.iter_mut().zip(&b[i * nu..(i + 1) * nu]) {
                *sj += vi * bij;
            }
        }
        for i in k + 1..n {
            let f = beta * v[i];
            for (hij, sj) in h[i * n + k..(i + 1) * n].iter_mut().zip(&s[k..]) {
                *hij -= f * sj;
            }
            for (bij, sj) in b[i * nu..(i + 1) * nu].iter_mut().zip(sb.iter()) {
                *bij -= f * sj;
            }
        }
        // H <- H P (columns k+1..), C Q <- C Q P
        for row in h.chunks_exact_mut(n).chain(c.chunks_exact_mut(n)) {
            let s = beta * dot(&row[k + 1..], &v[k + 1..]);
            for (x, vj) in row[k + 1..].iter_mut().zip(&v[k + 1..]) {
                *x -= s * vj;
            }
        }
        h[(k + 1) * n + k] = alpha;
        for i in k + 2..n {
            h[i * n + k] = 0.0;
        }
    }
}
