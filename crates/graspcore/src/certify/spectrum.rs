//! Certified brackets of the extreme singular values of a small matrix ([`SingularBrackets`],
//! [`decide`]) from `L D L^T` tests on its Gram matrix: a few hundred flops where an SVD costs
//! thousands. They decide whether a candidate needs its exact values at all, never stand in
//! for a value. The proof and its rounding allowance: docs/performance.md, section 2.

// Dense small-matrix kernels read most clearly with explicit indices.
#![allow(clippy::needless_range_loop)]

/// Largest Gram dimension handled (21: spatial frictionless `B` has 21 rows).
pub(crate) const MAX_N: usize = 21;

/// Power and inverse iteration steps from a fixed start, and from the previous call's
/// vectors (a warm start: consecutive candidates of a search differ in one contact).
const POWER_STEPS: usize = 8;
const INVERSE_STEPS: usize = 6;
const WARM_STEPS: usize = 2;

/// The last iteration vectors of one kind of matrix, per thread, stored over the whole Gram
/// capacity `N` with zeros past `n` (what [`Sym::ldl_padded`]'s padding needs; copies of a
/// compile-time length are also inlined, where `[..n]` ones call memcpy).
#[derive(Clone, Copy)]
pub(crate) struct WarmStart {
    /// The Gram dimension the vectors are for; 0 when they are not valid.
    pub(crate) n: usize,
    /// Estimate of the eigenvector of the largest eigenvalue.
    pub(crate) top: [f64; MAX_N],
    /// Estimate of the eigenvector of the smallest eigenvalue.
    pub(crate) bottom: [f64; MAX_N],
}

thread_local! {
    /// One [`WarmStart`] per [`Mapping`].
    static WARM: std::cell::RefCell<[WarmStart; 2]> = const {
        std::cell::RefCell::new(
            [WarmStart { n: 0, top: [0.0; MAX_N], bottom: [0.0; MAX_N] }; 2],
        )
    };
}

/// Runs `f` on this thread's warm vectors of `kind` (see [`WarmStart`]).
#[inline]
pub(crate) fn with_warm<R>(kind: Mapping, f: impl FnOnce(&mut WarmStart) -> R) -> R {
    WARM.with(|w| f(&mut w.borrow_mut()[kind as usize]))
}

/// Which matrix a bracket is for: each keeps its own warm start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mapping {
    /// The grasp Jacobian `G`.
    Grasp = 0,
    /// The stiffness mapping `B`.
    Stiffness = 1,
}

/// A symmetric `n x n` matrix (`n <= N`) on the stack.
struct Sym<const N: usize> {
    n: usize,
    a: [[f64; N]; N],
    /// Inner dimension of the product that formed it (for the rounding bound).
    inner: usize,
}

/// Brackets `[lo, hi]` of the smallest and of the largest singular value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SingularBrackets {
    pub(crate) min: (f64, f64),
    pub(crate) max: (f64, f64),
}

/// Relative rounding margin on singular values (of the largest one) and on ratios: far
/// above the kernels' own rounding, which agree with the SVD reference to ~1e-14.
pub(crate) const MARGIN: f64 = 1e-12;

/// The kernels' rank cut-off factor for a `rows x cols` matrix
/// ([`crate::model::indices::rank_cut_off`]).
pub(crate) fn cut_off(rows: usize, cols: usize) -> f64 {
    crate::model::indices::rank_cut_off(rows, cols)
}

impl SingularBrackets {
    /// Nothing known: every singular value in `[0, inf)`.
    pub(crate) const UNKNOWN: SingularBrackets = SingularBrackets {
        min: (0.0, f64::INFINITY),
        max: (0.0, f64::INFINITY),
    };

    /// The brackets widened by `r` on both sides: over a cell whose matrices are all within
    /// `r` (in norm) of the one these brackets are for (Weyl).
    pub(crate) fn widened(self, r: f64) -> Self {
        let r = r * (1.0 + 1e-10);
        SingularBrackets {
            min: ((self.min.0 - r).max(0.0), self.min.1 + r),
            max: ((self.max.0 - r).max(0.0), self.max.1 + r),
        }
    }

    /// The brackets scaled by factors `a <= 1 <= b`: over a cell whose matrices have every
    /// singular value within `[a, b]` times the one these brackets are for
    /// ([`crate::kernel::relative_bounds`]).
    pub(crate) fn scaled(self, a: f64, b: f64) -> Self {
        let (a, b) = (
            a * (1.0 - 2.0 * f64::EPSILON),
            b * (1.0 + 2.0 * f64::EPSILON),
        );
        SingularBrackets {
            min: (self.min.0 * a, self.min.1 * b),
            max: (self.max.0 * a, self.max.1 * b),
        }
    }

    /// What both brackets say.
    pub(crate) fn intersect(self, o: Self) -> Self {
        SingularBrackets {
            min: (self.min.0.max(o.min.0), self.min.1.min(o.min.1)),
            max: (self.max.0.max(o.max.0), self.max.1.min(o.max.1)),
        }
    }

