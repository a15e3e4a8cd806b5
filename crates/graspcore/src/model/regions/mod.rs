//! Feasible grasp regions (docs/model.md, sections 1 and 5): one file per kind, each behind
//! the one trait [`Kind`], found through the one registry [`KINDS`].
//!
//! A [`Region`] is the set of points one finger may touch, in metres, measured from the
//! object's operational frame. Every kind knows how to check itself, how to place samples on
//! itself for a sampling parameter `n`, their inward normals, its centre and half-extent (the
//! uncertainty index's), a bounding box and its farthest point from the origin (the measures'
//! torque scale). Its [`KindInfo`] names it and its parameters and builds it from a
//! [`Params`]: the binding makes any kind from its name and a dictionary through it, and
//! exports the registry to Python (`graspidx._core.REGION_KINDS`), which reads and writes
//! task files and draws regions by it.
//!
//! `Region` stays an enum of four families, `Segment`, `Polyline`, `Patch` (every kind of
//! surface patch, [`Surface`]) and `Points`, so that code matching on the family compiles
//! whatever kinds are added; a new kind is a file here, a [`Surface`] (or family) variant,
//! one arm of [`with_kind!`] and one entry of [`KINDS`] (CONTRIBUTING.md, "A new region
//! kind"). The kernels read only the sampled points, so the dispatch costs nothing there.

pub mod cylinder;
pub mod patch;
pub mod points;
pub mod polyline;
pub mod segment;

pub use cylinder::CylinderPatch;
pub use patch::{Patch, PatchShape};
pub use points::Reference;
pub use segment::Segment;

use crate::error::{problem_err, GraspError, Result};
use crate::model::space::Point;

/// Most samples one region may have for a sampling parameter (2^26 = 67,108,864; about
/// 5.4 GB of per-sample arrays at [`BYTES_PER_SAMPLE`]). A larger sampling parameter is
/// refused by [`Region::validate`] / [`Region::sample`] with [`GraspError::ResourceLimit`]
/// naming `samples`, before anything is allocated.
pub const MAX_REGION_SAMPLES: usize = 1 << 26;

/// Bytes the sampled problem holds per sample before the search's tables: the position (24),
/// the normal (24), the uncertainty term (8) and the sample array the normals are computed
/// from (24). `Problem::new` refuses sample counts whose total exceeds the memory available.
pub const BYTES_PER_SAMPLE: u64 = 80;

/// What a region is made of, as far as the search order and the pictures care.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// A curve (segment, polyline): sampled in order along it, drawn as a line.
    Curve,
    /// A surface patch: sampled on a grid or rings, visited in the k-d search order.
    Surface,
    /// An explicit point set: visited in the k-d search order.
    Set,
}

impl Form {
    /// `"curve"`, `"surface"` or `"set"`.
    pub fn name(self) -> &'static str {
        match self {
            Form::Curve => "curve",
            Form::Surface => "surface",
            Form::Set => "set",
        }
    }
}

/// The type of one parameter of a region kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A point or vector: the problem's 2 or 3 coordinates, metres (a direction: unitless).
    Point,
    /// A non-empty list of points.
    Points,
    /// A real number.
    Number,
    /// A finite real number > 0 (a length, m).
    Positive,
    /// A non-negative integer.
    Count,
    /// One of a few names.
    Choice(&'static [&'static str]),
}

impl Shape {
    /// `"point"`, `"points"`, `"number"`, `"positive"`, `"count"` or `"choice"`.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Point => "point",
            Shape::Points => "points",
            Shape::Number => "number",
            Shape::Positive => "positive",
            Shape::Count => "count",
            Shape::Choice(_) => "choice",
        }
    }
}

/// One parameter of a region kind: its name (the task-file key and the Python keyword),
/// type, whether it must be given, and its meaning with units.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// The name.
    pub name: &'static str,
    /// The type.
    pub shape: Shape,
    /// Whether it must be given (else it has a default, said in `doc`).
    pub required: bool,
    /// The parameter it is given together with, if any (both or neither).
    pub with: Option<&'static str>,
    /// Its meaning, units and default.
    pub doc: &'static str,
}

