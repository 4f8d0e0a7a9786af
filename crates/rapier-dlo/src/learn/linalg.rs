//! The small linear algebra the learning and control layers share: row-major sgemm, the
//! truncated pseudo-inverse (the paper's remark on singular configurations), the Jacobian
//! layout of eq. 3, and a vectorisable dot product. Pure functions; no state.

use nalgebra::{DMatrix, Matrix3};

/// `C = alpha A B + beta C` for row-major matrices (`A`: m x k, `B`: k x n), with explicit
/// row and column strides so transposes cost nothing.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    (rsa, csa): (usize, usize),
    b: &[f32],
    (rsb, csb): (usize, usize),
    beta: f32,
    c: &mut [f32],
    ldc: usize,
) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(a.len() > (m - 1) * rsa + k.saturating_sub(1) * csa || k == 0);
    assert!(b.len() > k.saturating_sub(1) * rsb + (n - 1) * csb || k == 0);
    assert!(c.len() >= (m - 1) * ldc + n);
    // SAFETY: the asserts above keep every index sgemm forms inside the slices.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            rsa as isize,
            csa as isize,
            b.as_ptr(),
            rsb as isize,
            csb as isize,
            beta,
            c.as_mut_ptr(),
            ldc as isize,
            1,
        );
    }
}

/// Feature `i`'s 3x3 Jacobian from the [`super::eval::JacobianModel`] layout.
pub fn jacobian_matrix(all: &[f32], i: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| all[i * 9 + c * 3 + r] as f64)
}

/// Moore-Penrose pseudo-inverse dropping singular values below `rel_tol` times the largest
/// (the paper's remark on singular configurations).
pub fn truncated_pinv(j: &Matrix3<f64>, rel_tol: f64) -> Matrix3<f64> {
    let svd = j.svd(true, true);
    let (u, v_t) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let largest = svd.singular_values.max();
    let mut inv = Matrix3::zeros();
    for k in 0..3 {
        let s = svd.singular_values[k];
        if s > rel_tol * largest && s > 0.0 {
            inv += v_t.row(k).transpose() * u.column(k).transpose() / s;
        }
    }
    inv
}

/// Feature `i`'s `3 x n` Jacobian from the [`super::eval::JacobianModel`] layout.
pub fn feature_jacobian(all: &[f32], i: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(3, n, |r, c| all[i * 3 * n + c * 3 + r] as f64)
}

/// [`truncated_pinv`] of a matrix of any shape. A 3x3 matrix takes exactly the path of
/// [`truncated_pinv`] (nalgebra's closed-form 3x3 SVD), so the paper's 3-DoF results do not
/// depend on which of the two is called.
pub fn pinv(j: &DMatrix<f64>, rel_tol: f64) -> DMatrix<f64> {
    if j.shape() == (3, 3) {
        let inv = truncated_pinv(&Matrix3::from_fn(|r, c| j[(r, c)]), rel_tol);
        return DMatrix::from_fn(3, 3, |r, c| inv[(r, c)]);
    }
    let (rows, cols) = j.shape();
    if rows == 0 || cols == 0 || !j.iter().all(|v| v.is_finite()) {
        return DMatrix::zeros(cols, rows);
    }
    let svd = j.clone().svd(true, true);
    let (u, v_t) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let largest = svd.singular_values.max();
    let mut inv = DMatrix::zeros(cols, rows);
    for (k, &s) in svd.singular_values.iter().enumerate() {
        if s > rel_tol * largest && s > 0.0 {
            inv += v_t.row(k).transpose() * u.column(k).transpose() / s;
        }
    }
    inv
}

/// Dot product with four independent partial sums, so the loop vectorises.
pub fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    acc[0] + acc[1] + acc[2] + acc[3] + tail
}
