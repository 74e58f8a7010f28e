//! Small dense linear-algebra helpers shared by the kernel (nalgebra for the
//! direct factorisations, faer for the iterative ones).
//!
//! Each decomposition is written here once, and every caller in the crate
//! uses it:
//!
//! | decomposition | function | kernel |
//! | --- | --- | --- |
//! | singular values, SVD | [`singular_values`], [`complex_singular_values`], [`svd`], [`left_svd`] | faer |
//! | eigenvalues of a general matrix | [`eigenvalues`] | faer |
//! | symmetric eigenvalues and vectors | [`symmetric_eigenvalues`], [`symmetric_eigen`], [`symmetric_definite_eigen`] | faer |
//! | real Schur form (Lyapunov, Sylvester) | `real_schur` | nalgebra `Schur::try_new` |
//!
//! The iterative kernels (SVD, symmetric and general eigenvalues) are
//! faer's, whose QR-type iterations stop after a bound of the order of
//! `30 n^2` sweeps (LAPACK's) and report a failure instead of looping
//! (nalgebra's `SVD::new`, `SymmetricEigen::new` and `Schur::new` have no
//! bound: they spin forever on some badly scaled matrices). faer 0.22 has
//! no public real Schur form (only its multishift QR internals), so the
//! Schur form is nalgebra's bounded `Schur::try_new`. Non-finite input
//! is refused before the iteration, non-finite output after it. Every
//! kernel takes `what`, which names in its error what was being computed
//! and, on non-convergence, says which iteration stopped at its bound.

use std::ops::Range;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::{Error, Result};

/// Condition number above which a matrix that must be inverted is refused:
/// about `1 / (1e4 eps)`, i.e. at least four significant digits survive.
pub const CONDITION_LIMIT: f64 = 1e12;

/// 2-norm condition number `sigma_max / sigma_min` (infinite when singular,
/// 1 for an empty matrix). `what` names the matrix in errors; errors as
/// [`singular_values`].
pub fn condition_number(m: &DMatrix<f64>, what: &str) -> Result<f64> {
    let sv = singular_values(m, what)?;
    Ok(match (sv.first(), sv.last()) {
        (Some(&max), Some(&min)) if min > 0.0 => max / min,
        (Some(_), Some(_)) => f64::INFINITY,
        _ => 1.0,
    })
}

/// Inverse of a square matrix if its 1-norm condition number
/// `|M|_1 |M^-1|_1` is below [`CONDITION_LIMIT`]; otherwise `Err(cond)`
/// (infinite when LU finds it singular).
pub fn checked_inverse(m: &DMatrix<f64>) -> std::result::Result<DMatrix<f64>, f64> {
    if m.is_empty() {
        return Ok(m.clone());
    }
    let inv = m.clone().lu().try_inverse().ok_or(f64::INFINITY)?;
    let cond = norm1(m) * norm1(&inv);
    if cond.is_finite() && cond <= CONDITION_LIMIT {
        Ok(inv)
    } else {
        Err(if cond.is_nan() { f64::INFINITY } else { cond })
    }
}

/// 1-norm (largest absolute column sum).
pub fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// A full singular value decomposition `m = U diag(s) V^T`.
#[derive(Debug, Clone)]
pub struct Svd {
    /// Left singular vectors, `rows x rows`, orthogonal.
    pub u: DMatrix<f64>,
    /// Singular values, descending, `min(rows, cols)` of them.
    pub singular_values: Vec<f64>,
    /// Right singular vectors, `cols x cols`, orthogonal.
    pub v: DMatrix<f64>,
}

/// The error of an iteration that stopped at its bound.
fn no_convergence(what: &str, algorithm: &str, m: &Described) -> Error {
    Error::NoConvergence {
        context: what.into(),
        algorithm: algorithm.into(),
        detail: format!("on {m}"),
    }
}

/// The size and scale of a kernel's input, for its error messages.
struct Described {
    rows: usize,
    cols: usize,
    largest: f64,
}

impl Described {
    fn of<T: Entry>(m: &DMatrix<T>) -> Self {
        Described {
            rows: m.nrows(),
            cols: m.ncols(),
            largest: largest(m),
        }
    }
}

/// An entry type of the kernels' matrices: `f64` or `Complex64`.
trait Entry:
    nalgebra::Scalar + Copy + std::fmt::Display + faer::traits::ComplexField<Real = f64>
{
    /// Neither part NaN nor infinite.
    fn finite(&self) -> bool;
    /// The larger of `|re|` and `|im|`.
    fn magnitude(&self) -> f64;
    /// Divided by a real number.
    fn over(self, s: f64) -> Self;
}

impl Entry for f64 {
    fn finite(&self) -> bool {
        self.is_finite()
    }
    fn magnitude(&self) -> f64 {
        self.abs()
    }
    fn over(self, s: f64) -> Self {
        self / s
    }
}

impl Entry for Complex64 {
    fn finite(&self) -> bool {
        self.is_finite()
    }
    fn magnitude(&self) -> f64 {
        self.re.abs().max(self.im.abs())
    }
    fn over(self, s: f64) -> Self {
        self / s
    }
}

