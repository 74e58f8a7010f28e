//! Frequency response `G(j w) = C (j w I - A)^-1 B + D`, prepared once and
//! evaluated at many frequencies.
//!
//! The algorithm works on caller-provided slices ([`Arrays`], sizes and
//! scalars in [`Shape`]): [`prepare`] reduces the model, [`eval_many`]
//! evaluates it. [`PreparedResponse`] holds the arrays for a model of fixed
//! size (the generated code); `sdt_core`'s `StateSpace::freqresp` holds them
//! in vectors.
//!
//! Both preparations first balance `A` by an exact diagonal similarity. The
//! block-diagonal one reduces `A` orthogonally to Hessenberg and then real
//! Schur form, and splits the Schur form into diagonal groups by a well
//! conditioned similarity (`B` and `C` transformed alike). A group of one
//! state (real pole `l`) contributes `P / (j w - l)`, a group of two states
//! (`T = [[a, b], [c, d]]`, a complex pair or two real poles) contributes
//! `(j w P + Q) / det(j w I - T)` with `P = C_g B_g` and
//! `Q = C_g [[-d, b], [c, -a]] B_g` precomputed: `4 NY NU` flops per state
//! and frequency, against `O(NX^2 NU)` for a Hessenberg solve. A larger
//! group (close or defective poles) is solved as a Hessenberg system. The
//! Hessenberg preparation stops at the Hessenberg form (one group): cheaper
//! to prepare, dearer per frequency; the choice for a few frequencies.

use super::{
    balance, block_diagonal, closed_form, hessenberg, schur, sqrt, Complex64, FixedStateSpace,
    Status,
};

/// The sizes of a prepared model and the scalars of its preparation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    nx: usize,
    nu: usize,
    ny: usize,
    /// Diagonal groups used (`groups[..count]`).
    count: usize,
    /// Closed-form groups of two states, then of one state.
    pairs: usize,
    reals: usize,
    /// Magnitude below which a pivot counts as zero (`j w` is a pole).
    tiny: f64,
}

impl Shape {
    /// A model of `nx` states, `nu` inputs and `ny` outputs, not prepared
    /// yet (no group: [`eval_many`] returns `D`).
    pub const fn new(nx: usize, nu: usize, ny: usize) -> Shape {
        Shape {
            nx,
            nu,
            ny,
            count: 0,
            pairs: 0,
            reals: 0,
            tiny: 0.0,
        }
    }

    /// Number of states.
    pub const fn nx(&self) -> usize {
        self.nx
    }

    /// Number of inputs.
    pub const fn nu(&self) -> usize {
        self.nu
    }

    /// Number of outputs.
    pub const fn ny(&self) -> usize {
        self.ny
    }
}

/// The arrays of a prepared model, row-major, with the lengths given for
/// `nx` states, `nu` inputs and `ny` outputs (longer slices are allowed;
/// the excess is not used). All but `t`, `b`, `c`, `d`, `groups`, the pair
/// and pole data and `terms` are work space.
#[derive(Debug)]
pub struct Arrays<'a> {
    /// Block-diagonal (or Hessenberg) state matrix, `nx x nx`.
    pub t: &'a mut [f64],
    /// Transformed input matrix, `nx x nu`.
    pub b: &'a mut [f64],
    /// Transformed output matrix, `ny x nx`.
    pub c: &'a mut [f64],
    /// Feedthrough, `ny x nu`.
    pub d: &'a mut [f64],
    /// Diagonal groups `(first state, size)`, `nx`.
    pub groups: &'a mut [(usize, usize)],
    /// Closed-form groups of two states: `det(T_g)`, `trace(T_g)` and the
    /// sum of the magnitudes of `T_g` (for the pole test), `nx` each.
    pub pair_det: &'a mut [f64],
    /// See `pair_det`.
    pub pair_trace: &'a mut [f64],
    /// See `pair_det`.
    pub pair_size: &'a mut [f64],
    /// Closed-form groups of one state: the pole (rad/s), `nx`.
    pub real_pole: &'a mut [f64],
    /// The real `ny x nu` matrices of the closed forms, `nx` of them: `P`
    /// of the pairs, then `Q` of the pairs, then `P` of the real poles.
    pub terms: &'a mut [f64],
    /// Upper-triangular factor of `j w I - T_g` (real and imaginary
    /// parts), `nx x nx` each.
    pub ur: &'a mut [f64],
    /// See `ur`.
    pub ui: &'a mut [f64],
    /// Solution of a group solve, `nx x nu` each.
    pub xr: &'a mut [f64],
    /// See `xr`.
    pub xi: &'a mut [f64],
    /// The current row of a group solve, `nx` each.
    pub vr: &'a mut [f64],
    /// See `vr`.
    pub vi: &'a mut [f64],
    /// The current right-hand side of a group solve, `nu` each.
    pub wr: &'a mut [f64],
    /// See `wr`.
    pub wi: &'a mut [f64],
    /// Coefficients of the closed forms at two frequencies, `4 nx`.
    pub coef: &'a mut [f64],
}

