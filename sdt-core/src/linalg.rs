//! Small dense linear-algebra helpers shared by the kernel (nalgebra underneath).

use nalgebra::DMatrix;

/// Condition number above which a matrix that must be inverted is refused:
/// about `1 / (1e4 eps)`, i.e. at least four significant digits survive.
pub const CONDITION_LIMIT: f64 = 1e12;

/// 2-norm condition number `sigma_max / sigma_min` (infinite when singular,
/// 1 for an empty matrix).
pub fn condition_number(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        return 1.0;
    }
    let sv = m.singular_values();
    let max = sv.max();
    let min = sv.min();
    if min == 0.0 || !min.is_finite() {
        f64::INFINITY
    } else {
        max / min
    }
}

/// Inverse of a square matrix if its 1-norm condition number
/// `|M|_1 |M^-1|_1` is below [`CONDITION_LIMIT`]; otherwise `Err(cond)`
/// (infinite when LU finds it singular).
pub fn checked_inverse(m: &DMatrix<f64>) -> Result<DMatrix<f64>, f64> {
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

/// Spectral norm (largest singular value); 0 for an empty matrix.
pub fn norm2(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        0.0
    } else {
        m.singular_values().max()
    }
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