/// The largest entry magnitude of `m` (0 if empty).
fn largest<T: Entry>(m: &DMatrix<T>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.magnitude()))
}

impl std::fmt::Display for Described {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {}x{} matrix (largest entry {:e})",
            self.rows, self.cols, self.largest
        )
    }
}

/// Refuses a matrix with a NaN or infinite entry, naming the first one.
fn require_finite<T: Entry>(m: &DMatrix<T>, what: &str) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = &m[(i, j)];
            if !value.finite() {
                return Err(Error::numerical(
                    what,
                    format!(
                        "the {}x{} matrix has a non-finite entry ({value}) at [{i}][{j}]",
                        m.nrows(),
                        m.ncols()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Refuses results of a kernel that overflowed (finite input whose
/// intermediate quantities left the range of `f64`).
fn require_finite_result<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &str,
    algorithm: &str,
    m: &Described,
) -> Result<()> {
    if values.into_iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::numerical(
            what,
            format!("the {algorithm} of {m} overflowed to a non-finite result"),
        ))
    }
}

/// `m / s` as a faer matrix, with `s` the power of two at or below the
/// largest entry (1 for a zero matrix): the iterations then run on entries
/// of order 1, where no intermediate quantity overflows or underflows (faer
/// returns wrong eigenvalues, silently, for entries near 1e308). Singular
/// values and eigenvalues scale back by `s` exactly; vectors do not change.
fn to_faer<T: Entry>(m: &DMatrix<T>) -> (faer::Mat<T>, f64) {
    let largest = largest(m);
    let s = if largest > 0.0 && largest.is_finite() {
        2f64.powi((largest.log2().floor() as i32).clamp(-1022, 1023))
    } else {
        1.0
    };
    (
        faer::Mat::<T>::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].over(s)),
        s,
    )
}

