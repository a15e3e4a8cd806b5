//! The stiffness side of the compliance controller: checking the desired operational
//! stiffness `K_o`, resolving it to fingertip stiffnesses ([`rifds`]) and to joint
//! stiffnesses ([`rijds`]). The internal forces are [`crate::mechanics::internal`]'s.
//!
//! Start with [`rifds`]: with diagonal fingertip stiffness `K_f = diag(kx_1, ky_1, ...)`,
//! `K_o = G^T K_f G` and its five elements that can be non-zero are `K_oo = B K_ff`
//! ([`crate::model::jacobian::stiffness_matrix`]). Three fingers give six unknowns for five
//! equations, four give eight: the degrees of freedom left are used by [`rifds`] for the
//! least-norm solution with every stiffness positive; two fingers (four unknowns) get the
//! closest fit.

use super::finger::MAX_EMULATED_FINGERS;
use super::sim_err;
use crate::error::Result;
use crate::mechanics::nnls::{least_distance, nnls};
use crate::model::geometry::{Dim, Point};
use crate::model::jacobian::{grasp_matrix, stiffness_matrix};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3};

/// Fingertip stiffnesses are kept at or above this fraction of `min(Kxx, Kyy)`: "positive"
/// in [`rifds`] means `k >= STIFFNESS_FLOOR * min(Kxx, Kyy)`.
pub const STIFFNESS_FLOOR: f64 = 1e-3;

/// Checks a desired operational stiffness: finite, symmetric, positive definite, `Kxy = 0`.
///
/// # Errors
/// [`crate::GraspError::Simulation`]: "not symmetric" (with the offending pair), "not positive
/// definite" (with its smallest eigenvalue), or "Kxy is not achievable with diagonal
/// fingertip stiffness".
pub fn validate_operational_stiffness(k: &[[f64; 3]; 3]) -> Result<Matrix3<f64>> {
    let m = Matrix3::from_fn(|r, c| k[r][c]);
    if m.iter().any(|v| !v.is_finite()) {
        return Err(sim_err!("K_o must be finite, got {k:?}"));
    }
    let scale = m.amax().max(f64::MIN_POSITIVE);
    for r in 0..3 {
        for c in (r + 1)..3 {
            if (m[(r, c)] - m[(c, r)]).abs() > 1e-9 * scale {
                return Err(sim_err!(
                    "K_o is not symmetric: K[{r}][{c}] = {} but K[{c}][{r}] = {}",
                    m[(r, c)],
                    m[(c, r)]
                ));
            }
        }
    }
    let eig = m.symmetric_eigenvalues();
    let min_eig = eig.min();
    if min_eig <= 1e-12 * scale {
        return Err(sim_err!(
            "K_o is not positive definite: its smallest eigenvalue is {min_eig:.6e}"
        ));
    }
    if m[(0, 1)].abs() > 1e-12 * scale {
        return Err(sim_err!(
            "Kxy = {} is not achievable with diagonal fingertip stiffness: G^T K_f G has \
             Kxy = 0 identically, so K_o[0][1] must be 0",
            m[(0, 1)]
        ));
    }
    Ok(m)
}

