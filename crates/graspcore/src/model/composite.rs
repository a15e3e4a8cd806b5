//! Normalization over the candidate set (seed eqs. 16-20) and the weighted-min composite
//! (eq. 21); docs/model.md, section 6.
//!
//! [`Bounds`] is what the first search pass reduces; a [`Scorer`] built from it and a
//! [`Task`] turns raw indices into normalized ones and the composite.

use crate::error::{GraspError, Result};
use crate::model::indices::{idx, Direction, Raw, CEILINGS, DIRECTIONS, N_INDICES};
use crate::model::problem::Task;

/// An index whose spread over the candidate set is at most this fraction of its magnitude
/// is constant up to rounding and normalizes to 1. The seed asks `max = min`; an index that is
/// constant in exact arithmetic (the stability of every rectangle, say) varies by a few ulps
/// in floating point, and normalizing that noise to `[0, 1]` would decide the composite by
/// rounding.
pub const CONSTANT_RTOL: f64 = 1e-12;

/// `hi - lo`, or 0 when the spread is at most [`CONSTANT_RTOL`] of the magnitude (constant).
#[inline]
pub(crate) fn span_of(lo: f64, hi: f64) -> f64 {
    if hi - lo > CONSTANT_RTOL * hi.abs().max(lo.abs()) {
        hi - lo
    } else {
        0.0
    }
}

/// docs/model.md section 6 against `lo`, `hi` and their [`span_of`]: 0 for a non-finite value, 1
/// for a constant index, else the value's place in `[lo, hi]` in its direction. A division,
/// not a multiplication by 1 / span: the extremes normalize to exactly 0 and 1.
#[inline]
pub(crate) fn normalize_against(v: f64, lo: f64, hi: f64, span: f64, dir: Direction) -> f64 {
    if !v.is_finite() {
        return 0.0;
    }
    if span == 0.0 {
        return 1.0;
    }
    match dir {
        Direction::Minimize => (hi - v) / span,
        Direction::Maximize => (v - lo) / span,
    }
}

/// Minima and maxima of the finite raw values of each index over a set of candidates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Per-index minimum (`+inf` when no value was finite).
    pub min: Raw,
    /// Per-index maximum (`-inf` when no value was finite).
    pub max: Raw,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            min: [f64::INFINITY; N_INDICES],
            max: [f64::NEG_INFINITY; N_INDICES],
        }
    }
}