/// A faer matrix view as an nalgebra matrix.
fn from_faer(m: faer::MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Singular values of `m`, descending (`min(rows, cols)` of them; none for
/// an empty matrix). Errors if `m` is not finite or the iteration fails.
pub fn singular_values(m: &DMatrix<f64>, what: &str) -> Result<Vec<f64>> {
    singular_values_of(m, what)
}

/// Singular values of a complex matrix, descending (e.g. of a frequency
/// response `G(jw)`). Errors as [`singular_values`].
pub fn complex_singular_values(m: &DMatrix<Complex64>, what: &str) -> Result<Vec<f64>> {
    singular_values_of(m, what)
}

fn singular_values_of<T: Entry>(m: &DMatrix<T>, what: &str) -> Result<Vec<f64>> {
    if m.is_empty() {
        return Ok(Vec::new());
    }
    require_finite(m, what)?;
    let (f, scale) = to_faer(m);
    let sv: Vec<f64> = f
        .singular_values()
        .map_err(|_| no_convergence(what, "singular value iteration", &Described::of(m)))?
        .into_iter()
        .map(|x| x * scale)
        .collect();
    require_finite_result(&sv, what, "singular value decomposition", &Described::of(m))?;
    Ok(sv)
}

/// Full SVD by faer (nalgebra's SVD with vectors is wrong for some
/// matrices: nalgebra issue #1172). Errors as [`singular_values`].
pub fn svd(m: &DMatrix<f64>, what: &str) -> Result<Svd> {
    let (rows, cols) = m.shape();
    if rows == 0 || cols == 0 {
        return Ok(Svd {
            u: DMatrix::identity(rows, rows),
            singular_values: Vec::new(),
            v: DMatrix::identity(cols, cols),
        });
    }
    require_finite(m, what)?;
    let (f, scale) = to_faer(m);
    let d = f
        .svd()
        .map_err(|_| no_convergence(what, "singular value iteration", &Described::of(m)))?;
    let s = d.S().column_vector();
    let out = Svd {
        u: from_faer(d.U()),
        singular_values: (0..rows.min(cols)).map(|k| s[k] * scale).collect(),
        v: from_faer(d.V()),
    };
    require_finite_result(
        out.u.iter().chain(&out.singular_values).chain(out.v.iter()),
        what,
        "singular value decomposition",
        &Described::of(m),
    )?;
    Ok(out)
}

/// The left singular vectors (`rows x rows`, orthogonal) and the singular
/// values (descending) of `m`, without the right singular vectors: for a
/// wide matrix this costs `O(rows^2 cols)` where [`svd`] costs
/// `O(cols^3)`. Errors as [`svd`].
pub fn left_svd(m: &DMatrix<f64>, what: &str) -> Result<(DMatrix<f64>, Vec<f64>)> {
    let (rows, cols) = m.shape();
    if rows > cols || rows == 0 {
        return svd(m, what).map(|d| (d.u, d.singular_values));
    }
    require_finite(m, what)?;
    // Thin: U is rows x rows here, V only cols x rows.
    let (f, scale) = to_faer(m);
    let d = f
        .thin_svd()
        .map_err(|_| no_convergence(what, "singular value iteration", &Described::of(m)))?;
    let s = d.S().column_vector();
    let (u, s) = (
        from_faer(d.U()),
        (0..rows).map(|k| s[k] * scale).collect::<Vec<_>>(),
    );
    require_finite_result(
        u.iter().chain(&s),
        what,
        "singular value decomposition",
        &Described::of(m),
    )?;
    Ok((u, s))
}

/// Eigenvalues of a square matrix, by faer (its implicit QR converges on
/// matrices where nalgebra's Schur iteration does not, e.g. undamped
/// structural models). Errors if `m` is not square or not finite, or the
/// iteration fails.
pub fn eigenvalues(m: &DMatrix<f64>, what: &str) -> Result<Vec<Complex64>> {
    let n = m.nrows();
    if m.ncols() != n {
        return Err(Error::dimension(
            what,
            format!("eigenvalues of a {n}x{} matrix (not square)", m.ncols()),
        ));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    require_finite(m, what)?;
    let (f, scale) = to_faer(m);
    let ev = f
        .eigenvalues()
        .map_err(|_| no_convergence(what, "eigenvalue (QR) iteration", &Described::of(m)))?;
    let ev: Vec<Complex64> = ev
        .into_iter()
        .map(|z| Complex64::new(z.re * scale, z.im * scale))
        .collect();
    require_finite_result(
        ev.iter().flat_map(|z| [&z.re, &z.im]),
        what,
        "eigenvalue decomposition",
        &Described::of(m),
    )?;
    Ok(ev)
}

/// Eigenvalues (ascending) of the symmetric part `(m + m^T) / 2` of a
/// square matrix. Errors as [`eigenvalues`].
pub fn symmetric_eigenvalues(m: &DMatrix<f64>, what: &str) -> Result<Vec<f64>> {
    let (sym, scale) = symmetric_part(m, what)?;
    if sym.nrows() == 0 {
        return Ok(Vec::new());
    }
    let ev: Vec<f64> = sym
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|_| no_convergence(what, "symmetric eigenvalue iteration", &Described::of(m)))?
        .into_iter()
        .map(|x| x * scale)
        .collect();
    require_finite_result(
        &ev,
        what,
        "symmetric eigenvalue decomposition",
        &Described::of(m),
    )?;
    Ok(ev)
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (columns, in the
/// same order) of the symmetric part `(m + m^T) / 2` of a square matrix.
/// Errors as [`eigenvalues`].
pub fn symmetric_eigen(m: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let (sym, scale) = symmetric_part(m, what)?;
    if sym.nrows() == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let e = sym
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| no_convergence(what, "symmetric eigenvalue iteration", &Described::of(m)))?;
    let s = e.S().column_vector();
    let values: Vec<f64> = (0..sym.nrows()).map(|k| s[k] * scale).collect();
    let vectors = from_faer(e.U());
    require_finite_result(
        values.iter().chain(vectors.iter()),
        what,
        "symmetric eigenvalue decomposition",
        &Described::of(m),
    )?;
    Ok((values, vectors))
}

/// `(m + m^T) / 2` of a square, finite matrix, scaled as [`to_faer`] (the
/// sum formed after the scaling, so that it cannot overflow), and the scale.
fn symmetric_part(m: &DMatrix<f64>, what: &str) -> Result<(faer::Mat<f64>, f64)> {
    if m.nrows() != m.ncols() {
        return Err(Error::dimension(
            what,
            format!(
                "symmetric eigenvalues of a {}x{} matrix (not square)",
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    require_finite(m, what)?;
    let (f, scale) = to_faer(m);
    let n = m.nrows();
    Ok((
        faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (f[(i, j)] + f[(j, i)])),
        scale,
    ))
}

/// The symmetric-definite problem `K v = lambda M v` (`K` symmetric, `M`
/// symmetric positive definite, same size): eigenvalues ascending and the
/// vectors `v = L^-T w` (columns, same order), with `M = L L^T` (Cholesky)
/// and `w` the orthonormal eigenvectors of `L^-1 K L^-T` (its symmetric
/// part). The vectors are `M`-orthonormal up to rounding: a caller that
/// needs the normalisation exactly applies it. `Ok(None)` when `M` is not
/// positive definite (its Cholesky factorisation fails). Errors as
/// [`eigenvalues`], and for matrices of different sizes.
pub fn symmetric_definite_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    what: &str,
) -> Result<Option<(Vec<f64>, DMatrix<f64>)>> {
    let n = m.nrows();
    if m.ncols() != n || k.nrows() != n || k.ncols() != n {
        return Err(Error::dimension(
            what,
            format!(
                "K v = lambda M v with K {}x{} and M {}x{} (square, same size)",
                k.nrows(),
                k.ncols(),
                m.nrows(),
                m.ncols()
            ),
        ));
    }
    require_finite(k, what)?;
    require_finite(m, what)?;
    if n == 0 {
        return Ok(Some((Vec::new(), DMatrix::zeros(0, 0))));
    }
    let mf = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let Ok(llt) = mf.llt(faer::Side::Lower) else {
        return Ok(None);
    };
    let l = llt.L();
    // A = L^-1 K L^-T, formed as L^-1 (L^-1 K)^T (K symmetric).
    let mut x = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]));
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, x.as_mut(), faer::Par::Seq);
    let mut a = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, a.as_mut(), faer::Par::Seq);
    // The scaled symmetric kernel: faer's iteration is accurate on entries
    // of order one (unscaled, the lowest eigenvalue of a plate mesh whose
    // A reaches 1e10 came out 7e-6 off).
    let (values, w) = symmetric_eigen(&from_faer(a.as_ref()), what)?;
    let mut v = faer::Mat::<f64>::from_fn(n, n, |i, j| w[(i, j)]);
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        v.as_mut(),
        faer::Par::Seq,
    );
    let vectors = from_faer(v.as_ref());
    require_finite_result(
        values.iter().chain(vectors.iter()),
        what,
        "symmetric-definite eigenvalue decomposition",
        &Described::of(k),
    )?;
    Ok(Some((values, vectors)))
}

