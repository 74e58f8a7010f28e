//! Types and kernels shared by generated models (see the crate docs).

pub use num_complex::Complex64;

/// `0` when every parameter lies in its range and the results are finite.
pub const OK: i32 = 0;
/// A parameter lies outside its declared range (the model is still evaluated).
pub const OUT_OF_RANGE: i32 = 1;
/// A pivot vanished: `j w` is (numerically) a pole, or a matrix to invert
/// is singular; the results may hold infinities or NaNs.
pub const SINGULAR: i32 = 2;

/// A state-space model of fixed size: `xd = A x + B u`, `y = C x + D u`
/// (or, after [`Model::discretize`], `x[k+1] = Ad x[k] + Bd u[k]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace<const NX: usize, const NU: usize, const NY: usize> {
    /// State matrix, `a[row][column]`.
    pub a: [[f64; NX]; NX],
    /// Input matrix.
    pub b: [[f64; NU]; NX],
    /// Output matrix.
    pub c: [[f64; NX]; NY],
    /// Feedthrough matrix.
    pub d: [[f64; NU]; NY],
}

impl<const NX: usize, const NU: usize, const NY: usize> StateSpace<NX, NU, NY> {
    /// All matrices zero.
    pub const fn zeroed() -> Self {
        StateSpace {
            a: [[0.0; NX]; NX],
            b: [[0.0; NU]; NX],
            c: [[0.0; NX]; NY],
            d: [[0.0; NU]; NY],
        }
    }
}

impl<const NX: usize, const NU: usize, const NY: usize> Default for StateSpace<NX, NU, NY> {
    fn default() -> Self {
        Self::zeroed()
    }
}

/// What a generated model says about one of its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    /// Name (also the field of the model's `Params`).
    pub name: &'static str,
    /// Nominal value (SI; radians for angles).
    pub nominal: f64,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// A joint angle (the model depends on `tan(theta / 4)`).
    pub angle: bool,
    /// Occurrences in the LFT (0: the model does not depend on it).
    pub occurrences: usize,
}

