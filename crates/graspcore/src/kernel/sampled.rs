//! The problem sampled once ([`Sampled`]): every sample's position, normal and uncertainty
//! term, the pairs of fingers whose contacts may coincide, and the candidates' digits
//! (per-finger sample indices, [`each_digits`]).

use crate::error::Result;
use crate::kernel::blocks::Blocks;
use crate::kernel::order::SearchOrder;
use crate::model::contact::ContactModel;
use crate::model::geometry::{distance, Dim, Form, Point};
use crate::model::indices::uncertainty_term;
use crate::model::problem::{Problem, MAX_FINGERS};

/// Two contacts closer than this (metres) coincide: the candidate is excluded.
pub const COINCIDENCE_TOLERANCE: f64 = 1e-12;

/// The relative margin on a [`Sampled::spread`] distance for its rounding, where it serves
/// as the radius of the vertex-angle intervals (`r * (1 + RADIUS_MARGIN)`).
pub(crate) const RADIUS_MARGIN: f64 = 1e-12;

/// The problem sampled once: what each sample contributes to every candidate.
#[derive(Debug, Clone)]
pub struct Sampled {
    pub(crate) dim: Dim,
    pub(crate) contact: ContactModel,
    pub(crate) counts: Vec<usize>,
    pub(crate) points: Vec<Vec<Point>>,
    pub(crate) normals: Option<Vec<Vec<Point>>>,
    pub(crate) uncertainty: Vec<Vec<f64>>,
    pub(crate) close_pairs: Vec<(usize, usize)>,
    /// The order the search visits each finger's samples in: `points`, `normals` and
    /// `uncertainty` are stored in it, sample indices and flat indices at this type's
    /// boundary ([`Sampled::decode`], [`Sampled::user_index`], ...) are the user's.
    pub(crate) order: SearchOrder,
    /// The per-sample blocks of `G` and `B`, built once when first needed (the kernel and
    /// both passes' cell bounds share them).
    pub(crate) blocks: std::sync::OnceLock<Blocks>,
}

fn boxes_near(a: &(Point, Point), b: &(Point, Point), tol: f64) -> bool {
    (0..3).all(|k| a.0[k] <= b.1[k] + tol && b.0[k] <= a.1[k] + tol)
}

impl Sampled {
    /// Samples every region and precomputes the per-sample uncertainty terms.
    ///
    /// # Errors
    /// As [`crate::model::geometry::Region::sample`].
    pub fn new(problem: &Problem) -> Result<Self> {
        let mut points = Vec::with_capacity(problem.fingers());
        let mut uncertainty: Vec<Vec<f64>> = Vec::with_capacity(problem.fingers());
        let planar = problem.dim() == Dim::Planar;
        let mut normals = Vec::new();
        for (i, (region, &n)) in problem.regions().iter().zip(problem.samples()).enumerate() {
            let pts = region.sample(n)?;
            if problem.contact().needs_normals() {
                normals.push(region.normals(n, planar)?.ok_or_else(|| {
                    crate::error::problem_err!("region {i} has no contact normals")
                })?);
            }
            let (c, h) = (region.centre(), region.half_extent());
            uncertainty.push(
                pts.iter()
                    .map(|p| uncertainty_term(p, &c, h, problem.uncertainty()))
                    .collect(),
            );
            points.push(pts);
        }
        // Point sets and surface patches in the search order (curves keep theirs).
        let mut order = SearchOrder::identity(problem.fingers());
        for (f, region) in problem.regions().iter().enumerate() {
            if region.kind().form == Form::Curve {
                continue;
            }
            if let Some(perm) = order.reorder(f, &points[f]) {
                let permute = |v: &mut Vec<Point>| *v = perm.iter().map(|&u| v[u]).collect();
                permute(&mut points[f]);
                if let Some(ns) = normals.get_mut(f) {
                    permute(ns);
                }
                uncertainty[f] = perm.iter().map(|&u| uncertainty[f][u]).collect();
            }
        }
        // Only regions whose bounding boxes touch can produce coinciding contacts.
        let boxes: Vec<_> = problem.regions().iter().map(|r| r.bounding_box()).collect();
        let mut close_pairs = Vec::new();
        for a in 0..boxes.len() {
            for b in a + 1..boxes.len() {
                if boxes_near(&boxes[a], &boxes[b], COINCIDENCE_TOLERANCE) {
                    close_pairs.push((a, b));
                }
            }
        }
        Ok(Sampled {
            dim: problem.dim(),
            contact: problem.contact(),
            counts: problem.sample_counts(),
            points,
            normals: problem.contact().needs_normals().then_some(normals),
            uncertainty,
            close_pairs,
            order,
            blocks: std::sync::OnceLock::new(),
        })
    }