/// Real Schur form `M = q t q^T` with the diagonal block structure of `t`.
#[derive(Debug, Clone)]
pub(crate) struct RealSchur {
    /// Orthogonal Schur vectors.
    pub(crate) q: DMatrix<f64>,
    /// Quasi-upper-triangular factor; entries below the blocks are exactly 0.
    pub(crate) t: DMatrix<f64>,
    /// Diagonal blocks of `t` (1 or 2 indices each), in order.
    pub(crate) blocks: Vec<Range<usize>>,
}

/// Real Schur form of the square, finite matrix `m` (`context` names the
/// caller in errors), by nalgebra's bounded `Schur::try_new`: at most
/// `100 max(n, 10)` QR sweeps in all, unlike its `Schur::new`, which can
/// loop. faer 0.22 offers no real Schur form above its multishift QR
/// internals. Errors naming `context`: [`Error::Dimension`] for a matrix
/// that is not square; [`Error::Numerical`] for a non-finite entry, an
/// iteration that stops at its bound without converging ("the Schur
/// iteration did not converge"), a Schur form that overflowed, a 2x2 block
/// that did not deflate.
pub(crate) fn real_schur(m: &DMatrix<f64>, context: &str) -> Result<RealSchur> {
    let n = m.nrows();
    if m.ncols() != n {
        return Err(Error::dimension(
            context,
            format!(
                "the real Schur form of a {n}x{} matrix (not square)",
                m.ncols()
            ),
        ));
    }
    if let Some(bad) = m.iter().find(|x| !x.is_finite()) {
        return Err(Error::numerical(
            context,
            format!("the {n}x{n} matrix has a non-finite entry ({bad})"),
        ));
    }
    if n == 0 {
        return Ok(RealSchur {
            q: DMatrix::zeros(0, 0),
            t: DMatrix::zeros(0, 0),
            blocks: Vec::new(),
        });
    }
    let schur = nalgebra::linalg::Schur::try_new(m.clone(), f64::EPSILON, 100 * n.max(10))
        .ok_or_else(|| {
            Error::numerical(
                context,
                format!("the Schur iteration did not converge on the {n}x{n} matrix"),
            )
        })?;
    let (q, mut t) = schur.unpack();
    // Finite data whose iterates overflowed (entries near the top of the range).
    if q.iter().chain(t.iter()).any(|x| !x.is_finite()) {
        return Err(Error::numerical(
            context,
            format!(
                "the Schur form of the {n}x{n} matrix (largest entry {:e}) overflowed to \
                     non-finite values",
                m.amax()
            ),
        ));
    }
    let blocks = diagonal_blocks(&t, context)?;
    // Clear whatever lies below the block diagonal (only rounding noise).
    for (bi, rows) in blocks.iter().enumerate() {
        for block in &blocks[..bi] {
            for i in rows.clone() {
                for j in block.clone() {
                    t[(i, j)] = 0.0;
                }
            }
        }
    }
    Ok(RealSchur { q, t, blocks })
}

impl RealSchur {
    /// Eigenvalues, block by block (a 2x2 block gives a conjugate pair or,
    /// if it happens to have real eigenvalues, two real ones).
    pub(crate) fn eigenvalues(&self) -> Vec<Complex64> {
        let mut out = Vec::with_capacity(self.t.nrows());
        for block in &self.blocks {
            let k = block.start;
            if block.len() == 1 {
                out.push(Complex64::new(self.t[(k, k)], 0.0));
                continue;
            }
            let (a, b) = (self.t[(k, k)], self.t[(k, k + 1)]);
            let (c, d) = (self.t[(k + 1, k)], self.t[(k + 1, k + 1)]);
            // lambda = (a + d)/2 +- sqrt(((a - d)/2)^2 + b c)
            let (mean, half_diff) = ((a + d) / 2.0, (a - d) / 2.0);
            let disc = half_diff * half_diff + b * c;
            if disc >= 0.0 {
                let r = disc.sqrt();
                out.push(Complex64::new(mean + r, 0.0));
                out.push(Complex64::new(mean - r, 0.0));
            } else {
                let r = (-disc).sqrt();
                out.push(Complex64::new(mean, r));
                out.push(Complex64::new(mean, -r));
            }
        }
        out
    }
}

