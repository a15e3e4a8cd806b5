//! Classical grasp quality measures, planar and spatial, with linearized friction
//! cones: force closure, the Ferrari-Canny epsilon of the L1 and L-infinity grasp wrench
//! spaces, the volume of the (L1) grasp wrench space, the smallest singular value of `G`,
//! the volume of the manipulability ellipsoid, the area of the grasp polygon and the
//! distance from the contacts' centroid to an object centre.
//!
//! Start at [`evaluate`]; [`Measure`] documents each definition. The cone edges and wrenches
//! are built by [`wrench`]; the L1 wrench space (the convex hull of every cone-edge wrench of
//! every contact) by the Quickhull of [`hull`]; the L-infinity one (the Minkowski sum of the
//! per-contact hulls, Ferrari and Canny 1992) through its support function in
//! [`minkowski`]. Degenerate wrench sets (zero friction, coplanar contacts, fewer wrenches
//! than dimensions) are detected as flat hulls: epsilon 0, not force closure, volume 0.
//! [`MeasuredTask`] weights measures beside the indices; the search plans it
//! (`crate::search::plan_with_measures`).

pub mod hull;
pub mod minkowski;
pub mod task;
pub mod wrench;

pub use task::{measure_needs_normals, measures_need_normals, MeasuredTask};

use crate::error::{problem_err, GraspError, Result};
use crate::model::geometry::{check_coordinates, cross, norm, Dim, Point, Region};
use crate::model::indices::Direction;
use crate::model::jacobian::grasp_matrix_model;
use crate::model::problem::{ContactModel, Problem};
use crate::progress::{Observer, Progress, Silent};
use hull::{convex_hull, Hull, TOLERANCE_REL};
use rayon::prelude::*;

/// The measures, in their fixed order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// 1 when the origin lies strictly inside the L1 grasp wrench space (by more than the
    /// hull tolerance), else 0.
    ForceClosure,
    /// Radius of the largest origin-centred ball in the L1 grasp wrench space (the convex
    /// hull of every cone-edge wrench); 0 when the origin is not strictly inside.
    EpsilonL1,
    /// The same for the L-infinity space, the Minkowski sum of the per-contact convex hulls
    /// of the cone-edge wrenches (every contact pushes with unit normal force).
    EpsilonLinf,
    /// Volume of the L1 grasp wrench space (3-volume planar, 6-volume spatial); 0 when flat.
    GwsVolume,
    /// The smallest singular value of the grasp Jacobian `G` (docs/model.md section 2, the
    /// problem's contact model, no torque scale): `1 / force_ratio`.
    MinSingular,
    /// Product of the singular values of `G` (3 planar, 6 spatial): the volume of the
    /// manipulability ellipsoid up to the unit ball's volume.
    EllipsoidVolume,
    /// Area of the grasp polygon joining the contacts in finger order (closed): the
    /// shoelace formula in the plane, the norm of the vector area `1/2 sum p_i x p_{i+1}` in
    /// space (the area of a planar polygon in any plane; of its projection on the best plane
    /// for a skew one). 0 for two contacts.
    PolygonArea,
    /// Distance (metres) from the contacts' centroid to the object centre.
    CentroidDistance,
}

/// Every measure, in order.
pub const MEASURES: [Measure; 8] = [
    Measure::ForceClosure,
    Measure::EpsilonL1,
    Measure::EpsilonLinf,
    Measure::GwsVolume,
    Measure::MinSingular,
    Measure::EllipsoidVolume,
    Measure::PolygonArea,
    Measure::CentroidDistance,
];

/// The measures' names, in [`MEASURES`] order.
pub const MEASURE_NAMES: [&str; 8] = [
    "force_closure",
    "epsilon_l1",
    "epsilon_linf",
    "gws_volume",
    "min_singular",
    "ellipsoid_volume",
    "polygon_area",
    "centroid_distance",
];

impl Measure {
    /// The measure's name.
    pub fn name(self) -> &'static str {
        MEASURE_NAMES[self as usize]
    }

    /// The measure named `name`.
    ///
    /// # Errors
    /// [`GraspError::InvalidArgument`] for an unknown name.
    pub fn from_name(name: &str) -> Result<Measure> {
        MEASURE_NAMES
            .iter()
            .position(|&n| n == name)
            .map(|i| MEASURES[i])
            .ok_or_else(|| {
                GraspError::InvalidArgument(format!(
                    "unknown measure {name:?}; known: {}",
                    MEASURE_NAMES.join(", ")
                ))
            })
    }

    /// Whether larger or smaller is better: smaller only for the centroid distance.
    pub fn direction(self) -> Direction {
        match self {
            Measure::CentroidDistance => Direction::Minimize,
            _ => Direction::Maximize,
        }
    }

    /// Whether the measure needs contact normals (the wrench-space measures).
    pub fn needs_normals(self) -> bool {
        matches!(
            self,
            Measure::ForceClosure | Measure::EpsilonL1 | Measure::EpsilonLinf | Measure::GwsVolume
        )
    }
}