/// A region kind as the registry lists it.
#[derive(Debug)]
pub struct KindInfo {
    /// The kind's name (the task files' `kind`).
    pub name: &'static str,
    /// One sentence on what it is and how it is sampled.
    pub doc: &'static str,
    /// Spatial problems only.
    pub spatial_only: bool,
    /// Curve, surface or point set.
    pub form: Form,
    /// Its parameters, in the order task files write them.
    pub params: &'static [Param],
    /// Builds the region from its parameters (not yet validated: [`Region::validate`]).
    pub build: fn(&Params) -> Result<Region>,
}

/// The registry: every region kind, the one list of them.
pub static KINDS: &[&KindInfo] = &[
    &segment::KIND,
    &polyline::KIND,
    &patch::KIND,
    &points::KIND,
    &cylinder::KIND,
];

/// The kind named `name`, if there is one.
pub fn kind_named(name: &str) -> Option<&'static KindInfo> {
    KINDS.iter().copied().find(|k| k.name == name)
}

/// The value of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A point or vector.
    Point(Point),
    /// A list of points.
    Points(Vec<Point>),
    /// A real number.
    Number(f64),
    /// A non-negative integer.
    Count(usize),
    /// One of a kind's names.
    Choice(String),
}

/// The parameters a region is built from, by name (those not given are absent).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params(Vec<(&'static str, Value)>);

impl Params {
    /// No parameters.
    pub fn new() -> Self {
        Params(Vec::new())
    }

    /// Sets parameter `name`.
    #[must_use]
    pub fn with(mut self, name: &'static str, value: Value) -> Self {
        self.set(name, value);
        self
    }

    /// Sets parameter `name`.
    pub fn set(&mut self, name: &'static str, value: Value) {
        self.0.retain(|(n, _)| *n != name);
        self.0.push((name, value));
    }

    fn get(&self, name: &str) -> Option<&Value> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }

    fn required<T>(&self, name: &str, got: Result<Option<T>>) -> Result<T> {
        got?.ok_or_else(|| problem_err!("the region parameter {name} is missing"))
    }

    fn wrong(name: &str, want: &str) -> GraspError {
        problem_err!("the region parameter {name} must be {want}")
    }

    /// The point `name`, if given.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is not a point.
    pub fn opt_point(&self, name: &str) -> Result<Option<Point>> {
        match self.get(name) {
            None => Ok(None),
            Some(Value::Point(p)) => Ok(Some(*p)),
            Some(_) => Err(Self::wrong(name, "a point")),
        }
    }

    /// The point `name`.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is missing or not a point.
    pub fn point(&self, name: &str) -> Result<Point> {
        self.required(name, self.opt_point(name))
    }

    /// The points `name`, if given.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if they are not a list of points.
    pub fn opt_points(&self, name: &str) -> Result<Option<Vec<Point>>> {
        match self.get(name) {
            None => Ok(None),
            Some(Value::Points(p)) => Ok(Some(p.clone())),
            Some(_) => Err(Self::wrong(name, "a list of points")),
        }
    }

    /// The points `name`.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if they are missing or not a list of points.
    pub fn points(&self, name: &str) -> Result<Vec<Point>> {
        self.required(name, self.opt_points(name))
    }

    /// The number `name`, if given.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is not a number.
    pub fn opt_number(&self, name: &str) -> Result<Option<f64>> {
        match self.get(name) {
            None => Ok(None),
            Some(Value::Number(x)) => Ok(Some(*x)),
            Some(Value::Count(k)) => Ok(Some(*k as f64)),
            Some(_) => Err(Self::wrong(name, "a number")),
        }
    }

    /// The number `name`.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is missing or not a number.
    pub fn number(&self, name: &str) -> Result<f64> {
        self.required(name, self.opt_number(name))
    }

    /// The count `name`, if given.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is not a non-negative integer.
    pub fn opt_count(&self, name: &str) -> Result<Option<usize>> {
        match self.get(name) {
            None => Ok(None),
            Some(Value::Count(k)) => Ok(Some(*k)),
            Some(_) => Err(Self::wrong(name, "an integer >= 0")),
        }
    }

    /// The choice `name` among `choices`, `default` if not given.
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] if it is not one of `choices`.
    pub fn choice(
        &self,
        name: &str,
        choices: &[&'static str],
        default: &'static str,
    ) -> Result<&'static str> {
        let given = match self.get(name) {
            None => return Ok(default),
            Some(Value::Choice(s)) => choices.iter().find(|c| **c == s.as_str()),
            Some(_) => None,
        };
        given.copied().ok_or_else(|| {
            let names: Vec<String> = choices.iter().map(|c| format!("\"{c}\"")).collect();
            Self::wrong(name, &names.join(" or "))
        })
    }
}