    /// Widened by the kernels' rounding (an SVD is good to a few `eps sigma_max`), with the
    /// rank cut-off applied to the lower end of the smallest value.
    fn as_computed(self, cut: f64) -> Self {
        let slack = 2.0 * MARGIN * self.max.1;
        let (min_lo, min_hi) = ((self.min.0 - slack).max(0.0), self.min.1 + slack);
        let (max_lo, max_hi) = ((self.max.0 - slack).max(0.0), self.max.1 + slack);
        let min_lo = if min_lo <= 2.0 * cut * max_hi {
            0.0
        } else {
            min_lo
        };
        SingularBrackets {
            min: (min_lo, min_hi),
            max: (max_lo, max_hi),
        }
    }
}

/// `[lo, hi]` of `sigma_min / sigma_max` as the kernels compute it (`ratio`, in `[0, 1]`),
/// from brackets of the exact extreme singular values and the rank cut-off `cut`.
pub(crate) fn ratio_interval(s: SingularBrackets, cut: f64) -> (f64, f64) {
    let s = s.as_computed(cut);
    let lo = if s.max.1 > 0.0 {
        s.min.0 / s.max.1
    } else {
        0.0
    };
    let hi = if s.max.0 > 0.0 {
        (s.min.1 / s.max.0).min(1.0)
    } else {
        1.0
    };
    (lo * (1.0 - MARGIN), hi * (1.0 + MARGIN) + MARGIN)
}

/// Intervals of `force_ratio` and `task_isotropy` as the kernels compute them, from
/// brackets of the exact extreme singular values of `G` and its rank cut-off `cut`.
pub(crate) fn grasp_intervals(g: SingularBrackets, cut: f64) -> [(f64, f64); 2] {
    let c = g.as_computed(cut);
    // force_ratio = 1 / lambda_min (inf when lambda_min is 0).
    let force = (
        (1.0 / c.min.1) * (1.0 - MARGIN),
        if c.min.0 > 0.0 {
            (1.0 / c.min.0) * (1.0 + MARGIN)
        } else {
            f64::INFINITY
        },
    );
    [force, ratio_interval(g, cut)]
}

/// Runs `$body` with the const `$n` set to the smallest supported Gram capacity for `$dim`.
macro_rules! with_capacity {
    ($dim:expr, |$n:ident| $body:expr) => {
        match $dim {
            0..=3 => {
                const $n: usize = 3;
                $body
            }
            4..=6 => {
                const $n: usize = 6;
                $body
            }
            7..=9 => {
                const $n: usize = 9;
                $body
            }
            10..=12 => {
                const $n: usize = 12;
                $body
            }
            13..=15 => {
                const $n: usize = 15;
                $body
            }
            _ => {
                const $n: usize = MAX_N;
                $body
            }
        }
    };
}

/// What the *computed* extreme singular values (an SVD's, good to `SLACK sigma_max`) of a
/// candidate must satisfy for it to leave pass 1's bounds unchanged: `sigma_min > lo_abs`,
/// `sigma_min > lo_rel sigma_max`, `sigma_min < hi_abs`, `sigma_min < hi_rel sigma_max`
/// (0 and infinity for no requirement), with `sigma_min` not cut to 0 ([`cut_off`]) when
/// `lo_rel > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SingularLimits {
    pub(crate) lo_abs: f64,
    pub(crate) lo_rel: f64,
    pub(crate) hi_abs: f64,
    pub(crate) hi_rel: f64,
    /// Whether one of the two upper requirements suffices (with no lower ones): the test
    /// that a candidate's term of the composite is at most a threshold.
    pub(crate) any: bool,
}

/// How far (relative to `sigma_max`) a computed singular value or ratio may be from the
/// exact one, rounding of the ratio included.
const SLACK: f64 = 4.0 * MARGIN;

/// An [`SingularLimits`] moved from the computed singular values to the exact eigenvalues of the
/// Gram matrix, given an upper bound `max_hi` of its largest eigenvalue.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Requirements {
    lo_abs: f64,
    lo_rel: f64,
    hi_abs: f64,
    hi_rel: f64,
    any: bool,
    max_hi: f64,
    /// Whether `need` had a lower requirement (a positive `lo_abs` or `lo_rel`).
    lower: bool,
}

impl Requirements {
    /// `None` when no brackets could show `need` (an upper requirement that is not
    /// positive).
    #[inline]
    pub(crate) fn new(need: SingularLimits, max_hi: f64, cut: f64) -> Option<Self> {
        let s = SLACK * max_hi.sqrt();
        let req = Requirements {
            lo_abs: need.lo_abs + s,
            hi_abs: need.hi_abs - s,
            lo_rel: if need.lo_rel > 0.0 {
                need.lo_rel.max(2.0 * cut) * (1.0 + SLACK) + SLACK
            } else {
                0.0
            },
            hi_rel: need.hi_rel * (1.0 - SLACK) - SLACK,
            any: need.any,
            max_hi,
            lower: need.lo_abs > 0.0 || need.lo_rel > 0.0,
        };
        (req.any || (req.hi_abs > 0.0 && req.hi_rel > 0.0)).then_some(req)
    }

    /// The requirements of a single-factorization test of a Gram matrix of trace `trace`
    /// (rounding allowance `delta`): `lambda_max` bounded by the trace, or by the tighter
    /// `gershgorin()` bound where the lower requirement is large enough for the difference
    /// to matter ([`Requirements::bound_matters`]). `None` as for [`Requirements::new`].
    #[inline(always)]
    pub(crate) fn of_test(
        need: SingularLimits,
        trace: f64,
        delta: f64,
        cut: f64,
        gershgorin: impl FnOnce() -> f64,
    ) -> Option<Self> {
        let req = Requirements::new(need, trace + delta, cut)?;
        if req.bound_matters(delta) {
            return Requirements::new(need, gershgorin().min(trace) + delta, cut);
        }
        Some(req)
    }