/// Reduces the model `(a, b, c, d)` (row-major, sizes of `shape`) into
/// `arrays`: balancing and Hessenberg form (about `10 NX^3 / 3` flops),
/// then, if `block_diagonal`, real Schur form and block diagonalisation
/// (about `25 NX^3` flops in all).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn prepare(
    shape: &mut Shape,
    arrays: &mut Arrays<'_>,
    a: &[f64],
    b: &[f64],
    c: &[f64],
    d: &[f64],
    block_diagonal: bool,
) {
    let (nx, nu, ny) = (shape.nx, shape.nu, shape.ny);
    let ar = arrays;
    ar.t[..nx * nx].copy_from_slice(&a[..nx * nx]);
    ar.b[..nx * nu].copy_from_slice(&b[..nx * nu]);
    ar.c[..ny * nx].copy_from_slice(&c[..ny * nx]);
    ar.d[..ny * nu].copy_from_slice(&d[..ny * nu]);
    balance::balance(ar.t, ar.b, ar.c, nx, nu, ny, ar.vr);
    hessenberg::reduce(ar.t, ar.b, ar.c, nx, nu, ny, ar.ur, ar.wr);
    shape.count = if nx > 0 {
        ar.groups[0] = (0, nx);
        1
    } else {
        0
    };
    shape.pairs = 0;
    shape.reals = 0;
    shape.tiny = tiny(&ar.t[..nx * nx]);
    if block_diagonal && nx > 0 && schur::reduce(ar.t, ar.b, ar.c, nx, nu, ny) {
        ar.ur[..nx * nx].fill(0.0);
        shape.count = block_diagonal::split(ar.t, ar.b, ar.c, nx, nu, ny, ar.ur, ar.groups);
        shape.tiny = tiny(&ar.t[..nx * nx]);
        prepare_closed_forms(shape, ar);
    } else if nx <= 2 {
        // With one or two states the single group is a closed form.
        prepare_closed_forms(shape, ar);
    }
}

/// Number of diagonal groups and the size of the largest (`(0, 0)` for
/// a static model): how far the state matrix was split.
pub fn groups(shape: &Shape, groups: &[(usize, usize)]) -> (usize, usize) {
    let largest = groups[..shape.count].iter().map(|g| g.1).max();
    (shape.count, largest.unwrap_or(0))
}

/// The data and matrices of the closed-form groups (one or two states).
fn prepare_closed_forms(shape: &mut Shape, ar: &mut Arrays<'_>) {
    let (nx, nu, ny) = (shape.nx, shape.nu, shape.ny);
    let m = ny * nu;
    let groups = &ar.groups[..shape.count];
    let pairs = groups.iter().filter(|g| g.1 == 2).count();
    let (t, b, c) = (&*ar.t, &*ar.b, &*ar.c);
    let (mut pair, mut real) = (0, 0);
    for &(s, size) in groups {
        if size == 1 {
            ar.real_pole[real] = t[s * nx + s];
            let p = &mut ar.terms[(2 * pairs + real) * m..(2 * pairs + real + 1) * m];
            for r in 0..ny {
                for u in 0..nu {
                    p[r * nu + u] = c[r * nx + s] * b[s * nu + u];
                }
            }
            real += 1;
        } else if size == 2 {
            let (ta, tb) = (t[s * nx + s], t[s * nx + s + 1]);
            let (tc, td) = (t[(s + 1) * nx + s], t[(s + 1) * nx + s + 1]);
            ar.pair_det[pair] = ta * td - tb * tc;
            ar.pair_trace[pair] = ta + td;
            ar.pair_size[pair] = ta.abs() + tb.abs() + tc.abs() + td.abs();
            for r in 0..ny {
                // C_g [[-d, b], [c, -a]]
                let (c0, c1) = (c[r * nx + s], c[r * nx + s + 1]);
                let (m0, m1) = (-td * c0 + tc * c1, tb * c0 - ta * c1);
                for u in 0..nu {
                    let (b0, b1) = (b[s * nu + u], b[(s + 1) * nu + u]);
                    ar.terms[pair * m + r * nu + u] = c0 * b0 + c1 * b1;
                    ar.terms[(pairs + pair) * m + r * nu + u] = m0 * b0 + m1 * b1;
                }
            }
            pair += 1;
        }
    }
    shape.pairs = pairs;
    shape.reals = real;
}

