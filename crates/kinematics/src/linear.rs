//! The 6x6 linear solves of the Newton iteration: Gaussian elimination without allocation, and a
//! damped least-squares step near singularities.

use nalgebra::Vector6;

use crate::links::Joints;

/// Solves `J x = e` by Gaussian elimination with partial pivoting, free of allocation; `None`
/// when a pivot vanishes. The rows of `[J | e]` are padded to eight lanes and updated whole, so
/// that the row operations run as a few vector instructions (the entries left of the pivot
/// column are never read again).
#[inline(always)]
pub(crate) fn solve6(j: &nalgebra::Matrix6<f64>, e: &Vector6<f64>) -> Option<Joints> {
    let mut a = [[0.0f64; 8]; 6];
    for (r, row) in a.iter_mut().enumerate() {
        for c in 0..6 {
            row[c] = j[(r, c)];
        }
        row[6] = e[r];
    }
    for col in 0..6 {
        let mut p = col;
        for r in col + 1..6 {
            if a[r][col].abs() > a[p][col].abs() {
                p = r;
            }
        }
        if a[p][col].abs() < 1e-14 {
            return None;
        }
        a.swap(col, p);
        let pivot = a[col];
        let inv = 1.0 / pivot[col];
        for row in &mut a[col + 1..] {
            let f = row[col] * inv;
            for (v, p) in row.iter_mut().zip(&pivot) {
                *v -= f * p;
            }
        }
    }
    let mut x = Joints::zeros();
    for r in (0..6).rev() {
        let mut v = a[r][6];
        for c in r + 1..6 {
            v -= a[r][c] * x[c];
        }
        x[r] = v / a[r][r];
    }
    Some(x)
}

/// Damped least-squares step `J^T (J J^T + l^2 I)^-1 e`, linear rows scaled mm -> m.
pub(crate) fn damped_step(j: &nalgebra::Matrix6<f64>, e: &Vector6<f64>) -> Option<Joints> {
    let scale = Vector6::new(1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0);
    let js = nalgebra::Matrix6::from_fn(|r, c| j[(r, c)] * scale[r]);
    let es = e.component_mul(&scale);
    let jjt = js * js.transpose() + nalgebra::Matrix6::identity() * 1e-4;
    Some(js.transpose() * jjt.cholesky()?.solve(&es))
}
