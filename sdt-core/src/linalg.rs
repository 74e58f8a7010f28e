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

/// Full SVD by faer (nalgebra's SVD with vectors is wrong for some
/// matrices: nalgebra issue #1172). `None` if it does not converge or the
/// matrix has non-finite entries.
pub fn svd(m: &DMatrix<f64>) -> Option<Svd> {
    let (rows, cols) = m.shape();
    if rows == 0 || cols == 0 {
        return Some(Svd {
            u: DMatrix::identity(rows, rows),
            singular_values: Vec::new(),
            v: DMatrix::identity(cols, cols),
        });
    }
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let f = faer::Mat::<f64>::from_fn(rows, cols, |i, j| m[(i, j)]);
    let d = f.svd().ok()?;
    let (u, s, v) = (d.U(), d.S().column_vector(), d.V());
    Some(Svd {
        u: DMatrix::from_fn(rows, rows, |i, j| u[(i, j)]),
        singular_values: (0..rows.min(cols)).map(|k| s[k]).collect(),
        v: DMatrix::from_fn(cols, cols, |i, j| v[(i, j)]),
    })
}

/// The left singular vectors (`rows x rows`, orthogonal) and the singular
/// values (descending) of `m`, without the right singular vectors: for a
/// wide matrix this costs `O(rows^2 cols)` where [`svd`] costs
/// `O(cols^3)`. `None` as for [`svd`].
pub fn left_svd(m: &DMatrix<f64>) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let (rows, cols) = m.shape();
    if rows > cols || rows == 0 {
        return svd(m).map(|d| (d.u, d.singular_values));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let f = faer::Mat::<f64>::from_fn(rows, cols, |i, j| m[(i, j)]);
    // Thin: U is rows x rows here, V only cols x rows.
    let d = f.thin_svd().ok()?;
    let (u, s) = (d.U(), d.S().column_vector());
    Some((
        DMatrix::from_fn(rows, rows, |i, j| u[(i, j)]),
        (0..rows).map(|k| s[k]).collect(),
    ))
}

/// Eigenvalues of a square matrix, by faer (its implicit QR converges on
/// matrices where nalgebra's Schur iteration does not, e.g. undamped
/// structural models). `None` if it fails or the matrix is not finite.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<num_complex::Complex64>> {
    let n = m.nrows();
    if n == 0 {
        return Some(Vec::new());
    }
    if m.ncols() != n || m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let f = faer::Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)]);
    let ev = f.eigenvalues().ok()?;
    Some(
        ev.into_iter()
            .map(|z| num_complex::Complex64::new(z.re, z.im))
            .collect(),
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The matrix of nalgebra issue #1172, whose nalgebra SVD with vectors
    /// is wrong (sum of squared singular values 21.04 instead of 21).
    #[test]
    fn svd_recomposes_the_nalgebra_counterexample() {
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 2.0, 2.0, -1.0, -1.0, 2.0, 1.0, -1.0]);
        let d = svd(&m).unwrap();
        let s2: f64 = d.singular_values.iter().map(|s| s * s).sum();
        assert!((s2 - m.norm_squared()).abs() < 1e-13);
        let sigma = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d.singular_values.clone()));
        assert!((&d.u * sigma * d.v.transpose() - &m).norm() < 1e-14);
        assert!((d.u.transpose() * &d.u - DMatrix::identity(3, 3)).norm() < 1e-14);
        // Rectangular: U square, values descending.
        let r = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        let d = svd(&r).unwrap();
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
        let (u, s) = left_svd(&m).unwrap();
        let full = svd(&m).unwrap();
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
        let (u_tall, s_tall) = left_svd(&m.transpose()).unwrap();
        assert_eq!(u_tall.shape(), (9, 9));
        assert_eq!(s_tall.len(), 4);
        assert!(left_svd(&DMatrix::from_element(2, 3, f64::NAN)).is_none());
    }
}