    /// The per-sample blocks of `G` and `B` ([`Blocks`]), built on the first call.
    pub(crate) fn blocks(&self) -> &Blocks {
        self.blocks.get_or_init(|| {
            Blocks::new(
                self.dim,
                self.contact,
                &self.counts,
                &self.points,
                self.normals.as_deref(),
            )
        })
    }

    /// Number of fingers.
    pub fn fingers(&self) -> usize {
        self.counts.len()
    }

    /// Samples per finger.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// Planar or spatial.
    pub fn dim(&self) -> Dim {
        self.dim
    }

    /// Writes the digits (per-finger sample indices in the search order) of the user's flat
    /// candidate `index` (finger 1 slowest) into `digits`.
    #[inline]
    pub fn decode(&self, mut index: u64, digits: &mut [usize]) {
        for f in (0..self.counts.len()).rev() {
            let n = self.counts[f] as u64;
            digits[f] = self.order.search(f, (index % n) as usize);
            index /= n;
        }
    }

    /// Steps `digits` to the candidate of the next flat index (the user's order).
    #[inline]
    pub fn advance(&self, digits: &mut [usize]) {
        for f in (0..self.counts.len()).rev() {
            let u = self.order.user(f, digits[f]) + 1;
            if u < self.counts[f] {
                digits[f] = self.order.search(f, u);
                return;
            }
            digits[f] = self.order.search(f, 0);
        }
    }

    /// The user's flat index of the candidate with these digits (finger 1 slowest).
    #[inline]
    pub fn user_index(&self, digits: &[usize]) -> u64 {
        digits
            .iter()
            .zip(&self.counts)
            .enumerate()
            .fold(0, |acc, (f, (&d, &n))| {
                acc * n as u64 + self.order.user(f, d) as u64
            })
    }

    /// The user's per-finger sample indices of the candidate with these digits.
    pub fn user_samples(&self, digits: &[usize]) -> Vec<usize> {
        digits
            .iter()
            .enumerate()
            .map(|(f, &d)| self.order.user(f, d))
            .collect()
    }

    /// Contact positions of the candidate with these sample indices.
    pub fn positions(&self, digits: &[usize]) -> Vec<Point> {
        digits
            .iter()
            .enumerate()
            .map(|(f, &d)| self.points[f][d])
            .collect()
    }

    /// The middle sample of finger `f`'s samples `range` (non-empty) and their largest
    /// distance from it: the cells' and the rows' position radii.
    #[inline]
    pub(crate) fn spread(&self, f: usize, range: std::ops::Range<usize>) -> (usize, f64) {
        let pts = &self.points[f];
        let mid = range.start + (range.end - range.start) / 2;
        let r = range.fold(0.0f64, |r, j| r.max(distance(&pts[j], &pts[mid])));
        (mid, r)
    }

    /// Whether candidate `digits` (search order) has coinciding contacts (it is excluded).
    #[inline]
    pub(crate) fn coincide_at(&self, digits: &[usize]) -> bool {
        let mut p = [[0.0; 3]; MAX_FINGERS];
        for (f, &d) in digits.iter().enumerate() {
            p[f] = self.points[f][d];
        }
        self.coincide(&p[..digits.len()])
    }

    #[inline]
    pub(crate) fn coincide(&self, p: &[Point]) -> bool {
        self.close_pairs
            .iter()
            .any(|&(a, b)| distance(&p[a], &p[b]) < COINCIDENCE_TOLERANCE)
    }
}
/// Calls `f(digits)` for every `digits` with `lo[i] <= digits[i] < hi[i]` (all ranges
/// non-empty, at most [`MAX_FINGERS`] of them), the last index fastest.
pub(crate) fn each_digits(lo: &[usize], hi: &[usize], mut f: impl FnMut(&[usize])) {
    let nf = lo.len();
    let mut d = [0usize; MAX_FINGERS];
    d[..nf].copy_from_slice(lo);
    loop {
        f(&d[..nf]);
        let mut k = nf;
        loop {
            if k == 0 {
                return;
            }
            k -= 1;
            d[k] += 1;
            if d[k] < hi[k] {
                break;
            }
            d[k] = lo[k];
        }
    }
}