    /// The shift `tau` whose test `lambda_min > tau` (a factorization of `A - tau I` with
    /// backward and Gram error at most `delta`) proves the lower requirements. Without
    /// lower requirements the factorization only serves the inverse step of the upper
    /// bound, and the shift is `-4 delta`: `A + 4 delta I` is positive definite also where
    /// `A` is singular to working precision (an index at its bound's 0, docs/performance.md,
    /// section 2).
    #[inline]
    pub(crate) fn tau(&self, delta: f64) -> f64 {
        if !self.lower {
            return -4.0 * delta;
        }
        (self.lo_abs * self.lo_abs).max(self.lo_rel * self.lo_rel * self.max_hi) + 2.0 * delta
    }

    /// Whether `need` had a lower requirement. Without one, any vector's Rayleigh quotient
    /// (an upper bound of `lambda_min`) may show the upper ones, no factorization needed.
    #[inline]
    pub(crate) fn lower(&self) -> bool {
        self.lower
    }

    /// Whether the bound `max_hi` of the largest eigenvalue matters to [`Requirements::tau`]
    /// more than the rounding allowance `delta` does: only then is a tighter bound (by at
    /// most a factor `n`) worth its cost.
    #[inline]
    fn bound_matters(&self, delta: f64) -> bool {
        self.lower && self.lo_rel * self.lo_rel * self.max_hi > delta
    }

    /// Whether `lambda_min <= min_hi` and `lambda_max >= max_lo` (exact eigenvalues), with
    /// the lower requirements shown, prove the upper ones.
    #[inline]
    pub(crate) fn met(&self, min_hi: f64, max_lo: f64) -> bool {
        let abs_ok = self.hi_abs > 0.0 && min_hi < self.hi_abs * self.hi_abs;
        let rel_ok = self.hi_rel > 0.0 && min_hi < self.hi_rel * self.hi_rel * max_lo;
        if self.any {
            abs_ok || rel_ok
        } else {
            abs_ok && rel_ok
        }
    }

    /// The last bounds of a single-factorization test (`Sym::inside`,
    /// [`crate::certify::force_block`]'s), where its half step did not settle it: the
    /// Rayleigh quotient of the whole inverse step `z = (A - tau I)^-1 b` of the warm bottom
    /// vector `b` (`z^T A z = z^T b + tau z^T z`, no product with `A`; `tau` as
    /// [`Requirements::tau`] gives it) bounds `lambda_min` from above, that of the warm top
    /// vector `x` (`ax` its power step `A x`) `lambda_max` from below, each within
    /// `solve_err + delta`, and not below `diag_lo`; the normalized steps become the warm
    /// vectors. The first `n` of the `N` entries are the matrix's (the others zero). Out of
    /// line: the tests rarely get here, and inlined it made the soft point clouds' plans
    /// 2 % slower (in-process interleaved runs).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn met_by_whole_step<const N: usize>(
        &self,
        warm: &mut WarmStart,
        n: usize,
        mut z: [f64; N],
        ax: impl FnOnce(&[f64; N]) -> [f64; N],
        solve_err: f64,
        delta: f64,
        diag_lo: f64,
    ) -> bool {
        let zb: f64 = z[..n]
            .iter()
            .zip(&warm.bottom[..n])
            .map(|(a, b)| a * b)
            .sum();
        let zz: f64 = z.iter().map(|a| a * a).sum();
        let mut x = [0.0; N];
        x.copy_from_slice(&warm.top[..N]);
        let mut y = ax(&x);
        let xy: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        let xx: f64 = x.iter().map(|a| a * a).sum();
        if !(normalize(&mut z, n) && normalize(&mut y, n) && xx > 0.0) {
            return false;
        }
        warm.bottom[..N].copy_from_slice(&z);
        warm.top[..N].copy_from_slice(&y);
        let min_hi = zb / zz + self.tau(delta) + solve_err + delta;
        let max_lo = (xy / xx - solve_err - delta).max(diag_lo);
        self.met(min_hi, max_lo)
    }
}

/// Scales the first `n` entries of `x` to unit length; `false` (unchanged) when they
/// vanish or overflow.
#[inline]
pub(crate) fn normalize<const N: usize>(x: &mut [f64; N], n: usize) -> bool {
    let norm = x[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return false;
    }
    let r = 1.0 / norm;
    for v in &mut x[..n] {
        *v *= r;
    }
    true
}

/// The rounding bound `delta` of the module docs for an `n x n` Gram matrix formed with
/// inner dimension `inner` and of trace at most `trace`.
#[inline]
pub(crate) fn rounding(n: usize, inner: usize, trace: f64) -> f64 {
    let k = (inner + n + 2) as f64;
    4.0 * k * (n as f64 + 1.0) * f64::EPSILON * trace + f64::MIN_POSITIVE
}

