//! Internal forces, the emulator's way (seed eqs. 22-25; docs/mujoco.md, "Internal forces"): the
//! least-norm force in the null space of `G^T` that keeps every contact inside its friction
//! cone, with a minimum normal force, under every expected load. One rule for every grasp of
//! point contacts with friction, planar or spatial: the emulator's three planar contacts
//! ([`internal_forces`]) and the executions of planned grasps (`graspidx.execution`, through
//! [`size_internal_forces`]).
//!
//! The program `min |x|` subject to `A x >= b` (`x` the coordinates of the force in an
//! orthonormal basis of the null space, so `|x|` is the force's norm) is a least-distance
//! program, solved exactly by Lawson and Hanson's reduction to non-negative least squares
//! ([`nnls`]; *Solving Least Squares Problems*, 1974, chapters 23 and 25). Spatial cones are
//! the inscribed `cone_edges`-gon of the cone, with the tangents of
//! [`crate::measures::wrench::tangents`]; planar cones are their two edges.

use super::sim_err;
use crate::error::{GraspError, Result};
use crate::measures::wrench::tangents;
use crate::measures::{MAX_CONE_EDGES, MAX_FRICTION};
use crate::model::geometry::{check_coordinates, Dim, Point};
use crate::model::jacobian::grasp_matrix;
use crate::model::problem::MAX_FINGERS;
use nalgebra::{DMatrix, DVector};

/// A singular value of `G` at or below this fraction of the largest counts as zero when the
/// null space of `G^T` is formed (the internal forces' degrees of freedom).
pub const NULL_SPACE_CUTOFF: f64 = 1e-9;

/// How internal forces are sized by [`internal_forces`] and [`size_internal_forces`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalForceSpec {
    /// Fingertip friction coefficient.
    pub mu: f64,
    /// Safety factor on `mu`: contacts are planned to use at most `1 / cone_safety` of their
    /// friction cone under the expected load.
    pub cone_safety: f64,
    /// Smallest planned normal force, N.
    pub min_normal_force: f64,
}

/// A contact as the planner of internal forces sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactFrame {
    /// Contact position, operational frame, m.
    pub position: [f64; 2],
    /// Inward unit normal (from the finger into the object), operational axes.
    pub normal: [f64; 2],
}

/// Which constraints the internal forces of [`size_internal_forces`] satisfy: the first of
/// these that some internal force can meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InternalForceSizing {
    /// Inside `mu / cone_safety` of every friction cone (the emulator's rule).
    Cone,
    /// Inside the whole friction cone (`cone_safety` taken as 1).
    WholeCone,
    /// The minimum normal force alone, friction left out.
    NormalOnly,
    /// No internal force meets even that (or the grasp has none): zero.
    Zero,
}

impl InternalForceSizing {
    /// The name Python sees: `"cone"`, `"cone_full"`, `"normal_only"` or `"none"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cone => "cone",
            Self::WholeCone => "cone_full",
            Self::NormalOnly => "normal_only",
            Self::Zero => "none",
        }
    }
}

/// Contacts of point contacts with friction for [`size_internal_forces`].
#[derive(Debug, Clone, Copy)]
pub struct InternalForceProblem<'a> {
    /// Planar (`z` ignored) or spatial.
    pub dim: Dim,
    /// Contact positions, m (the object's frame).
    pub positions: &'a [Point],
    /// Inward unit normals, one per contact.
    pub inward: &'a [Point],
    /// Load cases: each the forces (N) the task adds at every contact.
    pub loads: &'a [Vec<Point>],
    /// Sides of the polygon inscribed in each spatial cone (3 to 64; unused in the plane).
    pub cone_edges: usize,
}

/// Most load cases [`size_internal_forces`] takes: each adds `nf (1 + cone_edges)`
/// constraints to the program.
pub const MAX_LOAD_CASES: usize = 64;

fn argument(msg: String) -> GraspError {
    GraspError::InvalidArgument(msg)
}