/// The parameters of the measures.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureParams {
    /// Friction coefficient `mu >= 0` of the linearized cones.
    pub friction: f64,
    /// Number of cone edges of a spatial contact (>= 3); planar contacts have two.
    pub cone_edges: usize,
    /// The torque scale `s` (1 / metres) of the wrenches `(f, s p x f)`: see
    /// [`characteristic_length`] for the default `1 / L`.
    pub torque_scale: f64,
    /// The object centre of [`Measure::CentroidDistance`] (metres).
    pub centre: Point,
    /// The contact model of `G` (for [`Measure::MinSingular`], [`Measure::EllipsoidVolume`]).
    pub contact: ContactModel,
}

impl Default for MeasureParams {
    fn default() -> Self {
        MeasureParams {
            friction: 0.5,
            cone_edges: 8,
            torque_scale: 1.0,
            centre: [0.0; 3],
            contact: ContactModel::PointFriction,
        }
    }
}

pub use crate::mechanics::cones::{MAX_CONE_EDGES, MAX_FRICTION};

/// Most wrench points (contacts x cone edges) of a spatial L1 wrench hull (force closure,
/// `epsilon_l1`, `gws_volume`): the 6-D Quickhull's workspace grows with about the cube of
/// the point count (3 contacts x 64 edges, 192 points: ~100 MB measured), so more is
/// refused up front by [`check_hull_size`] rather than allocated (~500 MB at this limit).
pub const MAX_HULL_POINTS: usize = 320;

/// Refuses, before any hull is built, a spatial L1 wrench hull of more than
/// [`MAX_HULL_POINTS`] points (`fingers x cone_edges`) for the measures in `which`.
///
/// # Errors
/// [`GraspError::ResourceLimit`] naming `cone_edges`, the finger count and the limit.
pub fn check_hull_size(
    fingers: usize,
    dim: Dim,
    params: &MeasureParams,
    which: &[Measure],
) -> Result<()> {
    let hull = which.iter().any(|m| {
        matches!(
            m,
            Measure::ForceClosure | Measure::EpsilonL1 | Measure::GwsVolume
        )
    });
    let points = fingers.saturating_mul(params.cone_edges);
    if hull && dim == Dim::Spatial && points > MAX_HULL_POINTS {
        return Err(GraspError::ResourceLimit(format!(
            "cone_edges = {} on {fingers} contacts makes a wrench hull of {points} points, more \
             than the limit MAX_HULL_POINTS = {MAX_HULL_POINTS}; use fewer cone edges",
            params.cone_edges
        )));
    }
    Ok(())
}

/// Largest torque scale (1/m) the measures take (`torque_scale`); the default is
/// `1 / characteristic_length`, at most this for any region within
/// [`crate::model::geometry::MAX_COORDINATE`] of the origin beyond 1 nm.
pub const MAX_TORQUE_SCALE: f64 = 1e9;

impl MeasureParams {
    /// Defaults (friction 0.5, 8 cone edges, centre at the origin) with a torque scale.
    pub fn new(torque_scale: f64) -> Self {
        MeasureParams {
            torque_scale,
            ..Default::default()
        }
    }

    /// The same with another friction coefficient.
    #[must_use]
    pub fn friction(mut self, mu: f64) -> Self {
        self.friction = mu;
        self
    }

    /// The same with another number of cone edges.
    #[must_use]
    pub fn cone_edges(mut self, k: usize) -> Self {
        self.cone_edges = k;
        self
    }

    /// The same with another object centre.
    #[must_use]
    pub fn centre(mut self, c: Point) -> Self {
        self.centre = c;
        self
    }

