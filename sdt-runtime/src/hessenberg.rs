//! Householder reduction of `(A, B, C)` to upper Hessenberg form.

use super::{dot, sqrt};

/// Overwrites `h` (holding `A`) with `H = Q^T A Q` upper Hessenberg, `b`
/// with `Q^T B` and `c` with `C Q`, `Q` orthogonal (never formed: each
/// Householder reflector is applied to `h`, `b` and `c` as it is made).
pub(crate) fn reduce<const NX: usize, const NU: usize, const NY: usize>(
    h: &mut [[f64; NX]; NX],
    b: &mut [[f64; NU]; NX],
    c: &mut [[f64; NX]; NY],
) {
    let mut v = [0.0f64; NX];
    for k in 0..NX.saturating_sub(2) {
        let mut norm2 = 0.0;
        for i in k + 1..NX {
            norm2 += h[i][k] * h[i][k];
        }
        let x0 = h[k + 1][k];
        let tail = norm2 - x0 * x0;
        if tail == 0.0 {
            continue;
        }
        let norm = sqrt(norm2);
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        for i in 0..NX {
            v[i] = if i > k { h[i][k] } else { 0.0 };
        }
        v[k + 1] = x0 - alpha;
        let beta = 2.0 / (tail + v[k + 1] * v[k + 1]);
        // H <- P H (rows k+1..), Q^T B <- P Q^T B; row by row, so that the
        // inner loops run along contiguous rows.
        let mut s = [0.0f64; NX];
        let mut sb = [0.0f64; NU];
        for i in k + 1..NX {
            let vi = v[i];
            for (sj, hij) in s[k..].iter_mut().zip(&h[i][k..]) {
                *sj += vi * hij;
            }
            for (sj, bij) in sb.iter_mut().zip(&b[i]) {
                *sj += vi * bij;
            }
        }
        for i in k + 1..NX {
            let f = beta * v[i];
            for (hij, sj) in h[i][k..].iter_mut().zip(&s[k..]) {
                *hij -= f * sj;
            }
            for (bij, sj) in b[i].iter_mut().zip(&sb) {
                *bij -= f * sj;
            }
        }
        // H <- H P (columns k+1..), C Q <- C Q P
        for row in h.iter_mut().chain(c.iter_mut()) {
            let s = beta * dot(&row[k + 1..], &v[k + 1..]);
            for (x, vj) in row[k + 1..].iter_mut().zip(&v[k + 1..]) {
                *x -= s * vj;
            }
        }
        h[k + 1][k] = alpha;
        for i in k + 2..NX {
            h[i][k] = 0.0;
        }
    }
}
