//! Frequency response `G(j w) = C (j w I - A)^-1 B + D` of a fixed-size
//! model, prepared once and evaluated at many frequencies.

use super::{
    balance, block_diagonal, closed_form, hessenberg, schur, sqrt, Complex64, StateSpace, Status,
};

/// A model prepared for repeated frequency evaluation.
///
/// Both preparations first balance `A` by an exact diagonal similarity.
/// [`FreqResponse::new`] reduces `A` orthogonally to Hessenberg and then real
/// Schur form, and splits the Schur form into diagonal groups by a well
/// conditioned similarity (`B` and `C` transformed alike). A group of one
/// state (real pole `l`) contributes `P / (j w - l)`, a group of two states
/// (`T = [[a, b], [c, d]]`, a complex pair or two real poles) contributes
/// `(j w P + Q) / det(j w I - T)` with `P = C_g B_g` and
/// `Q = C_g [[-d, b], [c, -a]] B_g` precomputed: `4 NY NU` flops per state
/// and frequency, against `O(NX^2 NU)` for a Hessenberg solve. A larger
/// group (close or defective poles) is solved as a Hessenberg system.
///
/// [`FreqResponse::hessenberg`] stops at the Hessenberg form (one group):
/// cheaper to prepare, dearer per frequency; the choice for a few frequencies.
#[derive(Debug, Clone)]
pub struct FreqResponse<const NX: usize, const NU: usize, const NY: usize> {
    /// Block-diagonal (or, for one group, Hessenberg) state matrix.
    t: [[f64; NX]; NX],
    b: [[f64; NU]; NX],
    c: [[f64; NX]; NY],
    d: [[f64; NU]; NY],
    /// Diagonal groups `(first state, size)`; the first `count` are used.
    groups: [(usize, usize); NX],
    count: usize,
    /// Closed-form groups of two states: `det(T_g)`, `trace(T_g)` and the
    /// sum of the magnitudes of `T_g` (for the pole test), the first `pairs`.
    pair_det: [f64; NX],
    pair_trace: [f64; NX],
    pair_size: [f64; NX],
    pairs: usize,
    /// Closed-form groups of one state: the pole, the first `reals`.
    real_pole: [f64; NX],
    reals: usize,
    /// The real `NY x NU` matrices of the closed forms: `P` of the pairs,
    /// then `Q` of the pairs, then `P` of the real poles (`2 pairs + reals`
    /// used), each multiplied at a frequency by the complex coefficient in
    /// the same place.
    terms: [[[f64; NU]; NY]; NX],
    /// Magnitude below which a pivot counts as zero (`j w` is a pole).
    tiny: f64,
    // Work arrays of a group solve: upper-triangular factor of `j w I - T`
    // (real and imaginary parts) and the solution, one row per state.
    ur: [[f64; NX]; NX],
    ui: [[f64; NX]; NX],
    xr: [[f64; NU]; NX],
    xi: [[f64; NU]; NX],
}

impl<const NX: usize, const NU: usize, const NY: usize> FreqResponse<NX, NU, NY> {
    /// Reduces `ss` to block-diagonal form (about `25 NX^3` flops).
    pub fn new(ss: &StateSpace<NX, NU, NY>) -> Self {
        let mut f = Self::hessenberg(ss);
        if NX > 0 && schur::reduce(&mut f.t, &mut f.b, &mut f.c) {
            let mut work = [[0.0; NX]; NX];
            f.count = block_diagonal::split(&mut f.t, &mut f.b, &mut f.c, &mut work, &mut f.groups);
            f.tiny = tiny(&f.t);
            f.prepare_closed_forms();
        }
        f
    }

    /// Reduces `ss` to Hessenberg form only (about `10 NX^3 / 3` flops).
    pub fn hessenberg(ss: &StateSpace<NX, NU, NY>) -> Self {
        let mut t = ss.a;
        let mut b = ss.b;
        let mut c = ss.c;
        balance::balance(&mut t, &mut b, &mut c);
        hessenberg::reduce(&mut t, &mut b, &mut c);
        let mut groups = [(0, 0); NX];
        let count = if NX > 0 {
            groups[0] = (0, NX);
            1
        } else {
            0
        };
        let mut f = FreqResponse {
            tiny: tiny(&t),
            t,
            b,
            c,
            d: ss.d,
            groups,
            count,
            pair_det: [0.0; NX],
            pair_trace: [0.0; NX],
            pair_size: [0.0; NX],
            pairs: 0,
            real_pole: [0.0; NX],
            reals: 0,
            terms: [[[0.0; NU]; NY]; NX],
            ur: [[0.0; NX]; NX],
            ui: [[0.0; NX]; NX],
            xr: [[0.0; NU]; NX],
            xi: [[0.0; NU]; NX],
        };
        // With one or two states the single group is a closed form.
        if NX <= 2 {
            f.prepare_closed_forms();
        }
        f
    }

    /// Number of diagonal groups and the size of the largest (`(0, 0)` for
    /// a static model): how far the state matrix was split.
    pub fn groups(&self) -> (usize, usize) {
        let largest = self.groups[..self.count].iter().map(|g| g.1).max();
        (self.count, largest.unwrap_or(0))
    }

