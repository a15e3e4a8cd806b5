//! Terms of a task beyond the five indices, in the one search engine: classical measures
//! weighted in the composite and the force-closure requirement of a [`MeasuredTask`].
//!
//! Start at [`Terms`]. A task with terms is searched by the same passes as any other
//! (`driver.rs`, `pass1.rs`, `pass2.rs`), through [`WithTerms`], a kernel that evaluates the
//! measures where the passes need a candidate exactly:
//! * pass 1's bounds of the indices are taken over the kept candidates (force closure when
//!   required): [`WithTerms`] leaves the others out of every exact inclusion, and a cell the
//!   pruned pass skips cannot move the bounds whatever its candidates' closure;
//! * the measures have no certified bounds over a cell, so their bounds come from every
//!   candidate ([`measure_bounds`], parallel chunks), with the excluded and
//!   not-force-closure counts;
//! * pass 2's composite is `min(index part, measure part)`: the index part bounds it from
//!   above, so every cell and candidate the index bounds put below the threshold is skipped
//!   as for a task of indices alone, and [`WithTerms`] evaluates the measures of the others
//!   only. The plan is exact: the same as evaluating every candidate.
//!
//! The measures are normalized over the kept candidates and weighted by the indices' one
//! power rule ([`Scorer::power`]).

use crate::error::{problem_err, GraspError, Result};
use crate::kernel::candidates::{include_each, Kernel, Scored};
use crate::kernel::sampled::Sampled;
use crate::measures::task::NM;
use crate::measures::{
    grasp_measures, measures_need_normals, Measure, MeasureParams, MeasuredTask,
};
use crate::model::composite::{Bounds, Scorer, Term};
use crate::model::geometry::{norm, Dim, Point};
use crate::model::indices::{Raw, N_INDICES};
use crate::model::problem::{Problem, MAX_FINGERS};
use crate::progress::Progress;
use crate::search::work::{chunk_range, chunks};
use rayon::prelude::*;
use std::sync::Mutex;

/// Pass 1's summary of a set of candidates: the bounds of the indices and measures over the
/// kept ones (scored, and force closure when required) and the counts. Merges exactly, in
/// any order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredBounds {
    /// Raw-index bounds over the kept candidates' finite values.
    pub bounds: Bounds,
    /// Per-measure minimum over the kept candidates' finite values ([`MEASURES`] order;
    /// `+inf` when none, and for a measure not evaluated).
    pub measure_min: [f64; NM],
    /// Per-measure maximum (`-inf` when none).
    pub measure_max: [f64; NM],
    /// Candidates excluded for coinciding contacts.
    pub excluded: u64,
    /// Scored candidates left out because they are not force closure.
    pub not_force_closure: u64,
}

impl Default for MeasuredBounds {
    fn default() -> Self {
        MeasuredBounds {
            bounds: Bounds::default(),
            measure_min: [f64::INFINITY; NM],
            measure_max: [f64::NEG_INFINITY; NM],
            excluded: 0,
            not_force_closure: 0,
        }
    }
}

impl MeasuredBounds {
    /// The bounds and counts of the union of two disjoint sets.
    #[must_use]
    pub fn merge(mut self, other: &MeasuredBounds) -> MeasuredBounds {
        self.bounds = self.bounds.merge(&other.bounds);
        for j in 0..NM {
            self.measure_min[j] = self.measure_min[j].min(other.measure_min[j]);
            self.measure_max[j] = self.measure_max[j].max(other.measure_max[j]);
        }
        self.excluded += other.excluded;
        self.not_force_closure += other.not_force_closure;
        self
    }

    pub(crate) fn include_measures(&mut self, which: &[Measure], values: &[f64]) {
        for (&m, &v) in which.iter().zip(values) {
            if v.is_finite() {
                let j = m as usize;
                self.measure_min[j] = self.measure_min[j].min(v);
                self.measure_max[j] = self.measure_max[j].max(v);
            }
        }
    }
}

/// What the passes need to evaluate a task's terms: the measures wanted (in [`MEASURES`]
/// order), their weights, the cones' parameters, the contact normals of every sample (in the
/// search order) where the measures need them, and the slot of force closure when it is
/// required. The first error a measure raises inside a pass is kept ([`Terms::failure`]).
pub(crate) struct Terms {
    pub which: Vec<Measure>,
    weights: Vec<f64>,
    params: MeasureParams,
    normals: Option<Vec<Vec<Point>>>,
    fc: Option<usize>,
    failed: Mutex<Option<(u64, GraspError)>>,
}