/// The 1x1 and 2x2 diagonal blocks of a quasi-triangular `t`: a non-zero
/// sub-diagonal entry starts a 2x2 block. Two consecutive non-zero
/// sub-diagonal entries mean the Schur iteration did not deflate.
fn diagonal_blocks(t: &DMatrix<f64>, context: &str) -> Result<Vec<Range<usize>>> {
    let n = t.nrows();
    let mut blocks = Vec::new();
    let mut k = 0;
    while k < n {
        if k + 1 < n && t[(k + 1, k)] != 0.0 {
            if k + 2 < n && t[(k + 2, k + 1)] != 0.0 {
                return Err(Error::numerical(
                    context,
                    format!(
                        "the Schur form has an undeflated block at rows {k}..{}",
                        k + 3
                    ),
                ));
            }
            blocks.push(k..k + 2);
            k += 2;
        } else {
            blocks.push(k..k + 1);
            k += 1;
        }
    }
    Ok(blocks)
}

/// Spectral norm (largest singular value); 0 for an empty matrix. Errors as
/// [`singular_values`].
pub fn norm2(m: &DMatrix<f64>, what: &str) -> Result<f64> {
    Ok(singular_values(m, what)?.first().copied().unwrap_or(0.0))
}

/// The error for a computed result with a NaN or infinite entry at the
/// channel pair (`output`, `input`): the data were finite, so the
/// computation overflowed the range of `f64`. `what` names the result.
pub fn non_finite_result(
    what: &str,
    output: &str,
    input: &str,
    value: impl std::fmt::Display,
) -> Error {
    Error::numerical(
        what,
        format!(
            "the entry (output `{output}`, input `{input}`) is not finite ({value}): \
             the computation overflowed the range of f64"
        ),
    )
}

/// Rows `rows` of `m`, in that order.
pub fn select_rows(m: &DMatrix<f64>, rows: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)])
}

/// Columns `cols` of `m`, in that order.
pub fn select_cols(m: &DMatrix<f64>, cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), cols.len(), |i, j| m[(i, cols[j])])
}

/// Sub-matrix `m[rows, cols]`.
pub fn submatrix(m: &DMatrix<f64>, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

/// Block-diagonal matrix `diag(a, b)`.
pub fn block_diag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols() + b.ncols());
    m.view_mut((0, 0), a.shape()).copy_from(a);
    m.view_mut(a.shape(), b.shape()).copy_from(b);
    m
}

/// Degree-13 Pade coefficients of the exponential (Higham 2005).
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

/// Largest 1-norm the degree-13 Pade approximant takes to double precision
/// (Higham 2005, table 2.3).
const THETA13: f64 = 5.371920351148152;