/// RIFDS: the fingertip stiffnesses `(kx_i, ky_i)` (N/m, in the operational axes) of the
/// fingers at `positions` (operational frame, 2 to [`MAX_EMULATED_FINGERS`] planar points)
/// that realise `K_o` in its five achievable elements `(Kxx, Kyy, Kpp, Kxp, Kyp)`.
///
/// With three fingers or more the solutions of `B k = K_oo` form an affine set `k_p + N s`
/// (`k_p` the least-norm solution, the columns of `N` an orthonormal basis of the null space of
/// `B`, one dimension for three fingers, three for four); the one returned is the least-norm
/// point of it with every stiffness at least [`STIFFNESS_FLOOR`]` * min(Kxx, Kyy)`: since `k_p`
/// is orthogonal to the null space, `|k|^2 = |k_p|^2 + |s|^2`, a least-distance program in `s`
/// (solved exactly, [`crate::mechanics::nnls`]). Two fingers have four stiffnesses for the five
/// elements: the returned `k` is then the least-squares fit of the row-scaled equations with
/// every stiffness at least the floor (non-negative least squares in `k - floor`), and
/// [`operational_stiffness`] gives the `K_o` it achieves.
///
/// # Errors
/// [`crate::GraspError::Simulation`] for a bad `K_o` (see [`validate_operational_stiffness`]),
/// a grasp of fewer than 2 or more than [`MAX_EMULATED_FINGERS`] planar points, a degenerate
/// grasp (`B` of rank below 5 with three fingers or more), or a `K_o` that needs a negative
/// fingertip stiffness at this grasp.
pub fn rifds(positions: &[Point], k_o: &[[f64; 3]; 3]) -> Result<Vec<[f64; 2]>> {
    let m = validate_operational_stiffness(k_o)?;
    check_grasp(positions, positions.len())?;
    let n = 2 * positions.len();
    let b = stiffness_matrix(positions, Dim::Planar);
    let rhs = [m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(0, 2)], m[(1, 2)]];
    // Row-scaled B padded with zero rows to at least n x n: the solution set of B k = rhs does
    // not change with row scaling, and the padded SVD gives the null space.
    let rows = n.max(5);
    let mut a = DMatrix::<f64>::zeros(rows, n);
    let mut r = DVector::<f64>::zeros(rows);
    for row in 0..5 {
        let norm = (0..n)
            .map(|c| b[(row, c)] * b[(row, c)])
            .sum::<f64>()
            .sqrt();
        if norm == 0.0 {
            return Err(sim_err!("degenerate grasp: row {row} of B is zero"));
        }
        for c in 0..n {
            a[(row, c)] = b[(row, c)] / norm;
        }
        r[row] = rhs[row] / norm;
    }
    let floor = STIFFNESS_FLOOR * m[(0, 0)].min(m[(1, 1)]);
    let pairs = |k: &DVector<f64>| -> Vec<[f64; 2]> {
        (0..n / 2).map(|j| [k[2 * j], k[2 * j + 1]]).collect()
    };
    if n < 5 {
        // Two fingers: the least-squares fit with every stiffness at the floor or above.
        let floors = DVector::from_element(n, floor);
        let y = nnls(&a, &(&r - &a * &floors))?;
        return Ok(pairs(&(y + floors)));
    }
    let svd = a.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Err(sim_err!("SVD of the stiffness mapping failed"));
    };
    let sigma = svd.singular_values;
    let smax = sigma.max();
    let tol = 1e-9 * smax;
    let rank = sigma.iter().filter(|&&s| s > tol).count();
    if rank < 5 {
        return Err(sim_err!(
            "degenerate grasp for stiffness resolution: B has rank {rank} < 5 (contacts \
             aligned?), K_o cannot be resolved"
        ));
    }
    let mut kp = DVector::<f64>::zeros(n);
    let mut null = Vec::new();
    for j in 0..n {
        if sigma[j] > tol {
            let coef = u.column(j).dot(&r) / sigma[j];
            kp += vt.row(j).transpose() * coef;
        } else {
            null.push(vt.row(j).transpose());
        }
    }
    let basis = DMatrix::from_columns(&null);
    let lower = DVector::from_fn(n, |j, _| floor - kp[j]);
    let Some(s) = least_distance(&basis, &lower)? else {
        return Err(not_achievable(positions, &kp));
    };
    Ok(pairs(&(kp + basis * s)))
}

fn not_achievable(positions: &[Point], kp: &DVector<f64>) -> crate::GraspError {
    let pts: Vec<String> = positions
        .iter()
        .map(|p| format!("({:.4}, {:.4})", p[0], p[1]))
        .collect();
    sim_err!(
        "K_o is not achievable with positive diagonal fingertip stiffness at the grasp {}: \
         every solution of B k = K_oo has a negative stiffness (least-norm solution {:?} N/m); \
         the contacts do not spread enough for the requested rotational stiffness",
        pts.join(", "),
        kp.iter()
            .map(|v| (v * 10.0).round() / 10.0)
            .collect::<Vec<_>>()
    )
}

/// Checks a grasp for a hand of `fingers` fingers: as many finite planar positions within
/// [`crate::model::geometry::MAX_COORDINATE`], 2 to [`MAX_EMULATED_FINGERS`] of them.
pub(crate) fn check_grasp(positions: &[Point], fingers: usize) -> Result<()> {
    if positions.len() != fingers || !(2..=MAX_EMULATED_FINGERS).contains(&fingers) {
        return Err(sim_err!(
            "the emulated hand has {fingers} fingers (2 to MAX_EMULATED_FINGERS = \
             {MAX_EMULATED_FINGERS}), the grasp has {} positions",
            positions.len()
        ));
    }
    for (i, p) in positions.iter().enumerate() {
        if p.iter().any(|v| !v.is_finite()) || p[2] != 0.0 {
            return Err(sim_err!(
                "grasp position {i} must be finite and planar (z = 0), got {p:?}"
            ));
        }
        crate::model::geometry::check_coordinates(p, &format!("grasp position {i}")).map_err(
            |e| match e {
                crate::GraspError::InvalidProblem(m) => crate::GraspError::Simulation(m),
                e => e,
            },
        )?;
    }
    Ok(())
}

/// `K_o = G^T K_f G` rebuilt from fingertip stiffnesses (an independent check of [`rifds`]).
pub fn operational_stiffness(positions: &[Point], k_tip: &[[f64; 2]]) -> [[f64; 3]; 3] {
    let g = grasp_matrix(positions, Dim::Planar);
    let kf = nalgebra::DMatrix::from_fn(g.nrows(), g.nrows(), |r, c| {
        if r == c {
            k_tip[r / 2][r % 2]
        } else {
            0.0
        }
    });
    let ko = g.transpose() * kf * &g;
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = ko[(r, c)];
        }
    }
    out
}

/// RIJDS: the joint stiffness `K_joint = J^T K_tip J` of a finger with Jacobian `j` (2x2,
/// fingertip velocity per joint rate, world axes) and fingertip stiffness `k_tip` (2x2,
/// world axes). The controller applies `tau = J^T K_tip (p_d - p)`, whose joint stiffness is
/// this matrix to first order.
pub fn rijds(j: &Matrix2<f64>, k_tip: &Matrix2<f64>) -> Matrix2<f64> {
    j.transpose() * k_tip * j
}
