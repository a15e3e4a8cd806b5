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
//! [`super::cones::tangents`]; planar cones are their two edges.

use super::cones::{tangents, MAX_CONE_EDGES, MAX_FRICTION};
use super::nnls::least_distance;
use crate::error::{GraspError, Result};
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
/// force under each of the `loads` (fingertip load forces, N, one `[fx, fy]` per contact and
/// load case), for planar contacts of any number: [`size_internal_forces`]'s first rule,
/// without its fallbacks.
///
/// # Errors
/// [`crate::GraspError::Simulation`] if no internal force satisfies the constraints (the
/// friction is too low for this grasp and load) or the settings are out of range.
pub fn internal_forces(
    contacts: &[ContactFrame],
    loads: &[Vec<[f64; 2]>],
    spec: &InternalForceSpec,
) -> Result<Vec<[f64; 2]>> {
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
        .map_err(|e| GraspError::Simulation(format!("internal forces: {e}")))?;
    let basis = problem.null_space();
    let found = problem.least_norm(
        &basis,
        Some(spec.mu / spec.cone_safety),
        spec.min_normal_force,
    )?;
    let Some(f) = found else {
        return Err(GraspError::Simulation(format!(
            "no internal force keeps every contact inside its friction cone (mu = {}, safety \
             {}) with at least {} N of normal force under the task load: the grasp needs more \
             friction",
            spec.mu, spec.cone_safety, spec.min_normal_force
        )));
    };
    Ok(f.iter().map(|v| [v[0], v[1]]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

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