/// `exp(m)` of a square matrix: diagonal balancing by powers of 2
/// (Parlett-Reinsch, exact in floating point), then scaling and squaring
/// with the degree-13 Pade approximant (Higham 2005). The exponential of the
/// augmented `[[A dt, B dt], [0, 0]]` holds the zero-order hold of a
/// state-space model, for any `A` (singular ones included: free-floating
/// bases, integrators).
///
/// This is the dense kernel of sdt-core; the runtime crate sdt-runtime
/// has a const-generic copy of the same algorithm (without the balancing)
/// for generated code: the two are to be unified.
///
/// Errors: [`Error::Numerical`] for a non-finite entry of `m`, a result
/// that is not finite (the exponential overflows) or a singular Pade
/// denominator; [`Error::Dimension`] for a matrix that is not square.
/// `what` names `m`.
pub fn expm(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    require_finite(m, what)?;
    let n = m.nrows();
    if n != m.ncols() {
        return Err(Error::dimension(
            what,
            format!(
                "the exponential needs a square matrix, got {}x{}",
                n,
                m.ncols()
            ),
        ));
    }
    if n == 0 {
        return Ok(m.clone());
    }
    let (mut a, scale) = balance(m);
    let norm = norm1(&a);
    // exp(a) = exp(a / 2^s)^(2^s), with |a / 2^s|_1 <= THETA13.
    let s = if norm > THETA13 {
        (norm / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    if s > 1000 {
        return Err(Error::numerical(
            what,
            format!("the exponential of a matrix of 1-norm {norm:e} overflows"),
        ));
    }
    a *= 2f64.powi(-s);
    let b = &PADE13;
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_inner = &a6 * (&a6 * b[13] + &a4 * b[11] + &a2 * b[9])
        + &a6 * b[7]
        + &a4 * b[5]
        + &a2 * b[3]
        + &id * b[1];
    let u = &a * u_inner;
    let v = &a6 * (&a6 * b[12] + &a4 * b[10] + &a2 * b[8])
        + &a6 * b[6]
        + &a4 * b[4]
        + &a2 * b[2]
        + &id * b[0];
    // (V - U) R = V + U; V - U is well conditioned for |a|_1 <= THETA13.
    let mut r = (&v - &u).lu().solve(&(&v + &u)).ok_or_else(|| {
        Error::numerical(what, "the Pade denominator of the exponential is singular")
    })?;
    for _ in 0..s {
        r = &r * &r;
    }
    // Undo the balancing: exp(D^-1 M D) = D^-1 exp(M) D.
    for i in 0..n {
        for j in 0..n {
            r[(i, j)] *= scale[i] / scale[j];
        }
    }
    if let Some(x) = r.iter().find(|x| !x.is_finite()) {
        return Err(Error::numerical(
            what,
            format!(
                "the exponential is not finite ({x}): it overflows the range of f64 (1-norm of the matrix {:e})",
                norm1(m)
            ),
        ));
    }
    Ok(r)
}

/// `D^-1 m D` with `D = diag(balancing_scales(m))`, and that diagonal.
fn balance(m: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let d = balancing_scales(m);
    let mut a = m.clone();
    for (k, f) in d.iter().enumerate() {
        a.column_mut(k).scale_mut(*f);
        a.row_mut(k).scale_mut(1.0 / f);
    }
    (a, d)
}

/// Osborne balancing of a square `a` by powers of two (exact in floating
/// point): the diagonal `t` such that the off-diagonal row and column norms
/// of `t^-1 a t` are about equal (each sweep scales an index by the power of
/// two nearest `sqrt(row / column)`). A structural model has `omega^2` (up
/// to `1e8 s^-2`) next to entries of order 1 in `A`; balanced, a rank
/// tolerance or a margin relative to `|A|` no longer drowns the couplings
/// and the real parts of order 1, and the scaling and squaring of an
/// exponential takes fewer squarings. Rows and columns without off-diagonal
/// entries keep the scale 1.
pub fn balancing_scales(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut t = vec![1.0f64; n];
    let mut m = a.clone();
    for _sweep in 0..32 {
        let mut changed = false;
        for k in 0..n {
            let (mut col, mut row) = (0.0f64, 0.0f64);
            for i in 0..n {
                if i != k {
                    col += m[(i, k)].abs();
                    row += m[(k, i)].abs();
                }
            }
            if !(col > 0.0 && row > 0.0 && col.is_finite() && row.is_finite()) {
                continue;
            }
            // Column k times f, row k divided by f: f^2 close to row / col.
            let e = (0.5 * (row / col).log2()).round() as i32;
            if e == 0 {
                continue;
            }
            let f = 2f64.powi(e);
            m.column_mut(k).scale_mut(f);
            m.row_mut(k).scale_mut(1.0 / f);
            t[k] *= f;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    // The scales are defined up to a common factor, which A ignores but the
    // B and C of a system balanced with them do not; the sweeps can drift
    // it (to 2^32 on a 2-state model, which then looked uncontrollable): a
    // power of two brings their geometric mean to 1 (A's result unchanged,
    // bit for bit).
    if n > 0 {
        let mean = t.iter().map(|s| s.log2()).sum::<f64>() / n as f64;
        let common = 2f64.powi(mean.round() as i32);
        for s in &mut t {
            *s /= common;
        }
    }
    t
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The real Schur form recomposes its matrix (`M = Q T Q^T`, `Q`
    /// orthogonal, `T` zero below its 1x1 and 2x2 blocks), and its block
    /// eigenvalues are those of [`eigenvalues`] (the damped oscillator
    /// `s^2 + 0.4 s + 4` and the real poles -1 and -3 here, exactly known).
    #[test]
    fn real_schur_recomposes_and_agrees_with_the_eigenvalues() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 1.0, 0.0, 0.0, -4.0, -0.4, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -3.0,
            ],
        );
        let t = DMatrix::from_fn(4, 4, |i, j| {
            if i == j {
                1.0
            } else {
                0.1 * (i + 2 * j) as f64
            }
        });
        let t_inv = t.clone().try_inverse().unwrap();
        let m = &t * a * t_inv;
        let s = real_schur(&m, "test").unwrap();
        let n = m.nrows();
        assert!((&s.q * s.q.transpose() - DMatrix::identity(n, n)).norm() < 1e-14);
        assert!((&s.q * &s.t * s.q.transpose() - &m).norm() < 1e-13 * m.norm());
        for block in &s.blocks {
            for i in block.end..n {
                for j in block.clone() {
                    assert_eq!(s.t[(i, j)], 0.0);
                }
            }
        }
        let im = (4.0f64 - 0.04).sqrt();
        let exact = [
            Complex64::new(-0.2, im),
            Complex64::new(-0.2, -im),
            Complex64::new(-1.0, 0.0),
            Complex64::new(-3.0, 0.0),
        ];
        for found in [s.eigenvalues(), eigenvalues(&m, "test").unwrap()] {
            assert_eq!(found.len(), 4);
            for z in exact {
                let d = found
                    .iter()
                    .map(|w| (w - z).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-12, "{z} not among {found:?}");
            }
        }
        let e = real_schur(&DMatrix::zeros(2, 3), "the wide test").unwrap_err();
        assert!(
            e.to_string().contains("the wide test") && e.to_string().contains("not square"),
            "{e}"
        );
    }

    /// The matrix of nalgebra issue #1172, whose nalgebra SVD with vectors
    /// is wrong (sum of squared singular values 21.04 instead of 21).
    #[test]
    fn svd_recomposes_the_nalgebra_counterexample() {
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 2.0, 2.0, -1.0, -1.0, 2.0, 1.0, -1.0]);
        let d = svd(&m, "test").unwrap();
        let s2: f64 = d.singular_values.iter().map(|s| s * s).sum();
        assert!((s2 - m.norm_squared()).abs() < 1e-13);
        let sigma = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.singular_values.clone()));
        assert!((&d.u * sigma * d.v.transpose() - &m).norm() < 1e-14);
        assert!((d.u.transpose() * &d.u - DMatrix::identity(3, 3)).norm() < 1e-14);
        // Rectangular: U square, values descending.
        let r = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        let d = svd(&r, "test").unwrap();
        assert_eq!(d.u.shape(), (3, 3));
        assert!(d.singular_values[0] > 8.0 && d.singular_values[1] < 1e-14);
    }

    /// `left_svd` of a wide matrix: U orthogonal, `m m^T = U S^2 U^T`, and
    /// the singular values of the full SVD; of a tall one, the full SVD's.
    #[test]
    fn left_svd_agrees_with_the_full_svd() {
        let m = DMatrix::from_fn(4, 9, |i, j| {
            ((3 * i + 7 * j) % 11) as f64 - 5.0 + 0.1 * (i * j) as f64
        });
        let (u, s) = left_svd(&m, "test").unwrap();
        let full = svd(&m, "test").unwrap();
        assert_eq!(u.shape(), (4, 4));
        for (a, b) in s.iter().zip(&full.singular_values) {
            assert!((a - b).abs() < 1e-13 * full.singular_values[0]);
        }
        assert!((u.transpose() * &u - DMatrix::identity(4, 4)).norm() < 1e-14);
        let s2 = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            4,
            s.iter().map(|x| x * x),
        ));
        let mmt = &m * m.transpose();
        assert!((&u * s2 * u.transpose() - &mmt).norm() < 1e-13 * mmt.norm());
        let (u_tall, s_tall) = left_svd(&m.transpose(), "test").unwrap();
        assert_eq!(u_tall.shape(), (9, 9));
        assert_eq!(s_tall.len(), 4);
        assert!(left_svd(&DMatrix::from_element(2, 3, f64::NAN), "test").is_err());
    }

    /// Runs `f` on a thread and fails if it takes longer than `limit`: the
    /// kernels must stop at their iteration bound, not spin.
    pub(crate) fn within<T: Send + 'static>(
        limit: std::time::Duration,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(limit)
            .expect("the kernel did not return within the time limit")
    }

    /// Matrices on which unbounded iterations spin or give NaN: a NaN, an
    /// infinity, and entries spanning 1e-300..1e200 (the squares of which
    /// overflow).
    fn hostile() -> Vec<(&'static str, DMatrix<f64>)> {
        let wide = DMatrix::from_fn(6, 6, |i, j| {
            let e = -300.0 + 500.0 * ((7 * i + 3 * j) % 11) as f64 / 10.0;
            if (i + j) % 2 == 0 {
                10f64.powf(e)
            } else {
                -(10f64.powf(e))
            }
        });
        let mut nan = DMatrix::from_fn(4, 4, |i, j| (i + 2 * j) as f64);
        nan[(2, 1)] = f64::NAN;
        let mut inf = nan.clone();
        inf[(2, 1)] = f64::INFINITY;
        vec![("wide", wide), ("nan", nan), ("inf", inf)]
    }

    /// Each kernel on each hostile matrix: an error (naming what was being
    /// computed and, for non-finite input, the entry) or a finite result,
    /// within 10 s. nalgebra's unbounded `singular_values` spins forever on
    /// a NaN entry.
    #[test]
    fn every_kernel_stops_on_hostile_matrices() {
        let limit = std::time::Duration::from_secs(10);
        for (name, m) in hostile() {
            let results: Vec<(&str, Result<Vec<f64>>)> = within(limit, move || {
                let c = m.map(|x| Complex64::new(x, -x));
                vec![
                    ("singular_values", singular_values(&m, "the kernel test")),
                    ("norm2", norm2(&m, "the kernel test").map(|x| vec![x])),
                    (
                        "condition_number",
                        condition_number(&m, "the kernel test").map(|x| vec![x]),
                    ),
                    ("svd", svd(&m, "the kernel test").map(|d| d.singular_values)),
                    (
                        "left_svd",
                        left_svd(&m.columns(0, 3).clone_owned(), "the kernel test").map(|d| d.1),
                    ),
                    (
                        "eigenvalues",
                        eigenvalues(&m, "the kernel test")
                            .map(|v| v.iter().map(|z| z.norm()).collect()),
                    ),
                    (
                        "symmetric_eigenvalues",
                        symmetric_eigenvalues(&m, "the kernel test"),
                    ),
                    (
                        "symmetric_eigen",
                        symmetric_eigen(&m, "the kernel test").map(|d| d.0),
                    ),
                    (
                        "complex_singular_values",
                        complex_singular_values(&c, "the kernel test"),
                    ),
                ]
            });
            for (kernel, r) in results {
                match (name, r) {
                    ("wide", Ok(v)) => assert!(
                        v.iter()
                            .all(|x| x.is_finite() || kernel == "condition_number"),
                        "{kernel} on {name}: {v:?}"
                    ),
                    ("wide", Err(e)) => {
                        assert!(e.to_string().starts_with("the kernel test: "), "{e}")
                    }
                    (_, Ok(v)) => panic!("{kernel} on {name} returned {v:?}"),
                    (_, Err(e)) => {
                        let text = e.to_string();
                        assert_eq!(e.kind(), crate::ErrorKind::Numerical, "{text}");
                        let entry = if name == "nan" { "(NaN" } else { "(inf" };
                        assert!(
                            text.starts_with("the kernel test: ")
                                && text.contains(&format!("non-finite entry {entry}")),
                            "{kernel} on {name}: {text}"
                        );
                    }
                }
            }
        }
    }

    /// On the wide-range matrix the finite results are the right ones: the
    /// 2-norm is within `sqrt(n)` of the largest entry, the eigenvalues of
    /// the symmetric part of a diagonal matrix are its entries.
    #[test]
    fn wide_range_results_are_accurate() {
        let (_, wide) = hostile().remove(0);
        let n2 = norm2(&wide, "test").unwrap();
        assert!(n2 >= wide.amax() && n2 <= wide.amax() * 6.0, "{n2:e}");
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e-300, -1e200, 3.0]));
        // Absolute accuracy eps |M|: 1e-300 may come out as 0.
        let ev = symmetric_eigenvalues(&d, "test").unwrap();
        assert_eq!((ev[0], ev[2]), (-1e200, 3.0), "{ev:?}");
        assert!(ev[1].abs() <= 1e-300, "{ev:?}");
        let sv = singular_values(&d, "test").unwrap();
        assert_eq!((sv[0], sv[1]), (1e200, 3.0), "{sv:?}");
        assert!(sv[2] <= 1e-300, "{sv:?}");
        assert_eq!(condition_number(&d, "test").unwrap(), f64::INFINITY);
    }

    /// A result that overflows (an eigenvalue near 3e308) is an error (the
    /// iteration's, or the overflow's), not an infinite value.
    #[test]
    fn overflowing_results_are_errors() {
        let m = DMatrix::from_row_slice(2, 2, &[1.5e308, 1.5e308, 1.5e308, 1.5e308]);
        for r in [
            symmetric_eigenvalues(&m, "the sum test"),
            norm2(&m, "the sum test").map(|x| vec![x]),
        ] {
            match r {
                Ok(v) => assert!(v.iter().all(|x| x.is_finite()), "{v:?}"),
                Err(e) => {
                    let text = e.to_string();
                    assert!(
                        text.starts_with("the sum test: ")
                            && (text.contains("overflowed") || text.contains("did not converge")),
                        "{text}"
                    )
                }
            }
        }
    }

    /// exp of a rotation generator is the rotation; of a nilpotent Jordan
    /// block, `I + N`; both in closed form, with a norm large enough to
    /// need squarings.
    #[test]
    fn expm_closed_forms() {
        let w = 37.3;
        let e = expm(&DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]), "rot").unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
        assert!((&e - &want).abs().max() < 1e-12, "{e}");
        let n = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0]);
        let e = expm(&n, "jordan").unwrap();
        // I + N + N^2 / 2, N^2 = [0 0 6; 0 0 0; 0 0 0].
        let want = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 0.0, 1.0, 3.0, 0.0, 0.0, 1.0]);
        assert!((&e - &want).abs().max() < 1e-15, "{e}");
    }

    /// A symmetric matrix through its eigenvectors, `exp(S) = V e^L V^T`,
    /// then badly scaled by `D` (entries 1e-4 to 1e4): `exp(D S D^-1) = D
    /// exp(S) D^-1` entrywise, which the balancing makes attainable.
    #[test]
    fn expm_agrees_with_the_eigendecomposition_under_bad_scaling() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let n = 7;
        let g = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let s = (&g + g.transpose()) * 2.0;
        let (l, v) = symmetric_eigen(&s, "test").unwrap();
        let el = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n,
            l.iter().map(|x| x.exp()),
        ));
        let want = &v * el * v.transpose();
        let got = expm(&s, "test").unwrap();
        assert!(((&got - &want).abs().max()) < 1e-12 * want.abs().max());
        let d: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(-4.0 + 8.0 * i as f64 / (n - 1) as f64))
            .collect();
        let scaled = DMatrix::from_fn(n, n, |i, j| d[i] * s[(i, j)] / d[j]);
        let got = expm(&scaled, "test").unwrap();
        for i in 0..n {
            for j in 0..n {
                let w = d[i] * want[(i, j)] / d[j];
                let scale = d[i] / d[j] * want.abs().max();
                assert!(
                    (got[(i, j)] - w).abs() < 1e-11 * scale,
                    "[{i}][{j}] {} vs {w}",
                    got[(i, j)]
                );
            }
        }
    }
}
