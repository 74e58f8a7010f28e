//! The sum over the closed-form groups, `G_f = D + sum_s c_fs terms[s]`
//! (complex scalars `c_fs` by real `NY x NU` matrices), for one or two
//! frequencies `f`: the inner loop of a block-diagonal frequency response.
//! A portable version, and on x86_64 an AVX2 + FMA one chosen at run time.

use super::Complex64;

/// Coefficients `[frequency][real, imaginary][state]`.
pub(crate) type Coefficients<const NX: usize> = [[[f64; NX]; 2]; 2];

/// `out[f] = D + sum_{s < n} c_fs terms[s]` for `f < count` (1 or 2).
pub(crate) fn sum<const NX: usize, const NU: usize, const NY: usize>(
    terms: &[[[f64; NU]; NY]; NX],
    n: usize,
    d: &[[f64; NU]; NY],
    coef: &Coefficients<NX>,
    count: usize,
    out: &mut [[[Complex64; NU]; NY]],
) {
    #[cfg(target_arch = "x86_64")]
    if count == 2 && NU >= 4 && super::simd::has_avx2_fma() {
        // SAFETY: the processor and the operating system support AVX2 and FMA.
        unsafe { x86::sum_pair(terms, n, d, coef, out) };
        return;
    }
    portable(terms, n, d, coef, count, out);
}

/// [`sum`] in plain loops (vectorised by the compiler for the target).
fn portable<const NX: usize, const NU: usize, const NY: usize>(
    terms: &[[[f64; NU]; NY]; NX],
    n: usize,
    d: &[[f64; NU]; NY],
    coef: &Coefficients<NX>,
    count: usize,
    out: &mut [[[Complex64; NU]; NY]],
) {
    for f in 0..count {
        let mut re = *d;
        let mut im = [[0.0f64; NU]; NY];
        let [x, y] = &coef[f];
        for s in 0..n.min(NX) {
            let (a, b) = (x[s], y[s]);
            let acc = re.as_flattened_mut().iter_mut().zip(im.as_flattened_mut());
            for ((re, im), t) in acc.zip(terms[s].as_flattened()) {
                *re += a * t;
                *im += b * t;
            }
        }
        for r in 0..NY {
            for u in 0..NU {
                out[f][r][u] = Complex64::new(re[r][u], im[r][u]);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Coefficients, Complex64};
    use core::arch::x86_64::{
        _mm256_broadcast_sd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };

    /// Two frequencies: per output row and pair of 4-wide column chunks,
    /// eight accumulators (2 frequencies x real, imaginary x 2 chunks) stay
    /// in registers over all states; each term is loaded once for both.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn sum_pair<const NX: usize, const NU: usize, const NY: usize>(
        terms: &[[[f64; NU]; NY]; NX],
        n: usize,
        d: &[[f64; NU]; NY],
        coef: &Coefficients<NX>,
        out: &mut [[[Complex64; NU]; NY]],
    ) {
        let [[x0, y0], [x1, y1]] = coef;
        let n = n.min(NX);
        let chunks = NU / 4;
        for r in 0..NY {
            let mut c = 0;
            while c < chunks {
                let two = c + 1 < chunks;
                let mut acc = [_mm256_setzero_pd(); 8];
                for s in 0..n {
                    let row = &terms[s][r];
                    // SAFETY: 4 (or 8 when `two`) doubles from column 4c lie in the row.
                    let (t0, t1) = unsafe {
                        let p = row.as_ptr().add(4 * c);
                        (
                            _mm256_loadu_pd(p),
                            if two {
                                _mm256_loadu_pd(p.add(4))
                            } else {
                                _mm256_setzero_pd()
                            },
                        )
                    };
                    let a0 = _mm256_broadcast_sd(&x0[s]);
                    let b0 = _mm256_broadcast_sd(&y0[s]);
                    let a1 = _mm256_broadcast_sd(&x1[s]);
                    let b1 = _mm256_broadcast_sd(&y1[s]);
                    acc[0] = _mm256_fmadd_pd(a0, t0, acc[0]);
                    acc[1] = _mm256_fmadd_pd(b0, t0, acc[1]);
                    acc[2] = _mm256_fmadd_pd(a1, t0, acc[2]);
                    acc[3] = _mm256_fmadd_pd(b1, t0, acc[3]);
                    acc[4] = _mm256_fmadd_pd(a0, t1, acc[4]);
                    acc[5] = _mm256_fmadd_pd(b0, t1, acc[5]);
                    acc[6] = _mm256_fmadd_pd(a1, t1, acc[6]);
                    acc[7] = _mm256_fmadd_pd(b1, t1, acc[7]);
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
                    let u = 4 * c + j;
                    out[0][r][u] = Complex64::new(d[r][u] + v[0][j], v[1][j]);
                    out[1][r][u] = Complex64::new(d[r][u] + v[2][j], v[3][j]);
                }
                c += if two { 2 } else { 1 };
            }
            // Columns past the last full chunk.
            for u in 4 * chunks..NU {
                let (mut a, mut b, mut e, mut g) = (d[r][u], 0.0, d[r][u], 0.0);
                for s in 0..n {
                    let t = terms[s][r][u];
                    a += x0[s] * t;
                    b += y0[s] * t;
                    e += x1[s] * t;
                    g += y1[s] * t;
                }
                out[0][r][u] = Complex64::new(a, b);
                out[1][r][u] = Complex64::new(e, g);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 + FMA sum equals the portable one (to rounding: FMA rounds
    /// once) for column counts with and without a remainder.
    fn agree<const NU: usize>() {
        const NX: usize = 7;
        const NY: usize = 3;
        let mut x = 0.37f64;
        let mut next = || {
            x = (x * 3.7 + 0.123).fract();
            x - 0.5
        };
        let mut terms = [[[0.0; NU]; NY]; NX];
        for t in terms.iter_mut().flatten().flatten() {
            *t = next();
        }
        let mut d = [[0.0; NU]; NY];
        for v in d.iter_mut().flatten() {
            *v = next();
        }
        let mut coef = [[[0.0; NX]; 2]; 2];
        for v in coef.iter_mut().flatten().flatten() {
            *v = next();
        }
        let zero = [[Complex64::new(0.0, 0.0); NU]; NY];
        let (mut a, mut b) = ([zero; 2], [zero; 2]);
        portable(&terms, 6, &d, &coef, 2, &mut a);
        sum(&terms, 6, &d, &coef, 2, &mut b);
        for (ga, gb) in a.iter().zip(&b) {
            for (ra, rb) in ga.iter().zip(gb) {
                for (va, vb) in ra.iter().zip(rb) {
                    let e = va - vb;
                    assert!(e.re.abs() + e.im.abs() < 1e-14, "{va} {vb}");
                }
            }
        }
    }

    #[test]
    fn vector_and_portable_sums_agree() {
        agree::<4>();
        agree::<7>();
        agree::<8>();
        agree::<13>();
    }
}