impl Bounds {
    /// Takes one candidate's raw values into account; non-finite values are skipped.
    #[inline]
    pub fn include(&mut self, raw: &Raw) {
        for ((&v, lo), hi) in raw.iter().zip(&mut self.min).zip(&mut self.max) {
            if v.is_finite() {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
    }

    /// Takes one value of index `k` into account; a non-finite value is skipped.
    #[inline]
    pub fn include_one(&mut self, k: usize, v: f64) {
        if v.is_finite() {
            self.min[k] = self.min[k].min(v);
            self.max[k] = self.max[k].max(v);
        }
    }

    /// Whether including any value of index `k` in `[lo, hi]` certainly leaves the bounds'
    /// bits unchanged: the interval lies within them, after clamping it to the values the
    /// index can take (`+0.0` to [`CEILINGS`]`[k]`: a bound at 0 or at the ceiling cannot
    /// move). A value equal to a bound leaves it as it is: no index is ever `-0.0`, so
    /// equal values have equal bits. An unknown (NaN) end settles nothing.
    #[inline]
    pub fn cannot_move(&self, k: usize, lo: f64, hi: f64) -> bool {
        !lo.is_nan()
            && !hi.is_nan()
            && lo.max(0.0) >= self.min[k]
            && hi.min(CEILINGS[k]) <= self.max[k]
    }

    /// The bounds of the union of two sets. Exact and order-independent.
    #[must_use]
    pub fn merge(mut self, other: &Bounds) -> Bounds {
        for k in 0..N_INDICES {
            self.min[k] = self.min[k].min(other.min[k]);
            self.max[k] = self.max[k].max(other.max[k]);
        }
        self
    }
}

/// Normalizes raw indices against fixed bounds and combines them with a task's weights.
#[derive(Debug, Clone)]
pub struct Scorer {
    bounds: Bounds,
    weights: [f64; N_INDICES],
    used: [bool; N_INDICES],
    /// `max - min`, or 0 for an index constant over the set.
    span: [f64; N_INDICES],
    /// The indices in use, those with weight 1 (no `powf`) first.
    order: [usize; N_INDICES],
    n_used: usize,
    /// Terms beyond the five indices (classical measures), normalized and weighted by the
    /// same rules: empty for a task of indices alone.
    terms: Vec<Term>,
}

/// A term of the composite beyond the five indices: a value normalized over the scored
/// candidates' range `lo..hi` in its direction and raised to its weight, exactly as the
/// indices are ([`Scorer::weighted`]'s one power rule). A weight of 0 reports the normalized
/// value without ranking by it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// Smallest value over the scored candidates (`+inf` when none).
    pub lo: f64,
    /// Largest value (`-inf` when none).
    pub hi: f64,
    /// Which way is better.
    pub direction: Direction,
    /// The weight, finite and `>= 0`.
    pub weight: f64,
}

impl Term {
    fn span(&self) -> f64 {
        span_of(self.lo, self.hi)
    }
}

impl Scorer {
    /// A scorer for `fingers`-finger grasps. Stability is left out for fewer than 3 fingers.
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] when no index with a positive weight remains (e.g. only
    /// stability weighted on a two-finger problem).
    pub fn new(bounds: Bounds, task: &Task, fingers: usize) -> Result<Self> {
        Self::with_terms(bounds, task.weights(), fingers, Vec::new())
    }

    /// A scorer of the five indices under `weights` (each finite and `>= 0`, as
    /// [`Task::new`] checks them; all 0 is allowed here when a term is weighted) and the
    /// further `terms`, in order.
    ///
    /// # Errors
    /// [`GraspError::InvalidTask`] when no index or term with a positive weight remains.
    pub fn with_terms(
        bounds: Bounds,
        weights: &[f64; N_INDICES],
        fingers: usize,
        terms: Vec<Term>,
    ) -> Result<Self> {
        let weights = *weights;
        let mut used = [false; N_INDICES];
        for k in 0..N_INDICES {
            used[k] = weights[k] > 0.0 && !(k == idx::STABILITY && fingers < 3);
        }
        if !used.iter().any(|&u| u) && !terms.iter().any(|t| t.weight > 0.0) {
            let what = if terms.is_empty() {
                "no index"
            } else {
                "no index or measure"
            };
            return Err(GraspError::InvalidTask(format!(
                "{what} with a positive weight is defined for this problem \
                 (stability is undefined for two fingers)"
            )));
        }
        let mut span = [0.0; N_INDICES];
        for (k, sp) in span.iter_mut().enumerate() {
            *sp = span_of(bounds.min[k], bounds.max[k]);
        }
        let mut order = [0; N_INDICES];
        let mut n_used = 0;
        for unit in [true, false] {
            for k in 0..N_INDICES {
                if used[k] && (weights[k] == 1.0) == unit {
                    order[n_used] = k;
                    n_used += 1;
                }
            }
        }
        Ok(Scorer {
            bounds,
            weights,
            used,
            span,
            order,
            n_used,
            terms,
        })
    }

    /// The terms beyond the five indices.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Whether the composite has terms beyond the five indices.
    pub fn has_terms(&self) -> bool {
        !self.terms.is_empty()
    }

    /// Term `j`'s value `v` normalized over its range.
    #[inline]
    pub fn normalize_term(&self, j: usize, v: f64) -> f64 {
        let t = &self.terms[j];
        normalize_against(v, t.lo, t.hi, t.span(), t.direction)
    }

    /// `v ^ w` by the one power rule of the composite: `v` itself for `w = 1`, else `powf`.
    #[inline]
    pub fn power(v: f64, w: f64) -> f64 {
        if w == 1.0 {
            v
        } else {
            v.powf(w)
        }
    }

    /// The minimum of the weighted terms beyond the indices over their raw `values` (one
    /// per term; `+inf` without weighted terms): with the index part, the composite.
    #[inline]
    pub fn terms_part(&self, values: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        for (j, (t, &v)) in self.terms.iter().zip(values).enumerate() {
            if t.weight > 0.0 {
                best = best.min(Self::power(self.normalize_term(j, v), t.weight));
            }
        }
        best
    }

    /// The composite of normalized indices `normalized` and normalized terms
    /// `terms_normalized`.
    #[inline]
    pub fn composite_with(&self, normalized: &Raw, terms_normalized: &[f64]) -> f64 {
        let mut best = self.composite(normalized);
        for (t, &v) in self.terms.iter().zip(terms_normalized) {
            if t.weight > 0.0 {
                best = best.min(Self::power(v, t.weight));
            }
        }
        best
    }

    /// The bounds this scorer normalizes against.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Whether index `k` has weight 1 (its term needs no `powf`).
    #[inline]
    pub fn unit_weight(&self, k: usize) -> bool {
        self.weights[k] == 1.0
    }

    /// Whether index `k` takes part in the composite.
    pub fn used(&self, k: usize) -> bool {
        self.used[k]
    }

    /// Normalized value of index `k` (docs/model.md, section 6): in `[0, 1]`, 1 for an index
    /// constant over the set (see [`CONSTANT_RTOL`]), 0 for a non-finite raw value.
    #[inline]
    pub fn normalize_one(&self, k: usize, v: f64) -> f64 {
        let (lo, hi) = (self.bounds.min[k], self.bounds.max[k]);
        normalize_against(v, lo, hi, self.span[k], DIRECTIONS[k])
    }

    /// All five normalized values.
    #[inline]
    pub fn normalize(&self, raw: &Raw) -> Raw {
        let mut out = [0.0; N_INDICES];
        for k in 0..N_INDICES {
            out[k] = self.normalize_one(k, raw[k]);
        }
        out
    }

    /// `Itilde ^ w` of one index.
    #[inline]
    pub fn weighted(&self, k: usize, normalized: f64) -> f64 {
        Self::power(normalized, self.weights[k])
    }

    /// The composite `min_k Itilde_k ^ w_k` over the indices in use.
    #[inline]
    pub fn composite(&self, normalized: &Raw) -> f64 {
        let mut best = f64::INFINITY;
        for (k, &v) in normalized.iter().enumerate() {
            if self.used[k] {
                best = best.min(self.weighted(k, v));
            }
        }
        best
    }

    /// Composite of raw values.
    #[inline]
    pub fn score(&self, raw: &Raw) -> f64 {
        self.composite(&self.normalize(raw))
    }

    /// A raw value of index `k` past which (below it for an index to maximize, above it for
    /// one to minimize) the index's term `Itilde_k ^ w_k`, and so the composite, is at most
    /// `threshold`; checked with this scorer's own arithmetic. `None` when the index is
    /// unused or constant, or `threshold` is not positive.
    pub fn cutoff(&self, k: usize, threshold: f64) -> Option<f64> {
        let span = self.span[k];
        if !self.used[k] || span == 0.0 || !(threshold > 0.0 && threshold.is_finite()) {
            return None;
        }
        let w = self.weights[k];
        let n = if w == 1.0 {
            threshold
        } else {
            threshold.powf(1.0 / w)
        };
        let v = match DIRECTIONS[k] {
            Direction::Maximize => self.bounds.min[k] + span * n - 1e-9 * span,
            Direction::Minimize => self.bounds.max[k] - span * n + 1e-9 * span,
        };
        let term = self.weighted(k, self.normalize_one(k, v).max(0.0));
        (v.is_finite() && term <= threshold * (1.0 - 1e-12)).then_some(v)
    }

    /// The composite of raw values if it is above `threshold`, else `None`. Equal to
    /// [`Scorer::score`] (the minimum is exact in any order); the weight-1 indices come first
    /// and the `powf` terms are skipped once the minimum has fallen to the threshold.
    #[inline]
    pub fn score_above(&self, raw: &Raw, threshold: f64) -> Option<f64> {
        let mut best = f64::INFINITY;
        for &k in &self.order[..self.n_used] {
            best = best.min(self.weighted(k, self.normalize_one(k, raw[k])));
            if best <= threshold {
                return None;
            }
        }
        Some(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(w: &[f64]) -> Task {
        Task::new(w).unwrap()
    }

    #[test]
    fn constant_index_normalizes_to_one_and_non_finite_to_zero() {
        let mut b = Bounds::default();
        b.include(&[0.1, 0.5, 2.0, 0.3, 0.2]);
        b.include(&[0.3, 0.5, f64::INFINITY, 0.1, 0.4]);
        let s = Scorer::new(b, &task(&[1.0; 5]), 3).unwrap();
        assert_eq!(s.normalize_one(1, 0.5), 1.0);
        assert_eq!(s.normalize_one(2, f64::INFINITY), 0.0);
        assert_eq!(s.normalize_one(0, 0.1), 1.0);
        assert_eq!(s.normalize_one(0, 0.3), 0.0);
        assert_eq!(s.normalize_one(3, 0.3), 1.0);
    }

    #[test]
    fn zero_weight_leaves_an_index_out() {
        let mut b = Bounds::default();
        b.include(&[0.0, 0.0, 1.0, 0.0, 0.0]);
        b.include(&[1.0, 1.0, 2.0, 1.0, 1.0]);
        let raw = [1.0, 0.0, 1.0, 1.0, 1.0]; // worst stability, best otherwise
        let with = Scorer::new(b, &task(&[1.0; 5]), 3).unwrap();
        let without = Scorer::new(b, &task(&[0.0, 1.0, 1.0, 1.0, 1.0]), 3).unwrap();
        assert_eq!(with.score(&raw), 0.0);
        assert_eq!(without.score(&raw), 1.0);
    }

    #[test]
    fn stability_is_left_out_for_two_fingers() {
        let b = Bounds::default();
        assert!(Scorer::new(b, &task(&[1.0, 0.0, 0.0, 0.0, 0.0]), 2).is_err());
        assert!(!Scorer::new(b, &task(&[1.0; 5]), 2).unwrap().used(0));
    }

    #[test]
    fn cannot_move_clamps_to_the_range_of_each_index() {
        let mut b = Bounds::default();
        // Empty bounds: anything moves them.
        assert!(!b.cannot_move(3, 0.5, 0.5));
        b.include(&[0.2, 0.1, 2.0, 0.0, 0.3]);
        b.include(&[0.4, 0.5, 5.0, 1.0, 0.6]);
        // Within, ends included: equal values leave the bits as they are.
        assert!(b.cannot_move(0, 0.2, 0.4));
        assert!(!b.cannot_move(0, 0.19, 0.4));
        assert!(!b.cannot_move(0, 0.2, 0.41));
        // The isotropies lie in [0, 1]: a bracket reaching past 0 or 1 cannot pass bounds
        // already there.
        assert!(b.cannot_move(3, -1e-3, 1.0 + 1e-3));
        assert!(!b.cannot_move(4, -1e-3, 0.5));
        // The force ratio has no ceiling.
        assert!(!b.cannot_move(2, 2.0, f64::INFINITY));
        assert!(!b.cannot_move(1, f64::NAN, 0.2));
        assert!(!b.cannot_move(1, 0.2, f64::NAN));
    }
}