/// `G(j w_k)` into `out[k * ny * nu..(k + 1) * ny * nu]` (row-major
/// `ny x nu`) for every `k < w.len()`, `w` in rad/s: [`Status::OK`];
/// [`Status::SINGULAR`] if some `j w_k` is numerically a pole (or the model
/// is not finite); [`Status::NOT_FINITE`] if an entry of the response is not
/// finite; [`Status::BAD_ARGUMENT`] (nothing computed) if a frequency is not
/// finite or `out` is shorter than `w.len() ny nu`. Frequencies are taken
/// two at a time, so that the terms of the closed-form groups are read once
/// for both.
#[inline]
pub fn eval_many(shape: &Shape, ar: &mut Arrays<'_>, w: &[f64], out: &mut [Complex64]) -> Status {
    let (nx, nu, ny) = (shape.nx, shape.nu, shape.ny);
    let m = ny * nu;
    if out.len() < w.len() * m || w.iter().any(|x| !x.is_finite()) {
        return Status::BAD_ARGUMENT;
    }
    let mut status = Status::OK;
    let n = w.len();
    let terms = 2 * shape.pairs + shape.reals;
    // Groups of more than two states (close or defective poles), if any.
    let solved = ar.groups[..shape.count].iter().any(|g| g.1 > 2);
    let mut k = 0;
    while k < n {
        let pair = (n - k).min(2);
        for f in 0..pair {
            status |= coefficients(shape, ar, w[k + f], f);
        }
        let g = &mut out[k * m..(k + pair) * m];
        if terms > 0 {
            closed_form::sum(ar.terms, terms, ar.d, ny, nu, ar.coef, nx, pair, g);
        } else {
            for gf in g.chunks_exact_mut(m.max(1)) {
                for (x, &dx) in gf.iter_mut().zip(&ar.d[..m]) {
                    *x = Complex64::new(dx, 0.0);
                }
            }
        }
        if solved {
            for f in 0..pair {
                status |= add_solved_groups(shape, ar, w[k + f], &mut g[f * m..(f + 1) * m]);
            }
        }
        k += pair;
    }
    let mut finite = true;
    for z in &out[..n * m] {
        finite &= z.re.is_finite() & z.im.is_finite();
    }
    if finite {
        status
    } else {
        status | Status::NOT_FINITE
    }
}

/// The complex coefficients of the closed forms at `w` into frequency slot
/// `f` of `coef`, in the order of `terms`: `j w / det` and `1 / det`
/// (`det = det(j w I - T_g)`) of the pairs, `1 / (j w - l)` of the real
/// poles. Plain loops over contiguous arrays, so that they vectorise.
#[inline]
fn coefficients(shape: &Shape, ar: &mut Arrays<'_>, w: f64, f: usize) -> Status {
    let (nx, np, nr) = (shape.nx, shape.pairs, shape.reals);
    let tiny2 = shape.tiny * shape.tiny;
    let w2 = w * w;
    let mut poles = 0usize;
    let (cr, ci) = ar.coef[2 * f * nx..(2 * f + 2) * nx].split_at_mut(nx);
    let (alpha_r, rest_r) = cr.split_at_mut(np);
    let (alpha_i, rest_i) = ci.split_at_mut(np);
    // Every slice of the pair loop has length np: no bounds checks, so
    // that it vectorises.
    let (pair_det, pair_trace) = (&ar.pair_det[..np], &ar.pair_trace[..np]);
    let (pair_size, rest_r_pairs) = (&ar.pair_size[..np], &mut rest_r[..np]);
    let rest_i_pairs = &mut rest_i[..np];
    for g in 0..np {
        let (dr, di) = (pair_det[g] - w2, -pair_trace[g] * w);
        let m2 = dr * dr + di * di;
        let size = pair_size[g] + 2.0 * w.abs();
        // Also counts a NaN (a model that is not finite).
        poles += is_pole(m2, tiny2 * size * size) as usize;
        let inv = 1.0 / m2;
        let (br, bi) = (dr * inv, -di * inv);
        alpha_r[g] = -w * bi;
        alpha_i[g] = w * br;
        rest_r_pairs[g] = br;
        rest_i_pairs[g] = bi;
    }
    for g in 0..nr {
        let l = ar.real_pole[g];
        let den = l * l + w2;
        poles += is_pole(den, tiny2) as usize;
        let inv = 1.0 / den;
        rest_r[np + g] = -l * inv;
        rest_i[np + g] = -w * inv;
    }
    if poles == 0 {
        Status::OK
    } else {
        Status::SINGULAR
    }
}