    /// The data and matrices of the closed-form groups (one or two states).
    fn prepare_closed_forms(&mut self) {
        let pairs = self.groups[..self.count]
            .iter()
            .filter(|g| g.1 == 2)
            .count();
        let (t, b, c) = (&self.t, &self.b, &self.c);
        let (mut pair, mut real) = (0, 0);
        for &(s, size) in &self.groups[..self.count] {
            if size == 1 {
                self.real_pole[real] = t[s][s];
                let p = &mut self.terms[2 * pairs + real];
                for r in 0..NY {
                    for u in 0..NU {
                        p[r][u] = c[r][s] * b[s][u];
                    }
                }
                real += 1;
            } else if size == 2 {
                let (ta, tb, tc, td) = (t[s][s], t[s][s + 1], t[s + 1][s], t[s + 1][s + 1]);
                self.pair_det[pair] = ta * td - tb * tc;
                self.pair_trace[pair] = ta + td;
                self.pair_size[pair] = ta.abs() + tb.abs() + tc.abs() + td.abs();
                for r in 0..NY {
                    // C_g [[-d, b], [c, -a]]
                    let (c0, c1) = (c[r][s], c[r][s + 1]);
                    let (m0, m1) = (-td * c0 + tc * c1, tb * c0 - ta * c1);
                    for u in 0..NU {
                        self.terms[pair][r][u] = c0 * b[s][u] + c1 * b[s + 1][u];
                        self.terms[pairs + pair][r][u] = m0 * b[s][u] + m1 * b[s + 1][u];
                    }
                }
                pair += 1;
            }
        }
        self.pairs = pairs;
        self.reals = real;
    }

    /// `G(j w)` into `out`: [`Status::OK`]; [`Status::SINGULAR`] if `j w` is
    /// numerically a pole (or the model is not finite); [`Status::NOT_FINITE`]
    /// if an entry of the response is not finite; [`Status::BAD_ARGUMENT`]
    /// (`out` untouched) if `w` is not finite.
    pub fn eval(&mut self, w: f64, out: &mut [[Complex64; NU]; NY]) -> Status {
        self.eval_many(core::slice::from_ref(&w), core::slice::from_mut(out))
    }

    /// `G(j w_k)` into `out[k]` for every `k < w.len()`: the flags of
    /// [`FreqResponse::eval`] over the frequencies, [`Status::BAD_ARGUMENT`]
    /// (nothing computed) if a frequency is not finite or `out` is shorter
    /// than `w`. Frequencies are taken two at a time, so that the terms of
    /// the closed-form groups are read once for both.
    pub fn eval_many(&mut self, w: &[f64], out: &mut [[[Complex64; NU]; NY]]) -> Status {
        if out.len() < w.len() || w.iter().any(|x| !x.is_finite()) {
            return Status::BAD_ARGUMENT;
        }
        let mut status = Status::OK;
        let n = w.len();
        let terms = 2 * self.pairs + self.reals;
        let mut k = 0;
        while k < n {
            let pair = (n - k).min(2);
            let mut coef = [[[0.0f64; NX]; 2]; 2];
            for f in 0..pair {
                status |= self.coefficients(w[k + f], &mut coef[f]);
            }
            if terms > 0 {
                closed_form::sum(
                    &self.terms,
                    terms,
                    &self.d,
                    &coef,
                    pair,
                    &mut out[k..k + pair],
                );
            } else {
                for g in &mut out[k..k + pair] {
                    for (gr, dr) in g.iter_mut().zip(&self.d) {
                        for (x, &dx) in gr.iter_mut().zip(dr) {
                            *x = Complex64::new(dx, 0.0);
                        }
                    }
                }
            }
            for f in 0..pair {
                status |= self.add_solved_groups(w[k + f], &mut out[k + f]);
            }
            k += pair;
        }
        let mut finite = true;
        for z in out[..n].iter().flat_map(|g| g.as_flattened()) {
            finite &= z.re.is_finite() & z.im.is_finite();
        }
        if finite {
            status
        } else {
            status | Status::NOT_FINITE
        }
    }