/// A generated model: a zero-sized type per model, with its sizes as the
/// const parameters (stable Rust cannot size arrays by associated consts,
/// so the sizes are both const parameters and the consts `NX`, `NU`, `NY`).
///
/// The `*_into` methods return a status: [`OK`], [`OUT_OF_RANGE`] (the
/// model is still evaluated at the values given) or [`SINGULAR`].
pub trait Model<const NX: usize, const NU: usize, const NY: usize> {
    /// Model name.
    const NAME: &'static str;
    /// Number of states.
    const NX: usize = NX;
    /// Number of inputs.
    const NU: usize = NU;
    /// Number of outputs.
    const NY: usize = NY;
    /// Parameters, in declaration order (the fields of `Params`).
    const PARAMS: &'static [ParamInfo];
    /// Input names.
    const INPUT_NAMES: [&'static str; NU];
    /// Output names.
    const OUTPUT_NAMES: [&'static str; NY];
    /// One `f64` field per parameter (physical units).
    type Params: Copy;

    /// Every parameter at its nominal value.
    fn nominal() -> Self::Params;
    /// Parameters from values in declaration order (missing ones nominal).
    fn params_from_slice(values: &[f64]) -> Self::Params;
    /// [`OK`], or [`OUT_OF_RANGE`] if a parameter is outside its range or not finite.
    fn status(p: &Self::Params) -> i32;
    /// `A, B, C, D` at `p`, written into `out`.
    fn eval_into(p: &Self::Params, out: &mut StateSpace<NX, NU, NY>) -> i32;

    /// `A, B, C, D` at `p`.
    fn eval(p: &Self::Params) -> StateSpace<NX, NU, NY> {
        let mut out = StateSpace::zeroed();
        Self::eval_into(p, &mut out);
        out
    }

    /// `G(j w)` at one frequency (rad/s), written into `out`.
    fn freq_response_into(p: &Self::Params, w: f64, out: &mut [[Complex64; NU]; NY]) -> i32 {
        let mut ss = StateSpace::zeroed();
        let status = Self::eval_into(p, &mut ss);
        let mut f = FreqResponse::new(&ss);
        status.max(f.eval(w, out))
    }

    /// `G(j w) = C (j w I - A)^-1 B + D` at one frequency (rad/s).
    fn freq_response(p: &Self::Params, w: f64) -> [[Complex64; NU]; NY] {
        let mut out = [[Complex64::new(0.0, 0.0); NU]; NY];
        Self::freq_response_into(p, w, &mut out);
        out
    }

    /// `G(j w_k)` into `out[k]` for `k < min(w.len(), out.len())`; the
    /// model is evaluated and reduced to Hessenberg form once.
    fn freq_response_many(p: &Self::Params, w: &[f64], out: &mut [[[Complex64; NU]; NY]]) -> i32 {
        let mut ss = StateSpace::zeroed();
        let mut status = Self::eval_into(p, &mut ss);
        let mut f = FreqResponse::new(&ss);
        for (wk, g) in w.iter().zip(out.iter_mut()) {
            status = status.max(f.eval(*wk, g));
        }
        status
    }

    /// Zero-order-hold discretisation with step `dt` (s), written into `out`.
    fn discretize_into(p: &Self::Params, dt: f64, out: &mut StateSpace<NX, NU, NY>) -> i32;

    /// Zero-order-hold discretisation with step `dt` (s): `a`, `b` hold `Ad`, `Bd`.
    fn discretize(p: &Self::Params, dt: f64) -> StateSpace<NX, NU, NY> {
        let mut out = StateSpace::zeroed();
        Self::discretize_into(p, dt, &mut out);
        out
    }
}

/// Square root (libm: the same in `std` and `no_std` builds).
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Tangent (libm).
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// Solves `a x = b` in place (`b` becomes `x`) by LU with partial pivoting;
/// `a` is overwritten. Returns [`SINGULAR`] if a pivot is zero (the result
/// then holds infinities or NaNs), else [`OK`].
pub fn lu_solve<const S: usize, const K: usize>(
    a: &mut [[f64; S]; S],
    b: &mut [[f64; K]; S],
) -> i32 {
    let mut status = OK;
    for k in 0..S {
        let mut p = k;
        let mut big = a[k][k].abs();
        for i in k + 1..S {
            if a[i][k].abs() > big {
                big = a[i][k].abs();
                p = i;
            }
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let pivot = a[k][k];
        if pivot == 0.0 {
            status = SINGULAR;
        }
        let inv = 1.0 / pivot;
        for i in k + 1..S {
            let l = a[i][k] * inv;
            if l != 0.0 {
                for j in k + 1..S {
                    a[i][j] -= l * a[k][j];
                }
                for j in 0..K {
                    b[i][j] -= l * b[k][j];
                }
            }
        }
    }
    for i in (0..S).rev() {
        for j in i + 1..S {
            let u = a[i][j];
            if u != 0.0 {
                for c in 0..K {
                    b[i][c] -= u * b[j][c];
                }
            }
        }
        let inv = 1.0 / a[i][i];
        for c in 0..K {
            b[i][c] *= inv;
        }
    }
    status
}

/// A model prepared for repeated frequency evaluation: `H = Q^T A Q` upper
/// Hessenberg (Householder), `Q^T B`, `C Q`, `D`, and the work arrays of
/// one solve. Each frequency then costs `O(NX^2 NU)`: the sub-diagonal is
/// eliminated with pivoting between adjacent rows, then one back substitution.
#[derive(Debug, Clone)]
pub struct FreqResponse<const NX: usize, const NU: usize, const NY: usize> {
    h: [[f64; NX]; NX],
    qb: [[f64; NU]; NX],
    cq: [[f64; NX]; NY],
    d: [[f64; NU]; NY],
    tiny: f64,
    // Upper-triangular factor of `j w I - H` (real and imaginary parts) and
    // the right-hand side / solution, one row per state.
    ur: [[f64; NX]; NX],
    ui: [[f64; NX]; NX],
    xr: [[f64; NU]; NX],
    xi: [[f64; NU]; NX],
}

impl<const NX: usize, const NU: usize, const NY: usize> FreqResponse<NX, NU, NY> {
    /// Reduces `ss` to Hessenberg form.
    pub fn new(ss: &StateSpace<NX, NU, NY>) -> Self {
        let mut h = ss.a;
        let mut qb = ss.b;
        let mut cq = ss.c;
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
            let vnorm2 = tail + v[k + 1] * v[k + 1];
            let beta = 2.0 / vnorm2;
            // H <- P H (rows k+1..), Q^T B <- P Q^T B
            for j in k..NX {
                let mut s = 0.0;
                for i in k + 1..NX {
                    s += v[i] * h[i][j];
                }
                s *= beta;
                for i in k + 1..NX {
                    h[i][j] -= s * v[i];
                }
            }
            for j in 0..NU {
                let mut s = 0.0;
                for i in k + 1..NX {
                    s += v[i] * qb[i][j];
                }
                s *= beta;
                for i in k + 1..NX {
                    qb[i][j] -= s * v[i];
                }
            }
            // H <- H P (columns k+1..), C Q <- C Q P
            for i in 0..NX {
                let mut s = 0.0;
                for j in k + 1..NX {
                    s += h[i][j] * v[j];
                }
                s *= beta;
                for j in k + 1..NX {
                    h[i][j] -= s * v[j];
                }
            }
            for i in 0..NY {
                let mut s = 0.0;
                for j in k + 1..NX {
                    s += cq[i][j] * v[j];
                }
                s *= beta;
                for j in k + 1..NX {
                    cq[i][j] -= s * v[j];
                }
            }
            h[k + 1][k] = alpha;
            for i in k + 2..NX {
                h[i][k] = 0.0;
            }
        }
        let mut scale = f64::MIN_POSITIVE;
        for row in &h {
            for x in row {
                scale = scale.max(x.abs());
            }
        }
        FreqResponse {
            h,
            qb,
            cq,
            d: ss.d,
            tiny: scale * f64::EPSILON,
            ur: [[0.0; NX]; NX],
            ui: [[0.0; NX]; NX],
            xr: [[0.0; NU]; NX],
            xi: [[0.0; NU]; NX],
        }
    }

    /// `G(j w)` into `out`: [`OK`], or [`SINGULAR`] if `j w` is numerically a
    /// pole (or `w` is not finite).
    pub fn eval(&mut self, w: f64, out: &mut [[Complex64; NU]; NY]) -> i32 {
        let mut status = if w.is_finite() { OK } else { SINGULAR };
        if NX > 0 {
            status = status.max(self.solve(w));
        }
        for r in 0..NY {
            let mut gr = self.d[r];
            let mut gi = [0.0f64; NU];
            for k in 0..NX {
                let c = self.cq[r][k];
                for j in 0..NU {
                    gr[j] += c * self.xr[k][j];
                    gi[j] += c * self.xi[k][j];
                }
            }
            for j in 0..NU {
                out[r][j] = Complex64::new(gr[j], gi[j]);
            }
        }
        status
    }

    /// `(j w I - H) X = Q^T B` into `xr`, `xi` (requires `NX > 0`).
    fn solve(&mut self, w: f64) -> i32 {
        let mut status = OK;
        let n = NX;
        let h = &self.h;
        let (ur, ui, xr, xi) = (&mut self.ur, &mut self.ui, &mut self.xr, &mut self.xi);
        // The current (eliminated) row, starting as row 0 of j w I - H.
        let mut cr = [0.0f64; NX];
        let mut ci = [0.0f64; NX];
        let mut bi = [0.0f64; NU];
        for j in 0..n {
            cr[j] = -h[0][j];
        }
        ci[0] = w;
        let mut br = self.qb[0];
        for k in 0..n - 1 {
            // Row k + 1 of j w I - H: real but for j w on the diagonal; its
            // entry in column k is `sub`.
            let sub = -h[k + 1][k];
            let piv2 = cr[k] * cr[k] + ci[k] * ci[k];
            if sub * sub > piv2 {
                // Pivot on row k + 1 (real in column k); the current row is
                // eliminated with l = cur[k] / sub and stays current.
                let (lr, li) = (cr[k] / sub, ci[k] / sub);
                for j in k..n {
                    ur[k][j] = -h[k + 1][j];
                    ui[k][j] = 0.0;
                }
                ui[k][k + 1] = w;
                for j in k + 1..n {
                    let (pr, pi) = (ur[k][j], ui[k][j]);
                    cr[j] -= lr * pr - li * pi;
                    ci[j] -= lr * pi + li * pr;
                }
                xr[k] = self.qb[k + 1];
                xi[k] = [0.0; NU];
                for c in 0..NU {
                    let pr = xr[k][c];
                    br[c] -= lr * pr;
                    bi[c] -= li * pr;
                }
            } else {
                // Pivot on the current row; row k + 1 becomes current with
                // l = sub / cur[k].
                let (lr, li) = {
                    let inv = 1.0 / piv2;
                    (sub * cr[k] * inv, -sub * ci[k] * inv)
                };
                ur[k][k..].copy_from_slice(&cr[k..]);
                ui[k][k..].copy_from_slice(&ci[k..]);
                xr[k] = br;
                xi[k] = bi;
                for j in k + 1..n {
                    let (pr, pi) = (cr[j], ci[j]);
                    cr[j] = -h[k + 1][j] - (lr * pr - li * pi);
                    ci[j] = -(lr * pi + li * pr);
                }
                ci[k + 1] += w;
                for c in 0..NU {
                    let (pr, pi) = (br[c], bi[c]);
                    br[c] = self.qb[k + 1][c] - (lr * pr - li * pi);
                    bi[c] = -(lr * pi + li * pr);
                }
            }
        }
        ur[n - 1] = cr;
        ui[n - 1] = ci;
        xr[n - 1] = br;
        xi[n - 1] = bi;
        // Back substitution.
        for i in (0..n).rev() {
            let mut sr = xr[i];
            let mut si = xi[i];
            for j in i + 1..n {
                let (a, b) = (ur[i][j], ui[i][j]);
                for c in 0..NU {
                    sr[c] -= a * xr[j][c] - b * xi[j][c];
                    si[c] -= a * xi[j][c] + b * xr[j][c];
                }
            }
            let (pr, pi) = (ur[i][i], ui[i][i]);
            let m2 = pr * pr + pi * pi;
            if sqrt(m2) <= self.tiny {
                status = SINGULAR;
            }
            let (qr, qi) = (pr / m2, -pi / m2);
            for c in 0..NU {
                let (a, b) = (sr[c], si[c]);
                xr[i][c] = a * qr - b * qi;
                xi[i][c] = a * qi + b * qr;
            }
        }
        status
    }
}

/// `c = a b` for square matrices.
fn matmul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..N {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// Pade-13 coefficients (Higham 2005).
const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `exp(m)` by scaling and squaring with the degree-13 Pade approximant
/// (Higham 2005); at most 64 squarings.
pub fn expm<const N: usize>(m: &[[f64; N]; N]) -> ([[f64; N]; N], i32) {
    const THETA13: f64 = 5.371920351148152;
    let mut norm = 0.0f64;
    for j in 0..N {
        let mut s = 0.0;
        for i in 0..N {
            s += m[i][j].abs();
        }
        norm = norm.max(s);
    }
    let mut status = if norm.is_finite() { OK } else { SINGULAR };
    let mut s = 0u32;
    let mut scale = 1.0f64;
    for _ in 0..64 {
        if norm * scale > THETA13 {
            scale *= 0.5;
            s += 1;
        }
    }
    let mut a = *m;
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    let a2 = matmul(&a, &a);
    let a4 = matmul(&a2, &a2);
    let a6 = matmul(&a4, &a2);
    let b = &PADE13;
    let mut u1 = [[0.0; N]; N];
    let mut v1 = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            u1[i][j] = b[13] * a6[i][j] + b[11] * a4[i][j] + b[9] * a2[i][j];
            v1[i][j] = b[12] * a6[i][j] + b[10] * a4[i][j] + b[8] * a2[i][j];
        }
    }
    let mut u2 = matmul(&a6, &u1);
    let mut v = matmul(&a6, &v1);
    for i in 0..N {
        for j in 0..N {
            u2[i][j] += b[7] * a6[i][j] + b[5] * a4[i][j] + b[3] * a2[i][j];
            v[i][j] += b[6] * a6[i][j] + b[4] * a4[i][j] + b[2] * a2[i][j];
        }
        u2[i][i] += b[1];
        v[i][i] += b[0];
    }
    let u = matmul(&a, &u2);
    // (V - U) R = V + U
    let mut p = [[0.0; N]; N];
    let mut q = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            p[i][j] = v[i][j] - u[i][j];
            q[i][j] = v[i][j] + u[i][j];
        }
    }
    status = status.max(lu_solve(&mut p, &mut q));
    let mut r = q;
    for k in 0..64 {
        if k < s {
            r = matmul(&r, &r);
        }
    }
    (r, status)
}

/// Zero-order hold of `ss` with step `dt`: `exp([[A, B], [0, 0]] dt)` holds
/// `Ad` and `Bd`; `c`, `d` are copied. `N` must be `NX + NU` (else the
/// result is `ss` unchanged with status [`SINGULAR`]).
pub fn zero_order_hold<const NX: usize, const NU: usize, const NY: usize, const N: usize>(
    ss: &StateSpace<NX, NU, NY>,
    dt: f64,
    out: &mut StateSpace<NX, NU, NY>,
) -> i32 {
    *out = *ss;
    if N != NX + NU {
        return SINGULAR;
    }
    let mut m = [[0.0; N]; N];
    for i in 0..NX {
        for j in 0..NX {
            m[i][j] = ss.a[i][j] * dt;
        }
        for j in 0..NU {
            m[i][NX + j] = ss.b[i][j] * dt;
        }
    }
    let (e, status) = expm(&m);
    for i in 0..NX {
        for j in 0..NX {
            out.a[i][j] = e[i][j];
        }
        for j in 0..NU {
            out.b[i][j] = e[i][NX + j];
        }
    }
    if dt.is_finite() {
        status
    } else {
        SINGULAR
    }
}
