//! Lawson and Hanson's non-negative least squares ([`nnls`]) and the least-distance program
//! it solves (`least_distance`: `min |x|` subject to `A x >= b`; *Solving Least Squares
//! Problems*, 1974, chapters 23 and 25): the solvers of the internal forces and of the
//! emulator's fingertip stiffnesses.

use crate::error::{GraspError, Result};
use nalgebra::{DMatrix, DVector};

/// `argmin |x|` subject to `a x >= b`, or `None` when the constraints are infeasible
/// (Lawson and Hanson's least-distance program: `u = nnls([a^T; b^T], e_last)`, `r = E u -
/// e_last`, `x = -r[..d] / r[d]`). The answer is checked against the constraints.
pub(crate) fn least_distance(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<Option<DVector<f64>>> {
    let (rows, d) = a.shape();
    if rows == 0 {
        return Ok(Some(DVector::zeros(d)));
    }
    let e = DMatrix::from_fn(d + 1, rows, |r, c| if r < d { a[(c, r)] } else { b[c] });
    let mut f = DVector::zeros(d + 1);
    f[d] = 1.0;
    let u = nnls(&e, &f)?;
    let r = &e * u - f;
    if r[d].abs() < 1e-12 || r.norm() < 1e-12 {
        return Ok(None);
    }
    let x = DVector::from_fn(d, |k, _| -r[k] / r[d]);
    let ax = a * &x;
    let feasible = (0..rows).all(|i| ax[i] >= b[i] - 1e-7 * (1.0 + b[i].abs()));
    Ok(feasible.then_some(x))
}

/// Lawson and Hanson's non-negative least squares: `argmin |a x - b|` over `x >= 0`, exact in
/// finitely many steps. Here at most `30 min(m, n) + 30` least-squares solves for `a` of
/// `m x n`: its passive columns are independent, so at most `min(m, n)` of them at a time,
/// and it takes about that many steps in practice.
///
/// # Errors
/// [`GraspError::InvalidArgument`] if `b` does not have `m` entries or a value is not
/// finite; [`GraspError::Simulation`] when that bound on the steps is reached.
pub fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<DVector<f64>> {
    let (m, n) = a.shape();
    if b.len() != m {
        return Err(GraspError::InvalidArgument(format!(
            "nnls: b must have the {m} entries of a's rows, got {}",
            b.len()
        )));
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(GraspError::InvalidArgument(
            "nnls: a and b must be finite".into(),
        ));
    }
    let mut passive = vec![false; n];
    let mut x = DVector::zeros(n);
    let scale = a.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let tol = 10.0 * m.max(n) as f64 * f64::EPSILON * scale;
    let gradient = |x: &DVector<f64>| a.tr_mul(&(b - a * x));
    let mut w = gradient(&x);
    let limit = 30 * m.min(n) + 30;
    let mut steps = 0;
    loop {
        // The most promising active variable, the first of equals.
        let mut pick: Option<usize> = None;
        for j in (0..n).filter(|&j| !passive[j]) {
            if w[j] > tol && pick.is_none_or(|p| w[j] > w[p]) {
                pick = Some(j);
            }
        }
        let Some(j) = pick else {
            return Ok(x);
        };
        passive[j] = true;
        let z = loop {
            steps += 1;
            if steps > limit {
                return Err(GraspError::Simulation(format!(
                    "the least-squares solver (nnls) did not converge in {limit} steps"
                )));
            }
            let z = passive_least_squares(a, b, &passive);
            if (0..n).all(|k| !passive[k] || z[k] > tol) {
                break z;
            }
            let mut alpha = f64::INFINITY;
            for k in (0..n).filter(|&k| passive[k] && z[k] <= tol) {
                let den = x[k] - z[k];
                alpha = alpha.min(if den > 0.0 { x[k] / den } else { 0.0 });
            }
            x += alpha * (&z - &x);
            for k in 0..n {
                passive[k] &= x[k] > tol;
            }
            if !passive.iter().any(|&p| p) {
                break DVector::zeros(n);
            }
        };
        x = z;
        w = gradient(&x);
    }
}

/// The least-squares solution of `a x = b` over the passive columns (the others 0), by the
/// SVD with numpy's `lstsq` cut-off (`eps max(m, n)` of the largest singular value).
fn passive_least_squares(a: &DMatrix<f64>, b: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let cols: Vec<usize> = (0..a.ncols()).filter(|&k| passive[k]).collect();
    let sub = a.select_columns(&cols);
    let cut = f64::EPSILON * sub.nrows().max(sub.ncols()) as f64;
    let svd = sub.svd(true, true);
    let top = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let part = svd
        .solve(b, cut * top)
        .unwrap_or_else(|_| DVector::zeros(cols.len()));
    let mut z = DVector::zeros(a.ncols());
    for (i, &k) in cols.iter().enumerate() {
        z[k] = part[i];
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nnls_solves_a_hand_derived_case() {
        // min |x - (1, -1)| over x >= 0 is (1, 0).
        let a = DMatrix::identity(2, 2);
        let b = DVector::from_vec(vec![1.0, -1.0]);
        let x = nnls(&a, &b).unwrap();
        assert!((x[0] - 1.0).abs() < 1e-15 && x[1] == 0.0, "{x}");
    }

    #[test]
    fn nnls_refuses_mismatched_or_non_finite_input() {
        let a = DMatrix::identity(2, 2);
        let e = nnls(&a, &DVector::from_vec(vec![1.0])).unwrap_err();
        assert!(e.to_string().contains("b must have the 2 entries"), "{e}");
        let e = nnls(&a, &DVector::from_vec(vec![1.0, f64::NAN])).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
    }

    #[test]
    fn least_distance_finds_the_nearest_point_of_a_half_plane() {
        // x + y >= 2: the nearest point to the origin is (1, 1); x >= 1 and -x >= 0 clash.
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let x = least_distance(&a, &DVector::from_vec(vec![2.0]))
            .unwrap()
            .unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12,
            "{x}"
        );
        let clash = DMatrix::from_row_slice(2, 1, &[1.0, -1.0]);
        let none = least_distance(&clash, &DVector::from_vec(vec![1.0, 0.0])).unwrap();
        assert!(none.is_none(), "{none:?}");
    }
}