/// What every region kind knows about itself. The region's [`Region`] methods check the
/// sampling parameter and the sample limit, then ask its kind.
pub trait Kind {
    /// The kind's registry entry.
    fn info(&self) -> &'static KindInfo;
    /// Checks the region's own values for sampling parameter `n >= 1` (finite coordinates,
    /// unit normals, non-degenerate shapes, ...).
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] naming the value.
    fn check(&self, n: usize) -> Result<()>;
    /// How many samples sampling parameter `n` gives (saturating: the limit is checked
    /// against it); by default `n`, a curve's.
    fn sample_count(&self, n: usize) -> usize {
        n
    }
    /// The samples, for a checked region (docs/model.md, section 5).
    fn sample(&self, n: usize) -> Vec<Point>;
    /// The inward unit normal at each of the `samples` (those of sampling parameter `n`),
    /// or `None` where the kind has none.
    fn normals(&self, n: usize, samples: &[Point], planar: bool) -> Option<Vec<Point>>;
    /// The centre `c_i` of the uncertainty index.
    fn centre(&self) -> Point;
    /// The half-extent `h_i`: the largest distance from the centre to a point of the region.
    fn half_extent(&self) -> f64;
    /// An axis-aligned box `(lower, upper)` holding the region.
    fn bounding_box(&self) -> (Point, Point);
    /// The largest distance from the origin `O_o` to a point of the region, exactly.
    fn farthest(&self) -> f64;
}

/// A curve's `n` samples: its centre for `n = 1`, else `at(j, n - 1)` for `j = 0..n`, both
/// ends included.
pub(crate) fn along_curve(
    curve: &impl Kind,
    n: usize,
    at: impl Fn(f64, f64) -> Point,
) -> Vec<Point> {
    if n == 1 {
        vec![curve.centre()]
    } else {
        let last = (n - 1) as f64;
        (0..n).map(|j| at(j as f64, last)).collect()
    }
}

/// A patch of an object's surface (spatial only): one variant per surface kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    /// A flat rectangle or disc ([`Patch`]).
    Flat(Patch),
    /// Part of a cylinder's side ([`CylinderPatch`]).
    Cylinder(CylinderPatch),
}

/// One finger's feasible grasp region.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// A straight segment.
    Segment(Segment),
    /// A polyline through its vertices, sampled evenly by arc length.
    Polyline(Vec<Point>),
    /// A patch of a surface: every surface kind ([`Surface`]).
    Patch(Surface),
    /// An explicit set of candidate points (e.g. sampled from a mesh), with optional
    /// per-point inward normals. Every point is a sample, whatever the sample count.
    Points {
        /// The points.
        points: Vec<Point>,
        /// One unit normal per point, if given.
        normals: Option<Vec<Point>>,
        /// The centre and half-extent of the uncertainty index, if given (a mesh patch:
        /// the surface point it was grown from and its radius); else the centroid and the
        /// largest distance from it.
        reference: Option<Reference>,
    },
}

impl From<Patch> for Region {
    fn from(p: Patch) -> Self {
        Region::Patch(Surface::Flat(p))
    }
}

impl From<Segment> for Region {
    fn from(s: Segment) -> Self {
        Region::Segment(s)
    }
}

/// Runs `$body` with `$k` bound to the region's kind (a `&impl Kind`): the one dispatch from
/// a [`Region`] to its kind's file.
macro_rules! with_kind {
    ($region:expr, |$k:ident| $body:expr) => {
        match $region {
            Region::Segment($k) => $body,
            Region::Polyline(vertices) => {
                let $k = &polyline::Polyline(vertices);
                $body
            }
            Region::Patch(Surface::Flat($k)) => $body,
            Region::Patch(Surface::Cylinder($k)) => $body,
            Region::Points {
                points,
                normals,
                reference,
            } => {
                let $k = &points::PointSet {
                    points,
                    normals: normals.as_deref(),
                    reference: reference.as_ref(),
                };
                $body
            }
        }
    };
}

impl Region {
    /// Builds a region of kind `kind` from its parameters (the registry's constructor; the
    /// region is checked by [`Region::validate`], as every region is).
    ///
    /// # Errors
    /// [`GraspError::InvalidProblem`] for an unknown kind or a missing or mistyped parameter.
    pub fn from_params(kind: &str, params: &Params) -> Result<Region> {
        let info = kind_named(kind).ok_or_else(|| {
            let known: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
            problem_err!("unknown region kind {kind:?} (known: {})", known.join(", "))
        })?;
        (info.build)(params)
    }