/// The allowance for the backward error of a solve with an `L D L^T` factor of an `n x n`
/// matrix of trace at most `trace`, `(A - tau I + E) z = b` with
/// `|E| <= gamma_{3n+1} |L| |D| |L^T|` (`||E|| <= gamma_{3n+1} tr`), and for the rounding of
/// the dot products of the Rayleigh quotients, generously.
#[inline]
pub(crate) fn solve_rounding(n: usize, trace: f64) -> f64 {
    64.0 * (n as f64 + 1.0) * f64::EPSILON * trace
}

/// The half inverse step's bound `lambda_min(M) <= ||b||^2 / (b^T M^-1 b)` for an `n x n`
/// factored `M`, from `bb = ||b||^2` and the computed `q = sum_i y_i^2 / d_i` (`y = L^-1 b`),
/// widened by the sum's own rounding (relative, `2 (n + 2) eps`; docs/performance.md,
/// section 3). The solve's backward error is the caller's `solve_rounding`.
#[inline]
pub(crate) fn half_step_bound(bb: f64, q: f64, n: usize) -> f64 {
    bb / q * (1.0 + 2.0 * (n as f64 + 2.0) * f64::EPSILON)
}

/// `L D L^T` factors, in place, of the symmetric matrix whose lower triangle `c` holds by
/// columns (`c[k][i] = a_ik`, `i >= k`): right-looking, column `k` holds `d_k L_ik` below
/// the pivot until it is scaled; on return `c[k][i] = L_ik` (`i > k`), the diagonal holds
/// the pivots, and `inv` their reciprocals. `false` (the factors incomplete) unless every
/// pivot is positive: then the matrix plus a backward error `|E| <= gamma_{n+1} |L| |D| |L^T|`
/// is positive definite ([`Sym::ldl_padded`], [`crate::kernel::rows`]).
#[inline(always)]
pub(crate) fn ldl_columns<const N: usize>(c: &mut [[f64; N]; N], inv: &mut [f64; N]) -> bool {
    for k in 0..N {
        let d = c[k][k];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let r = 1.0 / d;
        inv[k] = r;
        // Column k holds d_k L_jk; the trailing update subtracts L_ik (d_k L_jk).
        let (done, rest) = c.split_at_mut(k + 1);
        let col = &mut done[k];
        for (off, cj) in rest.iter_mut().enumerate() {
            let j = k + 1 + off;
            let ljk = col[j] * r;
            for (w, l) in cj[j..].iter_mut().zip(&col[j..]) {
                *w -= l * ljk;
            }
        }
        for v in &mut col[k + 1..] {
            *v *= r;
        }
    }
    true
}

/// What [`decide`] found about a matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Decision {
    /// Its exact singular values certainly satisfy the [`SingularLimits`] asked for.
    Certain,
    /// Not shown (never "violated"): certified brackets of its extreme singular values.
    Brackets(SingularBrackets),
}

/// Decides `need` for a matrix whose smaller dimension is `n` and larger `inner` from
/// one Gram matrix: first with the warm-start vectors of this `kind` and a single
/// factorization test (Rayleigh quotients bound `sigma_min` from above and `sigma_max`
/// from below, Gershgorin `sigma_max` from above, the test `sigma_min` from below), and
/// where that does not settle it (or `need` is `None`, or there is no warm start yet) the
/// brackets of the same Gram matrix. `fill(a, stride)` writes the Gram matrix of the
/// smaller dimension (`n x n`, symmetric, entry `(i, j)` at `a[i * stride + j]`, `a` zero
/// on entry), each entry a sum of at most `inner` products (the rounding bound assumes
/// it). `None` when `n` exceeds [`MAX_N`].
#[inline]
pub(crate) fn decide(
    kind: Mapping,
    n: usize,
    inner: usize,
    fill: impl Fn(&mut [f64], usize),
    need: Option<SingularLimits>,
) -> Option<Decision> {
    decide_or_not(kind, n, inner, fill, need, true).flatten()
}

/// [`decide`]'s single-factorization test alone: whether it shows `need` (`false` where
/// it does not, without the brackets). `None` when `n` exceeds [`MAX_N`].
#[inline]
pub(crate) fn certain(
    kind: Mapping,
    n: usize,
    inner: usize,
    fill: impl Fn(&mut [f64], usize),
    need: SingularLimits,
) -> Option<bool> {
    decide_or_not(kind, n, inner, fill, Some(need), false).map(|d| d.is_some())
}

/// [`decide`], the brackets computed only if `brackets` (else `Some(None)` where the
/// test does not settle it).
#[inline(always)]
fn decide_or_not(
    kind: Mapping,
    n: usize,
    inner: usize,
    fill: impl Fn(&mut [f64], usize),
    need: Option<SingularLimits>,
    brackets: bool,
) -> Option<Option<Decision>> {
    if n == 0 || n > MAX_N {
        return None;
    }
    Some(with_warm(kind, |warm| {
        with_capacity!(n, |CAP| {
            // Filled in place (a `Sym` returned by value is a 1 kB memcpy per candidate).
            let mut gram = Sym::<CAP> {
                n,
                a: [[0.0; CAP]; CAP],
                inner,
            };
            fill(gram.a.as_flattened_mut(), CAP);
            let certain =
                need.is_some_and(|need| warm.n == n && gram.inside(warm, need, cut_off(n, inner)));
            if certain {
                Some(Decision::Certain)
            } else {
                brackets.then(|| Decision::Brackets(gram.brackets(warm)))
            }
        })
    }))
}