impl Terms {
    /// The terms of `task` on `problem` (sampled as `sampled`), `None` for a task of the
    /// five indices alone.
    ///
    /// # Errors
    /// [`GraspError::InvalidArgument`] for bad measure parameters (and an L-infinity
    /// epsilon with too many normals); [`GraspError::InvalidProblem`] for a region without
    /// the normals the measures need, or one that is not a unit vector.
    pub fn new(problem: &Problem, sampled: &Sampled, task: &MeasuredTask) -> Result<Option<Self>> {
        if !task.uses_measures() {
            return Ok(None);
        }
        let params = task.params(problem)?;
        let which = task.wanted();
        let planar = problem.dim() == Dim::Planar;
        let normals = if measures_need_normals(&which, problem.contact()) {
            let mut tables = Vec::with_capacity(problem.fingers());
            for (i, (r, &n)) in problem.regions().iter().zip(problem.samples()).enumerate() {
                let Some(t) = r.normals(n, planar)? else {
                    let wrench: Vec<&str> = which
                        .iter()
                        .filter(|m| m.needs_normals())
                        .map(|m| m.name())
                        .collect();
                    let wanted = if wrench.is_empty() {
                        "the contact model".to_string()
                    } else {
                        wrench.join(", ")
                    };
                    return Err(problem_err!(
                        "region {i} has no contact normals, which {wanted} need: give the \
                         region an explicit normal, or pass normals="
                    ));
                };
                if let Some(j) = t.iter().position(|v| {
                    let len = norm(v);
                    (len - 1.0).abs().is_nan()
                        || (len - 1.0).abs() > 1e-9
                        || (planar && v[2] != 0.0)
                }) {
                    return Err(problem_err!(
                        "region {i}, sample {j}: the normal is not a unit vector{}",
                        if planar { " in the plane" } else { "" }
                    ));
                }
                // In the search order of the samples, as every per-sample table of `sampled`.
                tables.push((0..t.len()).map(|j| t[sampled.order.user(i, j)]).collect());
            }
            Some(tables)
        } else {
            None
        };
        let fc = if task.requires_force_closure() {
            which.iter().position(|&m| m == Measure::ForceClosure)
        } else {
            None
        };
        let weights = which
            .iter()
            .map(|&m| task.measure_weight(m).unwrap_or(0.0))
            .collect();
        Ok(Some(Terms {
            which,
            weights,
            params,
            normals,
            fc,
            failed: Mutex::new(None),
        }))
    }

    /// Number of measures evaluated.
    pub fn len(&self) -> usize {
        self.which.len()
    }

    /// The measures of candidate `digits` (search order) into `out`.
    pub fn values(&self, s: &Sampled, digits: &[usize], out: &mut [f64]) -> Result<()> {
        let nf = digits.len();
        let mut p = [[0.0; 3]; MAX_FINGERS];
        for (f, &d) in digits.iter().enumerate() {
            p[f] = s.points[f][d];
        }
        let n = self.normals.as_ref().map(|t| {
            let mut n = [[0.0; 3]; MAX_FINGERS];
            for (f, &d) in digits.iter().enumerate() {
                n[f] = t[f][d];
            }
            n
        });
        grasp_measures(
            &p[..nf],
            n.as_ref().map(|n| &n[..nf]),
            s.dim(),
            &self.params,
            &self.which,
            out,
        )
    }

    /// Whether a candidate with measures `values` is kept (force closure when required).
    pub fn kept(&self, values: &[f64]) -> bool {
        self.fc.is_none_or(|j| values[j] == 1.0)
    }

    /// The measures of `digits` and whether it is kept, or `None` when a measure failed
    /// (the failure is kept for [`Terms::failure`]).
    pub(crate) fn kept_values(
        &self,
        s: &Sampled,
        digits: &[usize],
        out: &mut [f64],
    ) -> Option<bool> {
        match self.values(s, digits, out) {
            Ok(()) => Some(self.kept(out)),
            Err(e) => {
                let index = s.user_index(digits);
                let mut slot = self.failed.lock().unwrap_or_else(|p| p.into_inner());
                if slot.as_ref().is_none_or(|(i, _)| index < *i) {
                    *slot = Some((index, e));
                }
                None
            }
        }
    }