    /// The region's kind in the registry.
    pub fn kind(&self) -> &'static KindInfo {
        with_kind!(self, |k| k.info())
    }

    /// Checks that the region is usable with sampling parameter `n`.
    ///
    /// # Errors
    /// [`crate::GraspError::InvalidProblem`] for `n == 0` and for what the kind refuses
    /// (non-finite coordinates, a zero-length segment sampled more than once, a polyline
    /// with fewer than two points or a repeated point, a patch with a zero axis,
    /// non-perpendicular axes or a non-unit normal, a point set that is empty or whose
    /// normals do not match its points, a coordinate beyond
    /// [`crate::model::space::MAX_COORDINATE`]); [`GraspError::ResourceLimit`] for more
    /// than [`MAX_REGION_SAMPLES`] samples.
    pub fn validate(&self, n: usize) -> Result<()> {
        if n == 0 {
            return Err(problem_err!("samples must be at least 1, got 0"));
        }
        let count = self.sample_count(n);
        if count > MAX_REGION_SAMPLES {
            return Err(GraspError::ResourceLimit(format!(
                "samples = {n} gives {count} samples on this region, more than the limit \
                 MAX_REGION_SAMPLES = {MAX_REGION_SAMPLES}"
            )));
        }
        with_kind!(self, |k| k.check(n))
    }

    /// How many samples the region has with sampling parameter `n` (docs/model.md, section 5):
    /// `n` on a segment or polyline, `n^2` on a rectangle, `1 + 3 n (n - 1)` on a disc, and
    /// every point of a point set.
    pub fn sample_count(&self, n: usize) -> usize {
        with_kind!(self, |k| k.sample_count(n))
    }

    /// The sample points (docs/model.md, section 5): for a segment
    /// `start + (end - start) * j / (n - 1)`, both ends included, `n = 1` giving the centre;
    /// a polyline likewise by arc length; a rectangle on an `n x n` grid over its extent
    /// (row-major in `u`, then `v`); a disc at its centre and on `n - 1` rings of `6 k`
    /// points; a point set as given.
    ///
    /// # Errors
    /// As [`Region::validate`].
    pub fn sample(&self, n: usize) -> Result<Vec<Point>> {
        self.validate(n)?;
        Ok(with_kind!(self, |k| k.sample(n)))
    }

    /// The inward unit normal at each of the `n` samples, or `None` where the region has no
    /// normal (a spatial segment or polyline, a point set without normals, a planar segment
    /// or patch whose line or plane passes through the origin).
    ///
    /// # Errors
    /// As [`Region::validate`].
    pub fn normals(&self, n: usize, planar: bool) -> Result<Option<Vec<Point>>> {
        let samples = self.sample(n)?;
        Ok(with_kind!(self, |k| k.normals(n, &samples, planar)))
    }

    /// The centre `c_i` of the region: the midpoint of a segment, the arc-length midpoint of a
    /// polyline, the centre of a patch, a point set's [`Reference`] centre or else its
    /// centroid.
    pub fn centre(&self) -> Point {
        with_kind!(self, |k| k.centre())
    }

    /// The half-extent `h_i`: the largest distance from the centre to a point of the region
    /// (a point set's [`Reference`] half-extent where it has one).
    pub fn half_extent(&self) -> f64 {
        with_kind!(self, |k| k.half_extent())
    }

    /// An axis-aligned bounding box `(lower, upper)` of the region.
    pub fn bounding_box(&self) -> (Point, Point) {
        with_kind!(self, |k| k.bounding_box())
    }

    /// The largest distance from the origin `O_o` to a point of the region, computed exactly
    /// per kind (the measures' characteristic length).
    pub fn farthest(&self) -> f64 {
        with_kind!(self, |k| k.farthest())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_listed_once_and_builds_from_its_parameters() {
        let mut names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), KINDS.len());
        let seg = Params::new()
            .with("start", Value::Point([0.0, 0.0, 0.0]))
            .with("end", Value::Point([1.0, 0.0, 0.0]));
        let r = Region::from_params("segment", &seg).unwrap();
        assert_eq!(r.kind().name, "segment");
        assert!(Region::from_params("blob", &seg).is_err());
        assert!(Region::from_params("patch", &seg).is_err());
    }
}