/// Adds `C_g (j w I - T_g)^-1 B_g` of the groups larger than two to `out`
/// (`ny x nu`).
fn add_solved_groups(shape: &Shape, ar: &mut Arrays<'_>, w: f64, out: &mut [Complex64]) -> Status {
    let (nx, nu, ny) = (shape.nx, shape.nu, shape.ny);
    let mut status = Status::OK;
    for g in 0..shape.count {
        let (s, size) = ar.groups[g];
        if size > 2 {
            status |= solve_group(shape, ar, s, s + size, w);
            for r in 0..ny {
                for k in s..s + size {
                    let ck = ar.c[r * nx + k];
                    for u in 0..nu {
                        out[r * nu + u] +=
                            Complex64::new(ck * ar.xr[k * nu + u], ck * ar.xi[k * nu + u]);
                    }
                }
            }
        }
    }
    status
}

/// `(j w I - T_g) X = B_g` for the Hessenberg group of states `s0..e`
/// into `xr`, `xi`: the subdiagonal is eliminated with pivoting between
/// adjacent rows, then one back substitution (`O(size^2 NU)`).
fn solve_group(shape: &Shape, ar: &mut Arrays<'_>, s0: usize, e: usize, w: f64) -> Status {
    let (n, nu) = (shape.nx, shape.nu);
    let mut status = Status::OK;
    let (h, bm) = (&*ar.t, &*ar.b);
    let (ur, ui, xr, xi) = (&mut *ar.ur, &mut *ar.ui, &mut *ar.xr, &mut *ar.xi);
    // The current (eliminated) row, starting as row s0 of j w I - T.
    let (cr, ci) = (&mut ar.vr[..n], &mut ar.vi[..n]);
    let (br, bi) = (&mut ar.wr[..nu], &mut ar.wi[..nu]);
    cr.fill(0.0);
    ci.fill(0.0);
    bi.fill(0.0);
    for j in s0..e {
        cr[j] = -h[s0 * n + j];
    }
    ci[s0] = w;
    br.copy_from_slice(&bm[s0 * nu..(s0 + 1) * nu]);
    for k in s0..e - 1 {
        // Row k + 1 of j w I - T: real but for j w on the diagonal; its
        // entry in column k is `sub`.
        let sub = -h[(k + 1) * n + k];
        let piv2 = cr[k] * cr[k] + ci[k] * ci[k];
        if sub * sub > piv2 {
            // Pivot on row k + 1 (real in column k); the current row is
            // eliminated with l = cur[k] / sub and stays current.
            let (lr, li) = (cr[k] / sub, ci[k] / sub);
            for j in k..e {
                ur[k * n + j] = -h[(k + 1) * n + j];
                ui[k * n + j] = 0.0;
            }
            ui[k * n + k + 1] = w;
            for j in k + 1..e {
                let (pr, pi) = (ur[k * n + j], ui[k * n + j]);
                cr[j] -= lr * pr - li * pi;
                ci[j] -= lr * pi + li * pr;
            }
            xr[k * nu..(k + 1) * nu].copy_from_slice(&bm[(k + 1) * nu..(k + 2) * nu]);
            xi[k * nu..(k + 1) * nu].fill(0.0);
            for u in 0..nu {
                let pr = xr[k * nu + u];
                br[u] -= lr * pr;
                bi[u] -= li * pr;
            }
        } else {
            // Pivot on the current row; row k + 1 becomes current with
            // l = sub / cur[k].
            let (lr, li) = {
                let inv = 1.0 / piv2;
                (sub * cr[k] * inv, -sub * ci[k] * inv)
            };
            ur[k * n + k..k * n + e].copy_from_slice(&cr[k..e]);
            ui[k * n + k..k * n + e].copy_from_slice(&ci[k..e]);
            xr[k * nu..(k + 1) * nu].copy_from_slice(br);
            xi[k * nu..(k + 1) * nu].copy_from_slice(bi);
            for j in k + 1..e {
                let (pr, pi) = (cr[j], ci[j]);
                cr[j] = -h[(k + 1) * n + j] - (lr * pr - li * pi);
                ci[j] = -(lr * pi + li * pr);
            }
            ci[k + 1] += w;
            for u in 0..nu {
                let (pr, pi) = (br[u], bi[u]);
                br[u] = bm[(k + 1) * nu + u] - (lr * pr - li * pi);
                bi[u] = -(lr * pi + li * pr);
            }
        }
    }
    ur[(e - 1) * n + e - 1] = cr[e - 1];
    ui[(e - 1) * n + e - 1] = ci[e - 1];
    xr[(e - 1) * nu..e * nu].copy_from_slice(br);
    xi[(e - 1) * nu..e * nu].copy_from_slice(bi);
    // Back substitution; the row being solved is accumulated in `br`, `bi`.
    for i in (s0..e).rev() {
        br.copy_from_slice(&xr[i * nu..(i + 1) * nu]);
        bi.copy_from_slice(&xi[i * nu..(i + 1) * nu]);
        for j in i + 1..e {
            let (a, b) = (ur[i * n + j], ui[i * n + j]);
            for u in 0..nu {
                br[u] -= a * xr[j * nu + u] - b * xi[j * nu + u];
                bi[u] -= a * xi[j * nu + u] + b * xr[j * nu + u];
            }
        }
        let (pr, pi) = (ur[i * n + i], ui[i * n + i]);
        let m2 = pr * pr + pi * pi;
        if is_pole(sqrt(m2), shape.tiny) {
            status = Status::SINGULAR;
        }
        let (qr, qi) = (pr / m2, -pi / m2);
        for u in 0..nu {
            let (a, b) = (br[u], bi[u]);
            xr[i * nu + u] = a * qr - b * qi;
            xi[i * nu + u] = a * qi + b * qr;
        }
    }
    status
}