    /// The same with another contact model for `G`.
    #[must_use]
    pub fn contact(mut self, model: ContactModel) -> Self {
        self.contact = model;
        self
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`GraspError::InvalidArgument`] for a negative or non-finite friction, fewer than 3
    /// cone edges, a torque scale that is not finite and positive, or a non-finite centre.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(GraspError::InvalidArgument(m));
        if !self.friction.is_finite() || self.friction < 0.0 || self.friction > MAX_FRICTION {
            return bad(format!(
                "friction must be finite, >= 0 and at most MAX_FRICTION = {MAX_FRICTION:e}, got {:e}",
                self.friction
            ));
        }
        if self.cone_edges < 3 || self.cone_edges > MAX_CONE_EDGES {
            return bad(format!(
                "cone_edges must be between 3 and MAX_CONE_EDGES = {MAX_CONE_EDGES}, got {}",
                self.cone_edges
            ));
        }
        if !self.torque_scale.is_finite()
            || self.torque_scale <= 0.0
            || self.torque_scale > MAX_TORQUE_SCALE
        {
            return bad(format!(
                "torque_scale must be finite, > 0 and at most MAX_TORQUE_SCALE = \
                 {MAX_TORQUE_SCALE:e} (1/m), got {:e}",
                self.torque_scale
            ));
        }
        check_coordinates(&self.centre, "the centre").map_err(|e| match e {
            GraspError::InvalidProblem(m) => GraspError::InvalidArgument(m),
            e => e,
        })?;
        Ok(())
    }
}

/// The characteristic length `L` of a problem: the largest distance from the origin `O_o` to
/// any point of its regions, computed exactly by each region kind ([`Region::farthest`]: a
/// segment's, polyline's or rectangle's farthest point is a vertex or corner; a disc's
/// farthest point from the origin is at distance `sqrt(|c|^2 + r^2 + 2 r |c_plane|)`,
/// `c_plane` the centre's component in the disc's plane; a point set's farthest point). The default torque scale is `1 / L`,
/// which makes a unit force at the farthest point produce at most a unit scaled torque.
/// `L = 0` (every region at the origin) gives 1 m.
pub fn characteristic_length(problem: &Problem) -> f64 {
    let l = problem
        .regions()
        .iter()
        .map(Region::farthest)
        .fold(0.0, f64::max);
    if l > 0.0 {
        l
    } else {
        1.0
    }
}

/// The default torque scale of a problem, `1 / characteristic_length(problem)`.
pub fn default_torque_scale(problem: &Problem) -> f64 {
    1.0 / characteristic_length(problem)
}

/// The wrench-space answers of one grasp.
#[derive(Debug, Clone, Copy, Default)]
struct Wrench {
    closure: f64,
    eps_l1: f64,
    volume: f64,
}

fn l1<const D: usize>(groups: &[Vec<[f64; D]>]) -> Result<Wrench> {
    let pts: Vec<[f64; D]> = groups.iter().flatten().copied().collect();
    let hull = convex_hull(&pts).map_err(|e| GraspError::InvalidProblem(e.to_string()))?;
    Ok(match hull {
        Hull::Flat => Wrench::default(),
        h => {
            let eps = h.inner_radius();
            Wrench {
                closure: if eps > 0.0 { 1.0 } else { 0.0 },
                eps_l1: eps,
                volume: h.volume(),
            }
        }
    })
}

