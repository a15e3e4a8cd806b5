//! The stiffness side of the compliance controller: checking the desired operational
//! stiffness `K_o`, resolving it to fingertip stiffnesses ([`rifds`]) and to joint
//! stiffnesses ([`rijds`]). The internal forces are [`crate::mechanics::internal`]'s.
//!
//! Start with [`rifds`]: with diagonal fingertip stiffness `K_f = diag(kx_1, ky_1, ...)`,
//! `K_o = G^T K_f G` and its five elements that can be non-zero are `K_oo = B K_ff`
//! ([`crate::model::jacobian::stiffness_matrix`]). Three fingers give six unknowns for five
//! equations: one degree of freedom is left, and [`rifds`] takes the least-norm solution on the
//! segment of that line where every stiffness is positive.

use super::sim_err;
use crate::error::Result;
use crate::model::geometry::{Dim, Point};
use crate::model::jacobian::{grasp_matrix, stiffness_matrix};
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector};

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

/// RIFDS: the fingertip stiffnesses `(kx_i, ky_i)` (N/m, in the operational axes) of three
/// fingers at `positions` (operational frame) that realise `K_o` exactly in its five
/// achievable elements `(Kxx, Kyy, Kpp, Kxp, Kyp)`.
///
/// The solutions form a line `k_p + s n` (`k_p` the least-norm solution, `n` spanning the
/// null space of `B`); the one returned is the least-norm point of that line with every
/// stiffness at least [`STIFFNESS_FLOOR`]` * min(Kxx, Kyy)`.
///
/// # Errors
/// [`crate::GraspError::Simulation`] for a bad `K_o` (see [`validate_operational_stiffness`]),
/// a grasp that is not three planar points, a degenerate grasp (`B` of rank below 5), or a
/// `K_o` that needs a negative fingertip stiffness at this grasp.
pub fn rifds(positions: &[Point], k_o: &[[f64; 3]; 3]) -> Result<[[f64; 2]; 3]> {
    let m = validate_operational_stiffness(k_o)?;
    check_grasp(positions)?;
    let b = stiffness_matrix(positions, Dim::Planar);
    let rhs = [m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(0, 2)], m[(1, 2)]];
    // Row-scaled B padded with a zero row to 6x6: the solution set of B k = rhs does not
    // change with row scaling, and the padded SVD gives the null vector.
    let mut a = SMatrix::<f64, 6, 6>::zeros();
    let mut r = SVector::<f64, 6>::zeros();
    for row in 0..5 {
        let norm = (0..6)
            .map(|c| b[(row, c)] * b[(row, c)])
            .sum::<f64>()
            .sqrt();
        if norm == 0.0 {
            return Err(sim_err!("degenerate grasp: row {row} of B is zero"));
        }
        for c in 0..6 {
            a[(row, c)] = b[(row, c)] / norm;
        }
        r[row] = rhs[row] / norm;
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
    let mut kp = SVector::<f64, 6>::zeros();
    let mut null_idx = 0;
    let mut smin = f64::INFINITY;
    for j in 0..6 {
        if sigma[j] > tol {
            let coef = u.column(j).dot(&r) / sigma[j];
            kp += vt.row(j).transpose() * coef;
        }
        if sigma[j] < smin {
            smin = sigma[j];
            null_idx = j;
        }
    }
    let n: SVector<f64, 6> = vt.row(null_idx).transpose();
    let floor = STIFFNESS_FLOOR * m[(0, 0)].min(m[(1, 1)]);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for j in 0..6 {
        if n[j].abs() < 1e-14 {
            if kp[j] < floor {
                return Err(not_achievable(positions, &kp));
            }
        } else {
            let s = (floor - kp[j]) / n[j];
            if n[j] > 0.0 {
                lo = lo.max(s);
            } else {
                hi = hi.min(s);
            }
        }
    }
    if lo > hi {
        return Err(not_achievable(positions, &kp));
    }
    let s = 0.0f64.clamp(lo, hi);
    let k = kp + n * s;
    Ok([[k[0], k[1]], [k[2], k[3]], [k[4], k[5]]])
}

fn not_achievable(positions: &[Point], kp: &SVector<f64, 6>) -> crate::GraspError {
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

pub(crate) fn check_grasp(positions: &[Point]) -> Result<()> {
    if positions.len() != 3 {
        return Err(sim_err!(
            "the emulated hand has 3 fingers, the grasp has {} positions",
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