impl InternalForceProblem<'_> {
    fn validate(&self, spec: &InternalForceSpec) -> Result<()> {
        let nf = self.positions.len();
        if nf == 0 || nf > MAX_FINGERS {
            return Err(argument(format!(
                "positions must hold 1 to MAX_FINGERS = {MAX_FINGERS} contacts, got {nf}"
            )));
        }
        if self.inward.len() != nf {
            return Err(argument(format!(
                "inward must hold one normal per contact ({nf}), got {}",
                self.inward.len()
            )));
        }
        let d = self.dim.coords();
        for (i, (p, n)) in self.positions.iter().zip(self.inward).enumerate() {
            check_coordinates(p, &format!("positions[{i}]"))?;
            check_coordinates(n, &format!("inward[{i}]"))?;
            let len = n[..d].iter().map(|x| x * x).sum::<f64>().sqrt();
            if (len - 1.0).abs() > 1e-6 {
                return Err(argument(format!(
                    "inward[{i}] must be a unit vector, got length {len}"
                )));
            }
        }
        if self.loads.is_empty() || self.loads.len() > MAX_LOAD_CASES {
            return Err(argument(format!(
                "loads must hold 1 to MAX_LOAD_CASES = {MAX_LOAD_CASES} load cases (zeros for \
                 no load), got {}",
                self.loads.len()
            )));
        }
        for (l, load) in self.loads.iter().enumerate() {
            if load.len() != nf {
                return Err(argument(format!(
                    "loads[{l}] must hold one force per contact ({nf}), got {}",
                    load.len()
                )));
            }
            if let Some(i) = load.iter().position(|f| f.iter().any(|v| !v.is_finite())) {
                return Err(argument(format!(
                    "loads[{l}][{i}] must be finite, got {:?}",
                    &load[i][..d]
                )));
            }
        }
        if self.dim == Dim::Spatial && !(3..=MAX_CONE_EDGES).contains(&self.cone_edges) {
            return Err(argument(format!(
                "cone_edges must be between 3 and MAX_CONE_EDGES = {MAX_CONE_EDGES}, got {}",
                self.cone_edges
            )));
        }
        for (name, v, least, most) in [
            ("mu", spec.mu, 0.0, MAX_FRICTION),
            ("cone_safety", spec.cone_safety, 1.0, f64::MAX),
            ("min_normal_force", spec.min_normal_force, 0.0, f64::MAX),
        ] {
            if !(v.is_finite() && v >= least && v <= most) {
                return Err(argument(format!(
                    "{name} must be a finite number >= {least}{}, got {v}",
                    if most < f64::MAX {
                        format!(" and <= {most:e}")
                    } else {
                        String::new()
                    }
                )));
            }
        }
        Ok(())
    }

    /// A power of two near the largest load and the minimum normal force (1 if all are 0).
    /// The program is positively homogeneous in them: it is solved for the scaled values and
    /// its answer scaled back, exactly, so its tolerances are relative and no square
    /// overflows.
    fn scale(&self, min_normal_force: f64) -> f64 {
        let top = self
            .loads
            .iter()
            .flatten()
            .flatten()
            .fold(min_normal_force, |m, v| m.max(v.abs()));
        if top > 0.0 {
            // Normal powers of two only: 2^-1022 to 2^1023.
            2f64.powi((top.log2().ceil() as i32).clamp(-1022, 1023))
        } else {
            1.0
        }
    }

    /// An orthonormal basis (columns) of the null space of `G^T`: the eigenvectors of
    /// `G G^T` of its smallest eigenvalues, as many as `G` has singular values at or below
    /// [`NULL_SPACE_CUTOFF`] of the largest (counted from `G` itself, whose small singular
    /// values are accurate where those of `G G^T` are not).
    fn null_space(&self) -> DMatrix<f64> {
        let g = grasp_matrix(self.positions, self.dim);
        let sv = g.clone().svd(false, false).singular_values;
        let top = sv.iter().copied().fold(0.0, f64::max);
        let rank = sv.iter().filter(|&&s| s > NULL_SPACE_CUTOFF * top).count();
        let m = g.nrows();
        let eig = (&g * g.transpose()).symmetric_eigen();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        DMatrix::from_fn(m, m - rank, |r, c| eig.eigenvectors[(r, order[c])])
    }

    /// The constraints `A x >= b` on the null-space coordinates `x`: for every load case and
    /// contact, the minimum normal force and (with `mu_d`) the cone of `mu_d`.
    fn constraints(
        &self,
        basis: &DMatrix<f64>,
        mu_d: Option<f64>,
        min_normal_force: f64,
        scale: f64,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let d = self.dim.coords();
        let min_normal_force = min_normal_force / scale;
        let mut rows: Vec<DVector<f64>> = Vec::new();
        let mut bounds = Vec::new();
        for load in self.loads {
            for (i, n) in self.inward.iter().enumerate() {
                let mut dirs: Vec<(Point, f64)> = vec![(*n, min_normal_force)];
                if let Some(mu_d) = mu_d {
                    if self.dim == Dim::Planar {
                        let t = [-n[1], n[0], 0.0];
                        for s in [-1.0, 1.0] {
                            dirs.push(([mu_d * n[0] + s * t[0], mu_d * n[1] + s * t[1], 0.0], 0.0));
                        }
                    } else {
                        let (t1, t2) = tangents(n);
                        let c = (std::f64::consts::PI / self.cone_edges as f64).cos();
                        for j in 0..self.cone_edges {
                            let phi =
                                2.0 * std::f64::consts::PI * j as f64 / self.cone_edges as f64;
                            let (sp, cp) = phi.sin_cos();
                            let t: Point = std::array::from_fn(|a| cp * t1[a] + sp * t2[a]);
                            dirs.push((std::array::from_fn(|a| mu_d * c * n[a] - t[a]), 0.0));
                        }
                    }
                }
                for (dir, bound) in dirs {
                    let row = DVector::from_fn(basis.ncols(), |k, _| {
                        (0..d).map(|a| basis[(d * i + a, k)] * dir[a]).sum()
                    });
                    let along: f64 = (0..d).map(|a| dir[a] * (load[i][a] / scale)).sum();
                    rows.push(row);
                    bounds.push(bound - along);
                }
            }
        }
        let a = DMatrix::from_fn(rows.len(), basis.ncols(), |r, c| rows[r][c]);
        (a, DVector::from_vec(bounds))
    }

    /// The least-norm internal force keeping every contact inside its cone of `mu_d` (or, with
    /// `None`, with the minimum normal force alone), or `None` when no internal force does.
    fn least_norm(
        &self,
        basis: &DMatrix<f64>,
        mu_d: Option<f64>,
        min_normal_force: f64,
    ) -> Result<Option<Vec<Point>>> {
        let scale = self.scale(min_normal_force);
        let (a, b) = self.constraints(basis, mu_d, min_normal_force, scale);
        let Some(x) = least_distance(&a, &b)? else {
            return Ok(None);
        };
        let f = basis * x * scale;
        let d = self.dim.coords();
        Ok(Some(
            (0..self.positions.len())
                .map(|i| std::array::from_fn(|a| if a < d { f[d * i + a] } else { 0.0 }))
                .collect(),
        ))
    }
}

