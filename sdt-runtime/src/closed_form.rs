//! The sum over the closed-form groups, `G_f = D + sum_s c_fs terms[s]`
//! (complex scalars `c_fs` by real `NY x NU` matrices), for one or two
//! frequencies `f`: the inner loop of a block-diagonal frequency response.
//! A portable version, and on x86_64 an AVX2 + FMA one chosen at run time.
//!
//! Layouts (row-major): `terms[s * ny * nu + r * nu + u]`, `d[r * nu + u]`,
//! `coef[(2 f + part) * stride + s]` (`part` 0 real, 1 imaginary),
//! `out[f * ny * nu + r * nu + u]`.

use super::Complex64;

/// `out[f] = D + sum_{s < n} c_fs terms[s]` for `f < count` (1 or 2).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn sum(
    terms: &[f64],
    n: usize,
    d: &[f64],
    ny: usize,
    nu: usize,
    coef: &[f64],
    stride: usize,
    count: usize,
    out: &mut [Complex64],
) {
    #[cfg(target_arch = "x86_64")]
    if count == 2 && nu >= 4 && super::simd::has_avx2_fma() {
        // SAFETY: the processor and the operating system support AVX2 and FMA.
        unsafe { x86::sum_pair(terms, n, d, ny, nu, coef, stride, out) };
        return;
    }
    portable(terms, n, d, ny, nu, coef, stride, count, out);
}