    /// The complex coefficients of the closed forms at `w`, in the order
    /// of `terms`: `j w / det` and `1 / det` (`det = det(j w I - T_g)`) of
    /// the pairs, `1 / (j w - l)` of the real poles. Plain loops over
    /// contiguous arrays, so that they vectorise.
    fn coefficients(&self, w: f64, coef: &mut [[f64; NX]; 2]) -> Status {
        let (np, nr) = (self.pairs, self.reals);
        let tiny2 = self.tiny * self.tiny;
        let w2 = w * w;
        let mut poles = 0usize;
        let [cr, ci] = coef;
        let (alpha_r, rest_r) = cr.split_at_mut(np);
        let (alpha_i, rest_i) = ci.split_at_mut(np);
        for g in 0..np {
            let (dr, di) = (self.pair_det[g] - w2, -self.pair_trace[g] * w);
            let m2 = dr * dr + di * di;
            let size = self.pair_size[g] + 2.0 * w.abs();
            // Also counts a NaN (a model that is not finite).
            poles += is_pole(m2, tiny2 * size * size) as usize;
            let inv = 1.0 / m2;
            let (br, bi) = (dr * inv, -di * inv);
            alpha_r[g] = -w * bi;
            alpha_i[g] = w * br;
            rest_r[g] = br;
            rest_i[g] = bi;
        }
        for g in 0..nr {
            let l = self.real_pole[g];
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

    /// Adds `C_g (j w I - T_g)^-1 B_g` of the groups larger than two.
    fn add_solved_groups(&mut self, w: f64, out: &mut [[Complex64; NU]; NY]) -> Status {
        let mut status = Status::OK;
        for g in 0..self.count {
            let (s, size) = self.groups[g];
            if size > 2 {
                status |= self.solve_group(s, s + size, w);
                for r in 0..NY {
                    for k in s..s + size {
                        let ck = self.c[r][k];
                        for u in 0..NU {
                            out[r][u] += Complex64::new(ck * self.xr[k][u], ck * self.xi[k][u]);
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
    fn solve_group(&mut self, s0: usize, e: usize, w: f64) -> Status {
        let mut status = Status::OK;
        let h = &self.t;
        let (ur, ui, xr, xi) = (&mut self.ur, &mut self.ui, &mut self.xr, &mut self.xi);
        // The current (eliminated) row, starting as row s0 of j w I - T.
        let mut cr = [0.0f64; NX];
        let mut ci = [0.0f64; NX];
        let mut bi = [0.0f64; NU];
        for j in s0..e {
            cr[j] = -h[s0][j];
        }
        ci[s0] = w;
        let mut br = self.b[s0];
        for k in s0..e - 1 {
            // Row k + 1 of j w I - T: real but for j w on the diagonal; its
            // entry in column k is `sub`.
            let sub = -h[k + 1][k];
            let piv2 = cr[k] * cr[k] + ci[k] * ci[k];
            if sub * sub > piv2 {
                // Pivot on row k + 1 (real in column k); the current row is
                // eliminated with l = cur[k] / sub and stays current.
                let (lr, li) = (cr[k] / sub, ci[k] / sub);
                for j in k..e {
                    ur[k][j] = -h[k + 1][j];
                    ui[k][j] = 0.0;
                }
                ui[k][k + 1] = w;
                for j in k + 1..e {
                    let (pr, pi) = (ur[k][j], ui[k][j]);
                    cr[j] -= lr * pr - li * pi;
                    ci[j] -= lr * pi + li * pr;
                }
                xr[k] = self.b[k + 1];
                xi[k] = [0.0; NU];
                for u in 0..NU {
                    let pr = xr[k][u];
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
                ur[k][k..e].copy_from_slice(&cr[k..e]);
                ui[k][k..e].copy_from_slice(&ci[k..e]);
                xr[k] = br;
                xi[k] = bi;
                for j in k + 1..e {
                    let (pr, pi) = (cr[j], ci[j]);
                    cr[j] = -h[k + 1][j] - (lr * pr - li * pi);
                    ci[j] = -(lr * pi + li * pr);
                }
                ci[k + 1] += w;
                for u in 0..NU {
                    let (pr, pi) = (br[u], bi[u]);
                    br[u] = self.b[k + 1][u] - (lr * pr - li * pi);
                    bi[u] = -(lr * pi + li * pr);
                }
            }
        }
        ur[e - 1][e - 1] = cr[e - 1];
        ui[e - 1][e - 1] = ci[e - 1];
        xr[e - 1] = br;
        xi[e - 1] = bi;
        // Back substitution.
        for i in (s0..e).rev() {
            let mut sr = xr[i];
            let mut si = xi[i];
            for j in i + 1..e {
                let (a, b) = (ur[i][j], ui[i][j]);
                for u in 0..NU {
                    sr[u] -= a * xr[j][u] - b * xi[j][u];
                    si[u] -= a * xi[j][u] + b * xr[j][u];
                }
            }
            let (pr, pi) = (ur[i][i], ui[i][i]);
            let m2 = pr * pr + pi * pi;
            if is_pole(sqrt(m2), self.tiny) {
                status = Status::SINGULAR;
            }
            let (qr, qi) = (pr / m2, -pi / m2);
            for u in 0..NU {
                let (a, b) = (sr[u], si[u]);
                xr[i][u] = a * qr - b * qi;
                xi[i][u] = a * qi + b * qr;
            }
        }
        status
    }
}

/// A pivot of magnitude `magnitude` counts as zero (or is NaN: the model
/// is not finite).
fn is_pole(magnitude: f64, limit: f64) -> bool {
    magnitude.is_nan() || magnitude <= limit
}

/// `eps max |t_ij|`: the pivot magnitude that counts as zero.
fn tiny<const NX: usize>(t: &[[f64; NX]; NX]) -> f64 {
    let mut scale = f64::MIN_POSITIVE;
    for row in t {
        for x in row {
            scale = scale.max(x.abs());
        }
    }
    scale * f64::EPSILON
}