/// Internal forces (N, the force of each finger on the object, `G^T f = 0`) for contacts
/// of any number and dimension, and which constraints they meet: the least-norm force inside
/// `mu / cone_safety` of every cone ([`InternalForceSizing::Cone`]); where none is, inside
/// the whole cone; then with the minimum normal force alone; else zero. With `mu = 0` the
/// cones are left out from the start.
///
/// # Errors
/// [`GraspError::InvalidProblem`] for a position or normal beyond
/// [`crate::model::geometry::MAX_COORDINATE`] or not finite;
/// [`GraspError::InvalidArgument`] naming the argument for mismatched lengths, more than
/// [`MAX_FINGERS`] contacts or [`MAX_LOAD_CASES`] load cases, non-finite loads, normals that
/// are not unit vectors, `cone_edges` outside 3 to [`MAX_CONE_EDGES`] (spatial), `mu` outside
/// 0 to [`MAX_FRICTION`], `min_normal_force` below 0 or `cone_safety` below 1;
/// [`GraspError::Simulation`] if the solver does not converge (a bound on its steps; not
/// seen in practice).
pub fn size_internal_forces(
    problem: &InternalForceProblem<'_>,
    spec: &InternalForceSpec,
) -> Result<(Vec<Point>, InternalForceSizing)> {
    problem.validate(spec)?;
    let zero = vec![[0.0; 3]; problem.positions.len()];
    let basis = problem.null_space();
    if basis.ncols() == 0 {
        return Ok((zero, InternalForceSizing::Zero));
    }
    let mut attempts = Vec::new();
    if spec.mu > 0.0 {
        attempts.push((InternalForceSizing::Cone, Some(spec.mu / spec.cone_safety)));
        attempts.push((InternalForceSizing::WholeCone, Some(spec.mu)));
    }
    attempts.push((InternalForceSizing::NormalOnly, None));
    for (sizing, mu_d) in attempts {
        if let Some(f) = problem.least_norm(&basis, mu_d, spec.min_normal_force)? {
            return Ok((f, sizing));
        }
    }
    Ok((zero, InternalForceSizing::Zero))
}