    /// The error of the failing candidate of lowest index in the passes so far, if any.
    pub fn failure(&self) -> Result<()> {
        let mut slot = self.failed.lock().unwrap_or_else(|p| p.into_inner());
        match slot.take() {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }

    /// The composite's terms for these measures under pass 1's `summary`.
    pub fn scorer_terms(&self, summary: &MeasuredBounds) -> Vec<Term> {
        self.which
            .iter()
            .zip(&self.weights)
            .map(|(&m, &weight)| Term {
                lo: summary.measure_min[m as usize],
                hi: summary.measure_max[m as usize],
                direction: m.direction(),
                weight,
            })
            .collect()
    }

    /// The raw measures of candidate `digits` and their normalized values under `scorer`
    /// (NaN for both when a measure fails; the failure is kept).
    pub fn record(&self, s: &Sampled, scorer: &Scorer, digits: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let mut vals = vec![f64::NAN; self.len()];
        if self.kept_values(s, digits, &mut vals).is_none() {
            vals.fill(f64::NAN);
        }
        let normalized = vals
            .iter()
            .enumerate()
            .map(|(j, &v)| scorer.normalize_term(j, v))
            .collect();
        (vals, normalized)
    }
}

/// The measures' part of pass 1 over `start..end`: their bounds over the kept candidates,
/// the excluded and not-force-closure counts (`bounds` left empty: the indices' bounds come
/// from the pruned pass through [`WithTerms`]), in parallel chunks of every candidate.
pub(crate) fn measure_bounds<K: Kernel>(
    kern: &K,
    terms: &Terms,
    start: u64,
    end: u64,
    progress: &Progress,
) -> MeasuredBounds {
    let s = kern.sampled();
    (0..chunks(end - start))
        .into_par_iter()
        .map(|c| {
            let mut out = MeasuredBounds::default();
            if progress.stopped() {
                return out;
            }
            let (a, b) = chunk_range(c, end - start);
            let mut digits = [0usize; MAX_FINGERS];
            let digits = &mut digits[..s.fingers()];
            s.decode(start + a, digits);
            let mut vals = [0.0; NM];
            let vals = &mut vals[..terms.len()];
            for _ in a..b {
                if s.coincide_at(digits) {
                    out.excluded += 1;
                } else {
                    match terms.kept_values(s, digits, vals) {
                        Some(true) => out.include_measures(&terms.which, vals),
                        Some(false) => out.not_force_closure += 1,
                        None => {}
                    }
                }
                s.advance(digits);
            }
            progress.finish(b - a);
            out
        })
        .reduce(MeasuredBounds::default, |x, y| x.merge(&y))
}

/// The kernel of a task with terms: `K`'s indices, with the candidates that are not kept
/// left out of pass 1's inclusions, and pass 2's score the composite with the measures.
pub(crate) struct WithTerms<'a, K: Kernel> {
    pub kern: &'a K,
    pub terms: &'a Terms,
}

impl<K: Kernel> WithTerms<'_, K> {
    /// Whether candidate `digits` may enter pass 1's bounds: every candidate without a
    /// force-closure requirement (the inner kernel excludes coinciding contacts itself),
    /// else one without coinciding contacts that is force closure; a failed measure counts as
    /// not kept (and fails the pass).
    fn keeps(&self, digits: &[usize]) -> bool {
        if self.terms.fc.is_none() {
            return true;
        }
        if self.sampled().coincide_at(digits) {
            return false;
        }
        let mut vals = [0.0; NM];
        let vals = &mut vals[..self.terms.len()];
        self.terms
            .kept_values(self.kern.sampled(), digits, vals)
            .unwrap_or(false)
    }
}

impl<K: Kernel> Kernel for WithTerms<'_, K> {
    const PASS1_LEAF: u64 = K::PASS1_LEAF;

    fn sampled(&self) -> &Sampled {
        self.kern.sampled()
    }

    fn raw(&self, digits: &[usize]) -> Option<Raw> {
        self.kern.raw(digits)
    }

    fn include(&self, digits: &[usize], bounds: &mut Bounds) -> bool {
        if !self.keeps(digits) {
            return false;
        }
        self.kern.include(digits, bounds)
    }

    fn include_some(
        &self,
        digits: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> bool {
        if !self.keeps(digits) {
            return false;
        }
        self.kern.include_some(digits, bounds, wanted)
    }

    fn include_cell(
        &self,
        lo: &[usize],
        hi: &[usize],
        bounds: &mut Bounds,
        wanted: &[bool; N_INDICES],
    ) -> u64 {
        if self.terms.fc.is_none() {
            return self.kern.include_cell(lo, hi, bounds, wanted);
        }
        include_each(self, lo, hi, bounds, wanted)
    }

    fn score_above(&self, digits: &[usize], scorer: &Scorer, threshold: f64) -> Scored {
        let index_part = match self.kern.score_above(digits, scorer, threshold) {
            Scored::Above(v) => v,
            other => return other,
        };
        let mut vals = [0.0; NM];
        let vals = &mut vals[..self.terms.len()];
        match self.terms.kept_values(self.kern.sampled(), digits, vals) {
            Some(true) => {
                let score = index_part.min(scorer.terms_part(vals));
                if score > threshold {
                    Scored::Above(score)
                } else {
                    Scored::Below
                }
            }
            Some(false) | None => Scored::Below,
        }
    }
}