/// A pivot of magnitude `magnitude` counts as zero (or is NaN: the model
/// is not finite).
fn is_pole(magnitude: f64, limit: f64) -> bool {
    magnitude.is_nan() || magnitude <= limit
}

/// `eps max |t_ij|`: the pivot magnitude that counts as zero.
fn tiny(t: &[f64]) -> f64 {
    let mut scale = f64::MIN_POSITIVE;
    for x in t {
        scale = scale.max(x.abs());
    }
    scale * f64::EPSILON
}

/// A model of fixed size prepared for repeated frequency evaluation (the
/// arrays of [`prepare`] and [`eval_many`] in fixed-size storage):
/// [`PreparedResponse::new`] prepares the block-diagonal form,
/// [`PreparedResponse::hessenberg`] the Hessenberg form (see the module).
/// Named for what it is, a prepared evaluator, against the frequency
/// response data of `sdt_core` (`FrequencyResponse`).
#[derive(Debug, Clone)]
pub struct PreparedResponse<const NX: usize, const NU: usize, const NY: usize> {
    shape: Shape,
    t: [[f64; NX]; NX],
    b: [[f64; NU]; NX],
    c: [[f64; NX]; NY],
    d: [[f64; NU]; NY],
    groups: [(usize, usize); NX],
    pair_det: [f64; NX],
    pair_trace: [f64; NX],
    pair_size: [f64; NX],
    real_pole: [f64; NX],
    terms: [[[f64; NU]; NY]; NX],
    ur: [[f64; NX]; NX],
    ui: [[f64; NX]; NX],
    xr: [[f64; NU]; NX],
    xi: [[f64; NU]; NX],
    vr: [f64; NX],
    vi: [f64; NX],
    wr: [f64; NU],
    wi: [f64; NU],
    coef: [[f64; NX]; 4],
}