/// Internal forces `f_int,i` (N, operational axes, force of finger `i` on the object) that sum
/// to zero in `x` and in `y` (seed eqs. 22-25) and in moment, sized so that every contact stays
/// inside `mu / cone_safety` of its friction cone with at least `min_normal_force` of normal
/// force under each of the `loads` (fingertip load forces, N, one `[f; 3]` per load case):
/// [`size_internal_forces`]'s first rule, without its fallbacks.
///
/// # Errors
/// [`crate::GraspError::Simulation`] if no internal force satisfies the constraints (the
/// friction is too low for this grasp and load) or the settings are out of range.
pub fn internal_forces(
    contacts: &[ContactFrame; 3],
    loads: &[[[f64; 2]; 3]],
    spec: &InternalForceSpec,
) -> Result<[[f64; 2]; 3]> {
    let planar = |v: [f64; 2]| [v[0], v[1], 0.0];
    let positions: Vec<Point> = contacts.iter().map(|c| planar(c.position)).collect();
    let inward: Vec<Point> = contacts.iter().map(|c| planar(c.normal)).collect();
    let loads: Vec<Vec<Point>> = loads
        .iter()
        .map(|l| l.iter().map(|f| planar(*f)).collect())
        .collect();
    let problem = InternalForceProblem {
        dim: Dim::Planar,
        positions: &positions,
        inward: &inward,
        loads: &loads,
        cone_edges: 8,
    };
    problem
        .validate(spec)
        .map_err(|e| sim_err!("internal forces: {e}"))?;
    let basis = problem.null_space();
    let found = problem.least_norm(
        &basis,
        Some(spec.mu / spec.cone_safety),
        spec.min_normal_force,
    )?;
    let Some(f) = found else {
        return Err(sim_err!(
            "no internal force keeps every contact inside its friction cone (mu = {}, safety \
             {}) with at least {} N of normal force under the task load: the grasp needs more \
             friction",
            spec.mu,
            spec.cone_safety,
            spec.min_normal_force
        ));
    };
    Ok(std::array::from_fn(|j| [f[j][0], f[j][1]]))
}

/// `argmin |x|` subject to `a x >= b`, or `None` when the constraints are infeasible
/// (Lawson and Hanson's least-distance program: `u = nnls([a^T; b^T], e_last)`, `r = E u -
/// e_last`, `x = -r[..d] / r[d]`). The answer is checked against the constraints.
fn least_distance(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<Option<DVector<f64>>> {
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
        return Err(argument(format!(
            "nnls: b must have the {m} entries of a's rows, got {}",
            b.len()
        )));
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(argument("nnls: a and b must be finite".into()));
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
                return Err(sim_err!(
                    "the internal-force solver did not converge in {limit} steps"
                ));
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

    const SPEC: InternalForceSpec = InternalForceSpec {
        mu: 0.5,
        cone_safety: 2.0,
        min_normal_force: 0.5,
    };
    const ACROSS_X: [Point; 2] = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    const FACING: [Point; 2] = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];

    /// Two spatial contacts under one zero load case.
    fn two_contacts<'a>(inward: &'a [Point], loads: &'a [Vec<Point>]) -> InternalForceProblem<'a> {
        InternalForceProblem {
            dim: Dim::Spatial,
            positions: &ACROSS_X,
            inward,
            loads,
            cone_edges: 8,
        }
    }

    #[test]
    fn two_fingers_squeeze_along_their_line() {
        // Two spatial contacts facing each other across x: the least-norm squeeze is the
        // minimum normal force along the line, friction not needed.
        let loads = vec![vec![[0.0; 3]; 2]];
        let (f, sizing) = size_internal_forces(&two_contacts(&FACING, &loads), &SPEC).unwrap();
        assert_eq!(sizing, InternalForceSizing::Cone);
        for (got, want) in f.iter().flatten().zip([0.5, 0.0, 0.0, -0.5, 0.0, 0.0]) {
            assert!((got - want).abs() < 1e-12, "{f:?}");
        }
    }

    #[test]
    fn bad_arguments_are_named() {
        let loads = vec![vec![[0.0; 3]; 2]];
        let long = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        let e = size_internal_forces(&two_contacts(&long, &loads), &SPEC).unwrap_err();
        assert!(
            e.to_string().contains("inward[1] must be a unit vector"),
            "{e}"
        );
        let few_edges = InternalForceProblem {
            cone_edges: 2,
            ..two_contacts(&FACING, &loads)
        };
        let e = size_internal_forces(&few_edges, &SPEC).unwrap_err();
        assert!(e.to_string().contains("cone_edges"), "{e}");
        let unsafe_cone = InternalForceSpec {
            cone_safety: 0.5,
            ..SPEC
        };
        let e = size_internal_forces(&two_contacts(&FACING, &loads), &unsafe_cone).unwrap_err();
        assert!(e.to_string().contains("cone_safety"), "{e}");
    }
}