/// [`sum`] in plain loops (vectorised by the compiler for the target).
#[allow(clippy::too_many_arguments)]
#[inline]
fn portable(
    terms: &[f64],
    n: usize,
    d: &[f64],
    ny: usize,
    nu: usize,
    coef: &[f64],
    stride: usize,
    count: usize,
    out: &mut [Complex64],
) {
    let m = ny * nu;
    let n = n.min(stride);
    for f in 0..count {
        let g = &mut out[f * m..(f + 1) * m];
        for (z, &dz) in g.iter_mut().zip(&d[..m]) {
            *z = Complex64::new(dz, 0.0);
        }
        let x = &coef[2 * f * stride..(2 * f + 1) * stride];
        let y = &coef[(2 * f + 1) * stride..(2 * f + 2) * stride];
        for s in 0..n {
            let (a, b) = (x[s], y[s]);
            for (z, t) in g.iter_mut().zip(&terms[s * m..(s + 1) * m]) {
                z.re += a * t;
                z.im += b * t;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Complex64;
    use core::arch::x86_64::{
        _mm256_broadcast_sd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };

    /// Two frequencies: per output row and pair of 4-wide column chunks,
    /// eight accumulators (2 frequencies x real, imaginary x 2 chunks) stay
    /// in registers over all states; each term is loaded once for both.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn sum_pair(
        terms: &[f64],
        n: usize,
        d: &[f64],
        ny: usize,
        nu: usize,
        coef: &[f64],
        stride: usize,
        out: &mut [Complex64],
    ) {
        let m = ny * nu;
        let n = n.min(stride);
        let (x0, y0) = (&coef[..n], &coef[stride..stride + n]);
        let (x1, y1) = (
            &coef[2 * stride..2 * stride + n],
            &coef[3 * stride..3 * stride + n],
        );
        let (out0, out1) = out[..2 * m].split_at_mut(m);
        let chunks = nu / 4;
        // Every term row read below lies in `terms[..n * m]`.
        let terms = &terms[..n * m];
        for r in 0..ny {
            let mut c = 0;
            while c < chunks {
                let two = c + 1 < chunks;
                let mut acc = [_mm256_setzero_pd(); 8];
                // SAFETY: for s < n, the 4 (or 8 when `two`) doubles from
                // s m + r nu + 4c lie in row r of term s, inside `terms`;
                // x0, y0, x1, y1 hold n values each.
                unsafe {
                    let mut p = terms.as_ptr().wrapping_add(r * nu + 4 * c);
                    for s in 0..n {
                        let t0 = _mm256_loadu_pd(p);
                        let t1 = if two {
                            _mm256_loadu_pd(p.add(4))
                        } else {
                            _mm256_setzero_pd()
                        };
                        let a0 = _mm256_broadcast_sd(x0.get_unchecked(s));
                        let b0 = _mm256_broadcast_sd(y0.get_unchecked(s));
                        let a1 = _mm256_broadcast_sd(x1.get_unchecked(s));
                        let b1 = _mm256_broadcast_sd(y1.get_unchecked(s));
                        acc[0] = _mm256_fmadd_pd(a0, t0, acc[0]);
                        acc[1] = _mm256_fmadd_pd(b0, t0, acc[1]);
                        acc[2] = _mm256_fmadd_pd(a1, t0, acc[2]);
                        acc[3] = _mm256_fmadd_pd(b1, t0, acc[3]);
                        acc[4] = _mm256_fmadd_pd(a0, t1, acc[4]);
                        acc[5] = _mm256_fmadd_pd(b0, t1, acc[5]);
                        acc[6] = _mm256_fmadd_pd(a1, t1, acc[6]);
                        acc[7] = _mm256_fmadd_pd(b1, t1, acc[7]);
                        // Only dereferenced for s < n.
                        p = p.wrapping_add(m);
                    }
                }
                let width = if two { 8 } else { 4 };
                let mut v = [[0.0f64; 8]; 4];
                for (k, lane) in v.iter_mut().enumerate() {
                    // SAFETY: each lane holds 8 doubles.
                    unsafe {
                        _mm256_storeu_pd(lane.as_mut_ptr(), acc[k]);
                        _mm256_storeu_pd(lane.as_mut_ptr().add(4), acc[4 + k]);
                    }
                }
                for j in 0..width {
                    let u = r * nu + 4 * c + j;
                    out0[u] = Complex64::new(d[u] + v[0][j], v[1][j]);
                    out1[u] = Complex64::new(d[u] + v[2][j], v[3][j]);
                }
                c += if two { 2 } else { 1 };
            }
            // Columns past the last full chunk.
            for u in r * nu + 4 * chunks..(r + 1) * nu {
                let (mut a, mut b, mut e, mut g) = (d[u], 0.0, d[u], 0.0);
                for s in 0..n {
                    let t = terms[s * m + u];
                    a += x0[s] * t;
                    b += y0[s] * t;
                    e += x1[s] * t;
                    g += y1[s] * t;
                }
                out0[u] = Complex64::new(a, b);
                out1[u] = Complex64::new(e, g);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 + FMA sum equals the portable one (to rounding: FMA rounds
    /// once) for column counts with and without a remainder.
    fn agree(nu: usize) {
        const NX: usize = 7;
        const NY: usize = 3;
        let mut x = 0.37f64;
        let mut next = || {
            x = (x * 3.7 + 0.123).fract();
            x - 0.5
        };
        let m = NY * nu;
        let terms: Vec<f64> = (0..NX * m).map(|_| next()).collect();
        let d: Vec<f64> = (0..m).map(|_| next()).collect();
        let coef: Vec<f64> = (0..4 * NX).map(|_| next()).collect();
        let zero = Complex64::new(0.0, 0.0);
        let (mut a, mut b) = (vec![zero; 2 * m], vec![zero; 2 * m]);
        portable(&terms, 6, &d, NY, nu, &coef, NX, 2, &mut a);
        sum(&terms, 6, &d, NY, nu, &coef, NX, 2, &mut b);
        for (va, vb) in a.iter().zip(&b) {
            let e = va - vb;
            assert!(e.re.abs() + e.im.abs() < 1e-14, "{va} {vb}");
        }
    }

    #[test]
    fn vector_and_portable_sums_agree() {
        agree(4);
        agree(7);
        agree(8);
        agree(13);
    }
}