impl<const N: usize> Sym<N> {
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i][j]
    }

    fn trace(&self) -> f64 {
        (0..self.n).map(|i| self.at(i, i)).sum()
    }

    /// Gershgorin's bound of the largest eigenvalue: the largest absolute row sum.
    fn gershgorin(&self) -> f64 {
        let n = self.n;
        (0..n)
            .map(|i| self.a[i][..n].iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// `y = A x`.
    #[inline]
    /// (Over the full capacity: the entries past `n` are zero, in `A` and in `x`.)
    fn apply(&self, x: &[f64; N], y: &mut [f64; N]) {
        for i in 0..N {
            y[i] = self.a[i].iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }

    /// The Rayleigh quotient `theta = x^T A x / x^T x` and the residual norm
    /// `||A x - theta x|| / ||x||`.
    fn rayleigh(&self, x: &[f64; N]) -> (f64, f64) {
        let mut y = [0.0; N];
        self.apply(x, &mut y);
        let n = self.n;
        let num: f64 = x[..n].iter().zip(&y[..n]).map(|(a, b)| a * b).sum();
        let den: f64 = x[..n].iter().map(|a| a * a).sum();
        let theta = num / den;
        let res: f64 = x[..n]
            .iter()
            .zip(&y[..n])
            .map(|(a, b)| (b - theta * a) * (b - theta * a))
            .sum();
        (theta, (res / den).sqrt())
    }

    /// `L D L^T` factors of `sign (A - shift I)` (unit `L` by columns, `c[k][i] = L_ik`, and
    /// the reciprocal pivots `1 / d_k` in `inv`), right-looking, over the full capacity: the
    /// `N - n` padding rows and columns (zero in `A`) get a unit diagonal, a block of `I`
    /// decoupled from the rest, so the factors of the leading `n x n` block are unchanged,
    /// and every loop has a compile-time length. No square roots on the dependent chain;
    /// every pivot positive proves `sign (A - shift I) + E` positive definite with the same
    /// backward error bound as Cholesky's (`|E| <= gamma_{n+1} |L| |D| |L^T|`). Solve with
    /// [`Sym::solve_ldl`]; padding entries of the right-hand side must be zero (they stay
    /// zero).
    #[inline(always)]
    fn ldl_padded(&self, shift: f64, sign: f64, c: &mut [[f64; N]; N], inv: &mut [f64; N]) -> bool {
        let n = self.n;
        for k in 0..N {
            for i in k + 1..N {
                c[k][i] = sign * self.a[i][k];
            }
            c[k][k] = if k < n {
                sign * (self.a[k][k] - shift)
            } else {
                1.0
            };
        }
        ldl_columns(c, inv)
    }

    /// Solves `L D L^T z = x` in place, the factors as [`Sym::ldl_padded`] leaves them.
    #[inline(always)]
    fn solve_ldl(c: &[[f64; N]; N], inv: &[f64; N], x: &mut [f64; N]) {
        Self::forward_ldl(c, inv, x);
        Self::backward_ldl(c, inv, x);
    }

    /// The forward half of [`Sym::solve_ldl`], `x <- L^-1 x`, returning `sum_i x_i^2 / d_i`, i.e. `x^T (L D L^T)^-1 x`
    /// of the original `x`.
    #[inline(always)]
    fn forward_ldl(c: &[[f64; N]; N], inv: &[f64; N], x: &mut [f64; N]) -> f64 {
        for k in 0..N {
            let v = x[k];
            for (xi, l) in x[k + 1..].iter_mut().zip(&c[k][k + 1..]) {
                *xi -= l * v;
            }
        }
        x.iter().zip(inv).map(|(v, r)| v * v * r).sum()
    }

    /// The second half of [`Sym::solve_ldl`]: `x <- L^-T D^-1 x`.
    #[inline(always)]
    fn backward_ldl(c: &[[f64; N]; N], inv: &[f64; N], x: &mut [f64; N]) {
        for (v, r) in x.iter_mut().zip(inv) {
            *v *= r;
        }
        // Backward, the oldest terms first: each row's chain waits only on its last term.
        for i in (0..N).rev() {
            let mut v = x[i];
            for k in (i + 1..N).rev() {
                v -= c[i][k] * x[k];
            }
            x[i] = v;
        }
    }

    /// The rounding bound `delta` of the module docs.
    fn delta(&self) -> f64 {
        rounding(self.n, self.inner, self.trace())
    }

    /// See [`decide`]: the cheap bounds first, the costlier ones only where those do not
    /// settle the candidate. From above, `lambda_max <= tr A` (`A` is positive
    /// semi-definite), and the Gershgorin bound only where the lower requirement is large
    /// enough for the difference to matter ([`Requirements::bound_matters`]); from below,
    /// the largest diagonal entry, then the Rayleigh quotient of the warm top vector. For
    /// `lambda_min` from above, the half inverse step (the forward solve alone, as
    /// [`crate::kernel::rows`] does), then the whole one. The warm vectors are renewed where
    /// the costlier bounds were computed (one step of power and of inverse iteration).
    fn inside(&self, warm: &mut WarmStart, need: SingularLimits, cut: f64) -> bool {
        let n = self.n;
        let trace = self.trace();
        let delta = rounding(n, self.inner, trace);
        // Exact eigenvalues: lambda_max <= max_hi (the trace, or Gershgorin's bound).
        let Some(req) = Requirements::of_test(need, trace, delta, cut, || self.gershgorin()) else {
            return false;
        };
        // lambda_min > tau: a successful factorization of A - tau I.
        let tau = req.tau(delta);
        let mut l = [[0.0; N]; N];
        let mut inv = [0.0; N];
        if !self.ldl_padded(tau, 1.0, &mut l, &mut inv) {
            return false;
        }
        // `delta` covers the Gram matrix, `solve_err` the solve. lambda_max >= the largest
        // diagonal entry; lambda_min <= tau + ||b||^2 / (b^T (A - tau I)^-1 b), the half
        // step from the warm bottom vector b.
        let solve_err = solve_rounding(n, trace);
        let diag_lo = ((0..n).map(|i| self.a[i][i]).fold(0.0, f64::max) - delta).max(0.0);
        let mut y = [0.0; N];
        y.copy_from_slice(&warm.bottom[..N]);
        let q = Self::forward_ldl(&l, &inv, &mut y);
        let bb: f64 = warm.bottom[..N].iter().map(|a| a * a).sum();
        let half = half_step_bound(bb, q, n);
        if q > 0.0 && req.met(half + tau + solve_err + delta, diag_lo) {
            return true;
        }
        // Rayleigh quotients of the whole inverse step and of the warm top vector.
        let mut z = y;
        Self::backward_ldl(&l, &inv, &mut z);
        let apply = |x: &[f64; N]| {
            let mut ax = [0.0; N];
            self.apply(x, &mut ax);
            ax
        };
        req.met_by_whole_step(warm, n, z, apply, solve_err, delta, diag_lo)
    }

    /// Brackets of the extreme eigenvalues of the exact Gram matrix, as singular values of
    /// the matrix it was formed from.
    fn brackets(&self, warm: &mut WarmStart) -> SingularBrackets {
        let n = self.n;
        let warm_start = warm.n == n;
        let tr = self.trace();
        let delta = self.delta();
        let mut l = [[0.0; N]; N];
        let mut inv = [0.0; N];

        // Largest: power iteration for a lower bound, then tests of tau I - A above it.
        let mut x = [0.0; N];
        for (i, v) in x[..n].iter_mut().enumerate() {
            *v = if warm_start {
                warm.top[i]
            } else {
                1.0 + 0.137 * i as f64
            };
        }
        let mut y = [0.0; N];
        for _ in 0..if warm_start { WARM_STEPS } else { POWER_STEPS } {
            self.apply(&x, &mut y);
            if !normalize(&mut y, n) {
                break;
            }
            x = y;
        }
        warm.top[..N].copy_from_slice(&x);
        warm.n = 0; // valid again once the bottom vector is stored too
        let (rq, _) = self.rayleigh(&x);
        let max_lo = if rq.is_finite() {
            (rq - delta).max(0.0)
        } else {
            0.0
        };
        // Gershgorin's bound is nearly tight on these Gram matrices (the rows of equal-sized
        // channels sum alike) and costs no factorization; then tests just above max_lo.
        let mut max_hi = self.gershgorin().min(tr) + delta;
        for step in [1e-3 * max_lo, 3e-2 * max_lo] {
            let tau = max_lo + step + 2.0 * delta;
            if tau >= max_hi {
                break;
            }
            if self.ldl_padded(tau, -1.0, &mut l, &mut inv) {
                max_hi = tau + delta;
                break;
            }
        }

        // Smallest: inverse iteration on the factor of A for an upper bound, then tests of
        // A - tau I below it. A matrix singular to working precision (rank-deficient
        // mappings) has no factor: inverse iteration on A + 4 delta I then finds its null
        // direction, whose Rayleigh quotient bounds lambda_min from above as well as any
        // vector's does (the bound holds whatever the vector), and the lower bound stays 0.
        let min_diag = (0..n).map(|i| self.at(i, i)).fold(f64::INFINITY, f64::min);
        let (mut min_lo, mut min_hi) = (0.0, min_diag + delta);
        if self.ldl_padded(0.0, 1.0, &mut l, &mut inv)
            || self.ldl_padded(-4.0 * delta, 1.0, &mut l, &mut inv)
        {
            let mut x = [0.0; N];
            for (i, v) in x[..n].iter_mut().enumerate() {
                *v = if warm_start {
                    warm.bottom[i]
                } else {
                    (if i % 2 == 0 { 1.0 } else { -0.9 }) + 0.01 * i as f64
                };
            }
            for _ in 0..if warm_start {
                WARM_STEPS
            } else {
                INVERSE_STEPS
            } {
                let mut z = x;
                Self::solve_ldl(&l, &inv, &mut z);
                if !normalize(&mut z, n) {
                    break;
                }
                x = z;
            }
            warm.bottom[..N].copy_from_slice(&x);
            warm.n = n;
            let (rq, res) = self.rayleigh(&x);
            if rq.is_finite() {
                min_hi = min_hi.min(rq + delta);
            }
            let theta = min_hi - delta;
            let quad = 2.0 * res * res / theta.max(f64::MIN_POSITIVE);
            for step in [quad, 1e-6 * theta, 1e-3 * theta, 3e-2 * theta, 0.3 * theta] {
                let tau = theta - step - 2.0 * delta;
                if tau <= 0.0 {
                    break;
                }
                if self.ldl_padded(tau, 1.0, &mut l, &mut inv) {
                    min_lo = tau - delta;
                    break;
                }
            }
        }
        let root = |v: f64| v.max(0.0).sqrt();
        SingularBrackets {
            min: (root(min_lo), root(min_hi)),
            max: (root(max_lo), root(max_hi.max(max_lo))),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Brackets of the `rows x cols` matrix `m` (row-major) from [`decide_matrix`].
    fn singular_brackets(rows: usize, cols: usize, m: &[f64]) -> Option<SingularBrackets> {
        match decide_matrix(rows, cols, m, None)? {
            Decision::Brackets(b) => Some(b),
            Decision::Certain => None,
        }
    }

    /// [`decide`] on the Gram matrix of the smaller dimension of the `rows x cols` matrix
    /// `m` (row-major), one rank-one term per line along the larger dimension.
    fn decide_matrix(
        rows: usize,
        cols: usize,
        m: &[f64],
        need: Option<SingularLimits>,
    ) -> Option<Decision> {
        let (n, inner) = (rows.min(cols), rows.max(cols));
        let at = |k: usize, i: usize| {
            if cols <= rows {
                m[k * cols + i]
            } else {
                m[i * cols + k]
            }
        };
        let mut gram = vec![0.0; n * n];
        for k in 0..inner {
            for i in 0..n {
                for j in 0..n {
                    gram[i * n + j] += at(k, i) * at(k, j);
                }
            }
        }
        let fill = |a: &mut [f64], stride: usize| {
            for i in 0..n {
                a[i * stride..i * stride + n].copy_from_slice(&gram[i * n..(i + 1) * n]);
            }
        };
        decide(Mapping::Grasp, n, inner, fill, need)
    }

    /// A random `rows x cols` matrix (row-major), its rows scaled over `grade` decades;
    /// with `repeat` (and two rows or more) its second row a copy of the first.
    fn graded_matrix(
        rng: &mut Rng,
        rows: usize,
        cols: usize,
        grade: f64,
        repeat: bool,
    ) -> Vec<f64> {
        let mut m = vec![0.0; rows * cols];
        for r in 0..rows {
            let scale = 10f64.powf(-grade * r as f64 / rows as f64);
            for c in 0..cols {
                m[r * cols + c] = rng.next() * scale;
            }
        }
        if repeat && rows > 1 {
            let (a, b) = m.split_at_mut(cols);
            b[..cols].copy_from_slice(a);
        }
        m
    }

    /// The SVD's smallest and largest singular values of `m` (row-major).
    fn svd_extremes(rows: usize, cols: usize, m: &[f64]) -> (f64, f64) {
        let sv = DMatrix::from_row_slice(rows, cols, m).singular_values();
        let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
        let smax = sv.iter().copied().fold(0.0, f64::max);
        (smin, smax)
    }

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The brackets hold the SVD's singular values on random matrices, graded ones (rows
    /// scaled over ten decades) and rank-deficient ones.
    #[test]
    fn brackets_hold_the_singular_values() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for t in 0..3000 {
            let rows = 1 + (t % 21);
            let cols = 1 + (t / 21) % 21;
            let grade = (t % 5) as f64 * 2.5; // decades
                                              // Every seventh with a repeated row: rank-deficient when rows <= cols.
            let m = graded_matrix(&mut rng, rows, cols, grade, t % 7 == 0);
            let (smin, smax) = svd_extremes(rows, cols, &m);
            let b = singular_brackets(rows, cols, &m).unwrap();
            // The SVD itself is only good to ~n eps smax in absolute terms.
            let slack = 64.0 * f64::EPSILON * smax;
            assert!(
                b.min.0 <= smin + slack && smin <= b.min.1 + slack,
                "{t}: {smin} not in {:?}",
                b.min
            );
            assert!(
                b.max.0 <= smax + slack && smax <= b.max.1 + slack,
                "{t}: {smax} not in {:?}",
                b.max
            );
        }
    }

    /// An upper requirement alone (`sigma_min < hi_rel sigma_max`, the index's bound at 0
    /// from below) is shown also for matrices singular to working precision, whose Gram
    /// matrices have no factor above 0 (the shift below 0 of `Requirements::tau`), and is
    /// never shown wrongly.
    #[test]
    fn upper_requirements_alone_settle_singular_matrices() {
        let mut rng = Rng(0x5eed_0f5c_a1ab_1e00);
        let (mut singular, mut shown) = (0, 0);
        for t in 0..2000 {
            let rows = 2 + (t % 20);
            let cols = 1 + (t / 20) % 21;
            let mut m: Vec<f64> = (0..rows * cols).map(|_| rng.next()).collect();
            let deficient = t % 2 == 0 && rows <= cols;
            if deficient {
                // A repeated row: rank below rows.
                let (a, b) = m.split_at_mut(cols);
                b[..cols].copy_from_slice(a);
            }
            let (smin, smax) = svd_extremes(rows, cols, &m);
            let ratio = smin / smax;
            // Warm vectors of this matrix, as the kernels' previous candidate leaves them.
            decide_matrix(rows, cols, &m, None).unwrap();
            for hi_rel in [1e-5, ratio * 0.999, ratio * 1.001, ratio * 2.0] {
                let need = SingularLimits {
                    lo_abs: 0.0,
                    lo_rel: 0.0,
                    hi_abs: f64::INFINITY,
                    hi_rel,
                    any: false,
                };
                let certain =
                    decide_matrix(rows, cols, &m, Some(need)).unwrap() == Decision::Certain;
                assert!(
                    !certain || ratio < hi_rel,
                    "{t}: {ratio:e} shown below {hi_rel:e}"
                );
                if deficient && hi_rel == 1e-5 {
                    singular += 1;
                    shown += certain as usize;
                }
            }
        }
        assert!(singular > 100 && shown == singular, "{shown} of {singular}");
    }

    /// What [`decide`] settles is true: on random, graded and rank-deficient matrices, with
    /// lower and upper requirements just inside and just outside the exact values, a
    /// `Certain` is never contradicted by the SVD; most of the comfortable ones are settled
    /// (by the cheap bounds: the trace, the diagonal, the half inverse step, or by the
    /// costlier ones behind them).
    #[test]
    fn decide_is_never_wrong() {
        let mut rng = Rng(0xdec1_de00_0bad_f00d);
        let (mut comfortable, mut settled) = (0, 0);
        for t in 0..3000 {
            let rows = 1 + (t % 21);
            let cols = 1 + (t / 21) % 21;
            let grade = (t % 4) as f64 * 2.0; // decades
            let m = graded_matrix(&mut rng, rows, cols, grade, t % 9 == 0);
            let (smin, smax) = svd_extremes(rows, cols, &m);
            let ratio = smin / smax;
            decide_matrix(rows, cols, &m, None).unwrap();
            // Limits at these factors of the exact values: comfortable, close, one
            // violated just below, one just above; on the ratio or on sigma_min.
            let limits = [(0.5, 2.0), (0.999, 1.001), (1.001, 2.0), (0.5, 0.999)];
            for (k, &(lo, hi)) in limits.iter().chain(&limits).enumerate() {
                let rel = k < limits.len();
                let need = SingularLimits {
                    lo_abs: if rel { 0.0 } else { smin * lo },
                    lo_rel: if rel { ratio * lo } else { 0.0 },
                    hi_abs: if rel { f64::INFINITY } else { smin * hi },
                    hi_rel: if rel { ratio * hi } else { 2.0 },
                    any: false,
                };
                let certain =
                    decide_matrix(rows, cols, &m, Some(need)).unwrap() == Decision::Certain;
                let holds = smin > need.lo_abs
                    && smin < need.hi_abs
                    && ratio > need.lo_rel
                    && ratio < need.hi_rel;
                assert!(
                    !certain || holds,
                    "{t}: {need:?} shown for {smin:e}, {ratio:e}"
                );
                if k % limits.len() == 0 && ratio > 1e-6 {
                    comfortable += 1;
                    settled += certain as usize;
                }
            }
        }
        assert!(
            settled * 10 >= comfortable * 9,
            "{settled} of {comfortable} settled"
        );
    }

    /// A relative lower requirement close to 1 is shown with Gershgorin's bound of
    /// `lambda_max` where the trace (`n` times larger here) would fail it.
    #[test]
    fn tight_lower_requirements_use_gershgorin() {
        for n in 2..=12 {
            // Orthonormal rows: every singular value 1, the Gram matrix I, its trace n.
            let cols = n + 3;
            let m: Vec<f64> = (0..n * cols)
                .map(|i| if i % cols == i / cols { 1.0 } else { 0.0 })
                .collect();
            decide_matrix(n, cols, &m, None).unwrap();
            let need = SingularLimits {
                lo_abs: 0.9,
                lo_rel: 0.9,
                hi_abs: 1.1,
                hi_rel: 1.1,
                any: false,
            };
            let d = decide_matrix(n, cols, &m, Some(need)).unwrap();
            assert_eq!(d, Decision::Certain, "n = {n}");
        }
    }

    /// On grasps (four contacts on the faces of a 0.1 m cube) the brackets are tight: what
    /// makes them worth computing.
    #[test]
    fn brackets_are_tight_on_grasps() {
        use crate::model::geometry::Dim;
        use crate::model::jacobian::{grasp_matrix, stiffness_matrix};
        let mut rng = Rng(0x0fed_cba9_8765_4321);
        let mut widths = Vec::new();
        for _ in 0..2000 {
            let p: Vec<[f64; 3]> = (0..4)
                .map(|f| {
                    let mut q = [rng.next() * 0.1, rng.next() * 0.1, rng.next() * 0.1];
                    q[f % 3] = if f < 3 { 0.05 } else { -0.05 };
                    q
                })
                .collect();
            for m in [
                grasp_matrix(&p, Dim::Spatial),
                stiffness_matrix(&p, Dim::Spatial),
            ] {
                let (rows, cols) = (m.nrows(), m.ncols());
                let flat: Vec<f64> = (0..rows * cols).map(|i| m[(i / cols, i % cols)]).collect();
                let b = singular_brackets(rows, cols, &flat).unwrap();
                widths.push((b.min.1 / b.max.0 - b.min.0 / b.max.1) / (b.min.1 / b.max.0));
            }
        }
        widths.sort_by(f64::total_cmp);

        let (median, p90) = (widths[widths.len() / 2], widths[widths.len() * 9 / 10]);
        eprintln!("relative widths of the ratio: median {median:e}, 90 % {p90:e}");
        assert!(
            median < 1e-3 && p90 < 0.1,
            "median {median:e}, 90 % {p90:e}"
        );
    }
}