fn linf<const D: usize>(groups: &[Vec<[f64; D]>]) -> Result<f64> {
    let scale = groups
        .iter()
        .flatten()
        .flat_map(|w| w.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        * groups.len() as f64;
    minkowski::epsilon_minkowski(groups, TOLERANCE_REL * scale)
}

/// The measures `which` of one grasp of contacts `pts` (with their inward unit `normals`
/// where the measures or the contact model need them) into `out`, one per measure, in
/// `which`'s order: what [`evaluate`] computes for each grasp, and the search for each
/// candidate of a [`MeasuredTask`].
///
/// # Errors
/// As [`evaluate`] for one grasp.
pub fn grasp_measures(
    pts: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    params: &MeasureParams,
    which: &[Measure],
    out: &mut [f64],
) -> Result<()> {
    let need = |m: Measure| which.contains(&m);
    let mut wrench = None;
    let mut eps_inf = None;
    if let Some(n) = normals {
        let mu = params.friction;
        let s = params.torque_scale;
        let wants_l1 =
            need(Measure::ForceClosure) || need(Measure::EpsilonL1) || need(Measure::GwsVolume);
        match dim {
            Dim::Planar => {
                let g = wrench::planar_groups(pts, n, mu, s);
                if wants_l1 {
                    wrench = Some(l1(&g)?);
                }
                if need(Measure::EpsilonLinf) {
                    eps_inf = Some(linf(&g)?);
                }
            }
            Dim::Spatial => {
                let g = wrench::spatial_groups(pts, n, mu, params.cone_edges, s);
                if wants_l1 {
                    wrench = Some(l1(&g)?);
                }
                if need(Measure::EpsilonLinf) {
                    eps_inf = Some(linf(&g)?);
                }
            }
        }
    }
    let sv = if need(Measure::MinSingular) || need(Measure::EllipsoidVolume) {
        singular_values(pts, normals, dim, params.contact)
    } else {
        Vec::new()
    };
    for (slot, &m) in out.iter_mut().zip(which) {
        *slot = match m {
            Measure::ForceClosure => wrench.map_or(f64::NAN, |w| w.closure),
            Measure::EpsilonL1 => wrench.map_or(f64::NAN, |w| w.eps_l1),
            Measure::GwsVolume => wrench.map_or(f64::NAN, |w| w.volume),
            Measure::EpsilonLinf => eps_inf.unwrap_or(f64::NAN),
            Measure::MinSingular => sv.iter().copied().fold(f64::INFINITY, f64::min),
            Measure::EllipsoidVolume => sv.iter().product(),
            Measure::PolygonArea => polygon_area(pts, dim),
            Measure::CentroidDistance => centroid_distance(pts, &params.centre),
        };
    }
    Ok(())
}

/// The `min(rows, cols)` singular values of `G` under a contact model; values at or below
/// `max(rows, cols) * eps * largest` are rounding noise of a rank-deficient `G` and are 0
/// (the rule of [`crate::model::indices::singular_extremes`]).
pub fn singular_values(
    pts: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    model: ContactModel,
) -> Vec<f64> {
    let g = grasp_matrix_model(pts, normals, dim, model);
    let cut = g.nrows().max(g.ncols()) as f64 * f64::EPSILON;
    let mut s: Vec<f64> = g.singular_values().iter().copied().collect();
    let hi = s.iter().copied().fold(0.0, f64::max);
    for v in &mut s {
        if *v <= cut * hi {
            *v = 0.0;
        }
    }
    s
}

/// The area of the grasp polygon in finger order (see [`Measure::PolygonArea`]).
pub fn polygon_area(pts: &[Point], dim: Dim) -> f64 {
    let nf = pts.len();
    if nf < 3 {
        return 0.0;
    }
    let mut a = [0.0; 3];
    for i in 0..nf {
        let c = cross(&pts[i], &pts[(i + 1) % nf]);
        for k in 0..3 {
            a[k] += c[k];
        }
    }
    match dim {
        Dim::Planar => 0.5 * a[2].abs(),
        Dim::Spatial => 0.5 * norm(&a),
    }
}

/// The distance from the centroid of `pts` to `centre` (see [`Measure::CentroidDistance`]).
pub fn centroid_distance(pts: &[Point], centre: &Point) -> f64 {
    let n = pts.len().max(1) as f64;
    let mut c = [0.0; 3];
    for p in pts {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    norm(&[c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]])
}

/// The measures `which` of `positions.len() / fingers` grasps of `fingers` contacts each,
/// in parallel. `normals` (inward unit normals, one per position) are needed by the
/// wrench-space measures ([`Measure::needs_normals`]). Planar positions and normals have
/// `z = 0`. Returns one vector per measure, in the order of `which`, each with one value per
/// grasp.
///
/// # Errors
/// [`GraspError::InvalidProblem`] when the positions do not split into grasps, fewer than 2
/// fingers, a non-finite position, missing, misshapen, non-unit or non-planar normals;
/// [`GraspError::InvalidArgument`] for bad parameters or an L-infinity epsilon with too
/// many candidate normals ([`minkowski::MAX_CANDIDATES`]).
///
/// # Example
/// ```
/// use graspcore::measures::{evaluate, Measure, MeasureParams};
/// use graspcore::Dim;
/// // three contacts 120 degrees apart on a unit disc, normals to the centre
/// let pos: Vec<[f64; 3]> = (0..3)
///     .map(|k| {
///         let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
///         [a.cos(), a.sin(), 0.0]
///     })
///     .collect();
/// let nrm: Vec<[f64; 3]> = pos.iter().map(|p| [-p[0], -p[1], 0.0]).collect();
/// let frictionless = MeasureParams::new(1.0).friction(0.0);
/// let out = evaluate(&pos, Some(&nrm), 3, Dim::Planar, &frictionless,
///                    &[Measure::ForceClosure], None).unwrap();
/// assert_eq!(out[0], vec![0.0]);
/// let out = evaluate(&pos, Some(&nrm), 3, Dim::Planar, &MeasureParams::new(1.0),
///                    &[Measure::ForceClosure], None).unwrap();
/// assert_eq!(out[0], vec![1.0]);
/// ```
pub fn evaluate(
    positions: &[Point],
    normals: Option<&[Point]>,
    fingers: usize,
    dim: Dim,
    params: &MeasureParams,
    which: &[Measure],
    threads: Option<usize>,
) -> Result<Vec<Vec<f64>>> {
    evaluate_observed(
        positions, normals, fingers, dim, params, which, threads, &Silent,
    )
}

/// Grasps per unit of [`evaluate_observed`]'s parallel work: the observer is asked after each.
pub const MEASURES_CHUNK: usize = 16;

/// [`evaluate`] with an observer, told after every [`MEASURES_CHUNK`] grasps and able to
/// stop the call.
///
/// # Errors
/// As [`evaluate`]; [`GraspError::Interrupted`] when the observer stops it.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_observed(
    positions: &[Point],
    normals: Option<&[Point]>,
    fingers: usize,
    dim: Dim,
    params: &MeasureParams,
    which: &[Measure],
    threads: Option<usize>,
    observer: &dyn Observer,
) -> Result<Vec<Vec<f64>>> {
    params.validate()?;
    check_hull_size(fingers, dim, params, which)?;
    if fingers < 2 {
        return Err(problem_err!(
            "a grasp needs at least 2 contacts, got {fingers}"
        ));
    }
    if !positions.len().is_multiple_of(fingers) {
        return Err(problem_err!(
            "{} contact positions do not split into grasps of {fingers} fingers",
            positions.len()
        ));
    }
    for (i, p) in positions.iter().enumerate() {
        let what = format!(
            "grasp {}, finger {}: the position",
            i / fingers,
            i % fingers
        );
        check_coordinates(p, &what)?;
        if dim == Dim::Planar && p[2] != 0.0 {
            return Err(problem_err!("{what} is not planar (z = {})", p[2]));
        }
    }
    let normals = match normals {
        Some(n) => {
            if n.len() != positions.len() {
                return Err(problem_err!(
                    "{} normals for {} contacts",
                    n.len(),
                    positions.len()
                ));
            }
            if let Some(i) = n.iter().position(|v| {
                let len = norm(v);
                (len - 1.0).abs().is_nan()
                    || (len - 1.0).abs() > 1e-9
                    || (dim == Dim::Planar && v[2] != 0.0)
            }) {
                return Err(problem_err!(
                    "grasp {}, finger {}: the normal is not a unit vector{}",
                    i / fingers,
                    i % fingers,
                    if dim == Dim::Planar {
                        " in the plane"
                    } else {
                        ""
                    }
                ));
            }
            Some(n)
        }
        None if measures_need_normals(which, params.contact) => {
            return Err(problem_err!(
                "the measures {} need a contact normal for every contact",
                which
                    .iter()
                    .filter(|&&m| task::measure_needs_normals(m, params.contact))
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        }
        None => None,
    };
    let grasps = positions.len() / fingers;
    let progress = Progress::new(observer, grasps as u64);
    let parts: Vec<Result<Vec<Vec<f64>>>> = crate::threads::with_threads(threads, || {
        (0..grasps.div_ceil(MEASURES_CHUNK))
            .into_par_iter()
            .map(|c| {
                if progress.stopped() {
                    return Ok(Vec::new());
                }
                let range = c * MEASURES_CHUNK..((c + 1) * MEASURES_CHUNK).min(grasps);
                let n = range.len() as u64;
                let rows = range
                    .map(|g| {
                        let pts = &positions[g * fingers..(g + 1) * fingers];
                        let nrm = normals.map(|n| &n[g * fingers..(g + 1) * fingers]);
                        let mut row = vec![0.0; which.len()];
                        grasp_measures(pts, nrm, dim, params, which, &mut row)?;
                        Ok(row)
                    })
                    .collect::<Result<Vec<_>>>();
                progress.finish(n);
                rows
            })
            .collect()
    })?;
    let mut out = vec![Vec::with_capacity(grasps); which.len()];
    for part in parts {
        for row in part? {
            for (col, v) in out.iter_mut().zip(row) {
                col.push(v);
            }
        }
    }
    if progress.stopped() {
        return Err(GraspError::Interrupted);
    }
    Ok(out)
}