impl<const NX: usize, const NU: usize, const NY: usize> PreparedResponse<NX, NU, NY> {
    /// Reduces `ss` to block-diagonal form (about `25 NX^3` flops).
    pub fn new(ss: &FixedStateSpace<NX, NU, NY>) -> Self {
        Self::prepared(ss, true)
    }

    /// Reduces `ss` to Hessenberg form only (about `10 NX^3 / 3` flops).
    pub fn hessenberg(ss: &FixedStateSpace<NX, NU, NY>) -> Self {
        Self::prepared(ss, false)
    }

    #[inline]
    fn prepared(ss: &FixedStateSpace<NX, NU, NY>, block_diagonal: bool) -> Self {
        let mut f = PreparedResponse {
            shape: Shape::new(NX, NU, NY),
            t: [[0.0; NX]; NX],
            b: [[0.0; NU]; NX],
            c: [[0.0; NX]; NY],
            d: [[0.0; NU]; NY],
            groups: [(0, 0); NX],
            pair_det: [0.0; NX],
            pair_trace: [0.0; NX],
            pair_size: [0.0; NX],
            real_pole: [0.0; NX],
            terms: [[[0.0; NU]; NY]; NX],
            ur: [[0.0; NX]; NX],
            ui: [[0.0; NX]; NX],
            xr: [[0.0; NU]; NX],
            xi: [[0.0; NU]; NX],
            vr: [0.0; NX],
            vi: [0.0; NX],
            wr: [0.0; NU],
            wi: [0.0; NU],
            coef: [[0.0; NX]; 4],
        };
        let mut shape = f.shape;
        prepare(
            &mut shape,
            &mut f.arrays(),
            ss.a.as_flattened(),
            ss.b.as_flattened(),
            ss.c.as_flattened(),
            ss.d.as_flattened(),
            block_diagonal,
        );
        f.shape = shape;
        f
    }

    /// The arrays as slices, for [`prepare`] and [`eval_many`].
    #[inline]
    fn arrays(&mut self) -> Arrays<'_> {
        Arrays {
            t: self.t.as_flattened_mut(),
            b: self.b.as_flattened_mut(),
            c: self.c.as_flattened_mut(),
            d: self.d.as_flattened_mut(),
            groups: &mut self.groups,
            pair_det: &mut self.pair_det,
            pair_trace: &mut self.pair_trace,
            pair_size: &mut self.pair_size,
            real_pole: &mut self.real_pole,
            terms: self.terms.as_flattened_mut().as_flattened_mut(),
            ur: self.ur.as_flattened_mut(),
            ui: self.ui.as_flattened_mut(),
            xr: self.xr.as_flattened_mut(),
            xi: self.xi.as_flattened_mut(),
            vr: &mut self.vr,
            vi: &mut self.vi,
            wr: &mut self.wr,
            wi: &mut self.wi,
            coef: self.coef.as_flattened_mut(),
        }
    }

    /// Number of diagonal groups and the size of the largest (`(0, 0)` for
    /// a static model): how far the state matrix was split.
    pub fn groups(&self) -> (usize, usize) {
        groups(&self.shape, &self.groups)
    }

    /// `G(j w)` into `out`: [`Status::OK`]; [`Status::SINGULAR`] if `j w` is
    /// numerically a pole (or the model is not finite); [`Status::NOT_FINITE`]
    /// if an entry of the response is not finite; [`Status::BAD_ARGUMENT`]
    /// (`out` untouched) if `w` (rad/s) is not finite.
    pub fn eval(&mut self, w: f64, out: &mut [[Complex64; NU]; NY]) -> Status {
        self.eval_many(core::slice::from_ref(&w), core::slice::from_mut(out))
    }

    /// `G(j w_k)` into `out[k]` for every `k < w.len()` (rad/s): the flags of
    /// [`PreparedResponse::eval`] over the frequencies,
    /// [`Status::BAD_ARGUMENT`] (nothing computed) if a frequency is not
    /// finite or `out` is shorter than `w`.
    pub fn eval_many(&mut self, w: &[f64], out: &mut [[[Complex64; NU]; NY]]) -> Status {
        if out.len() < w.len() {
            return Status::BAD_ARGUMENT;
        }
        let shape = self.shape;
        let out = out[..w.len()].as_flattened_mut().as_flattened_mut();
        eval_many(&shape, &mut self.arrays(), w, out)
    }
}
