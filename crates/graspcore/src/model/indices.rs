//! The five raw grasp indices of the seed's section 2 (docs/model.md, section 4).
//!
//! Index order is fixed everywhere: [`INDEX_NAMES`]. This module holds the definitions in
//! their plainest form ([`reference_raw`], SVD-based, any dimension and finger count) and the
//! two geometric indices that every path shares ([`stability`], uncertainty terms). The search
//! uses the faster, equally exact kernel of [`crate::kernel::planar`] where it applies.

use crate::model::contact::ContactModel;
use crate::model::geometry::{distance, Dim, Point};
use crate::model::jacobian::{
    grasp_matrix, grasp_matrix_model, stiffness_matrix, stiffness_matrix_model,
};
use nalgebra::DMatrix;

/// Number of raw indices.
pub const N_INDICES: usize = 5;

/// Positions of the five raw indices in a [`Raw`] and in every per-index array
/// ([`INDEX_NAMES`] order): `raw[idx::STABILITY]`, not `raw[0]`.
pub mod idx {
    /// The stability index: the grasp polygon's angles' deviation from the regular polygon's.
    pub const STABILITY: usize = 0;
    /// The uncertainty index: the contacts' mean distance from their regions' centres.
    pub const UNCERTAINTY: usize = 1;
    /// The force ratio `1 / sigma_min(G)` (as [`super::force_and_task`] gives it).
    pub const FORCE_RATIO: usize = 2;
    /// The task isotropy `sigma_min(G) / sigma_max(G)`.
    pub const TASK_ISOTROPY: usize = 3;
    /// The stiffness isotropy `sigma_min(B) / sigma_max(B)`.
    pub const STIFFNESS_ISOTROPY: usize = 4;
}

/// The largest value each raw index can take as the kernels compute it (the isotropies are
/// ratios `sigma_min / sigma_max`, at most 1); every index is at least `+0.0` (never
/// `-0.0`), so a bound at 0 or at its ceiling is one no value can pass
/// ([`crate::model::composite::Bounds::cannot_move`]).
pub const CEILINGS: [f64; N_INDICES] = [f64::INFINITY, f64::INFINITY, f64::INFINITY, 1.0, 1.0];

/// Names of the raw indices, in their fixed order.
pub const INDEX_NAMES: [&str; N_INDICES] = [
    "stability",
    "uncertainty",
    "force_ratio",
    "task_isotropy",
    "stiffness_isotropy",
];

/// Whether a smaller or a larger raw value is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Smaller is better: normalized as `(max - I) / (max - min)`.
    Minimize,
    /// Larger is better: normalized as `(I - min) / (max - min)`.
    Maximize,
}

/// Direction of each raw index, in [`INDEX_NAMES`] order.
pub const DIRECTIONS: [Direction; N_INDICES] = [
    Direction::Minimize,
    Direction::Minimize,
    Direction::Minimize,
    Direction::Maximize,
    Direction::Maximize,
];

/// How the uncertainty index measures a contact's distance from its region's centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UncertaintyMode {
    /// `norm(p - c) / h`: dimensionless, reproduces the seed's Table 3 (the default).
    #[default]
    Relative,
    /// `norm(p - c)` in metres, as the seed's eq. (2) prints it.
    Absolute,
}

/// Raw index values of one grasp, in [`INDEX_NAMES`] order.
pub type Raw = [f64; N_INDICES];

/// The angle in degrees at `cur` between the edges to `prev` and `next`, in `[0, 180]`;
/// `NaN` when an edge has zero length.
///
/// Computed as `atan2(|a x b|, a . b)`, which stays accurate for nearly straight or nearly
/// folded vertices where `acos` of the cosine loses half the digits.
#[inline]
pub fn vertex_angle(prev: &Point, cur: &Point, next: &Point) -> f64 {
    match vertex_terms(prev, cur, next) {
        Some((cross, dot)) => cross.atan2(dot).to_degrees(),
        None => f64::NAN,
    }
}

/// `(|a x b|, a . b)` for the edges `a`, `b` from `cur` to its neighbours, whose `atan2` is
/// the vertex angle; `None` when an edge vanishes.
#[inline]
pub(crate) fn vertex_terms(prev: &Point, cur: &Point, next: &Point) -> Option<(f64, f64)> {
    let a = [prev[0] - cur[0], prev[1] - cur[1], prev[2] - cur[2]];
    let b = [next[0] - cur[0], next[1] - cur[1], next[2] - cur[2]];
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cx = a[1] * b[2] - a[2] * b[1];
    let cy = a[2] * b[0] - a[0] * b[2];
    let cz = a[0] * b[1] - a[1] * b[0];
    let cross = (cx * cx + cy * cy + cz * cz).sqrt();
    if (a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0) || (b[0] == 0.0 && b[1] == 0.0 && b[2] == 0.0) {
        return None;
    }
    Some((cross, dot))
}

/// `atan2(y, x)` for `y >= 0`, in `[0, pi]`, by an odd minimax polynomial of `atan` on
/// `[0, 1]` after octant reduction: within [`APPROX_ATAN2_ERROR`] of the exact value, at a
/// fraction of its cost. Only ever used to bracket a value, never as the value.
#[inline]
pub(crate) fn approx_atan2(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let (num, den, swap) = if y <= ax {
        (y, ax, false)
    } else {
        (ax, y, true)
    };
    let a = num / den;
    let s = a * a;
    let mut r = a
        * (0.999_977_26
            + s * (-0.332_623_47
                + s * (0.193_543_46
                    + s * (-0.116_432_87 + s * (0.052_653_32 - s * 0.011_721_20)))));
    if swap {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = std::f64::consts::PI - r;
    }
    r
}

/// A bound (radians) on `|approx_atan2 - atan2|`; the tests check it on a dense grid.
pub const APPROX_ATAN2_ERROR: f64 = 5e-6;

/// Test access to the approximation and its exact counterpart.
#[doc(hidden)]
pub fn approx_atan2_for_tests(y: f64, x: f64) -> f64 {
    approx_atan2(y, x)
}

/// Absolute margin on the stability index of [`stability_interval`] (degrees of rounding
/// are far below it).
pub(crate) const ANGLE_MARGIN: f64 = 1e-10;

/// An upper bound of `asin(x)` for `0 <= x < 1`, without the library's `asin`: its series
/// `x + x^3 / 6 + 3 x^5 / 40 + ...` has coefficients of at most `1 / 6` after the first,
/// so `asin(x) <= x + x^3 / (6 (1 - x^2))` (0.02 % above it at `x = 0.2`).
#[inline]
fn asin_upper(x: f64) -> f64 {
    let x2 = x * x;
    x + x * x2 / (6.0 * (1.0 - x2))
}

/// An interval holding the stability index of every polygon whose vertex `i` lies within
/// `rp[i]` of `c[i]` (`(NaN, NaN)` below three fingers): each vertex angle of the polygon `c`
/// (by [`approx_atan2`], within [`APPROX_ATAN2_ERROR`]) turns by at most
/// `asin(ru / du) + asin(rv / dv)` (`du`, `dv` its edges, `ru`, `rv` the sums of their ends'
/// radii; bounded by [`asin_upper`]), docs/performance.md, section 1.
pub(crate) fn stability_interval(c: &[Point], rp: &[f64]) -> (f64, f64) {
    let nf = c.len();
    if nf < 3 {
        return (f64::NAN, f64::NAN);
    }
    let (bar, max) = stability_constants(nf);
    let (mut lo, mut hi) = (0.0, 0.0);
    for i in 0..nf {
        let (j, k) = neighbours(i, nf);
        // The angle of `c` by [`approx_atan2`], its error added to the turn.
        let theta = vertex_terms(&c[j], &c[i], &c[k]).map_or(f64::NAN, |(cross, dot)| {
            approx_atan2(cross, dot).to_degrees()
        });
        let (ru, rv) = (rp[j] + rp[i], rp[k] + rp[i]);
        let (du, dv) = (distance(&c[j], &c[i]), distance(&c[k], &c[i]));
        let (t_lo, t_hi) = if theta.is_finite() && ru < du && rv < dv {
            let turn =
                (asin_upper(ru / du) + asin_upper(rv / dv) + APPROX_ATAN2_ERROR).to_degrees();
            ((theta - turn).max(0.0), (theta + turn).min(180.0))
        } else {
            (0.0, 180.0)
        };
        let (a, b) = ((t_lo - bar).abs(), (t_hi - bar).abs());
        hi += a.max(b);
        if t_lo > bar || t_hi < bar {
            lo += a.min(b);
        }
    }
    ((lo / max - ANGLE_MARGIN).max(0.0), hi / max + ANGLE_MARGIN)
}

/// The vertices before and after vertex `i` of a closed polygon of `nf` vertices, without
/// the integer divisions of `%` (a run-time `nf`: tens of cycles each, twice per vertex in
/// every stability bracket and interval).
#[inline(always)]
pub(crate) fn neighbours(i: usize, nf: usize) -> (usize, usize) {
    let prev = if i == 0 { nf - 1 } else { i - 1 };
    let next = if i + 1 == nf { 0 } else { i + 1 };
    (prev, next)
}

/// `theta_bar` and `theta_max` of the stability index for `nf >= 3` fingers.
pub fn stability_constants(nf: usize) -> (f64, f64) {
    let n = nf as f64;
    let bar = 180.0 * (n - 2.0) / n;
    let max = (n - 2.0) * (180.0 - bar) + 2.0 * bar;
    (bar, max)
}

/// The stability index `I_S = sum_i |theta_i - theta_bar| / theta_max` of the grasp polygon
/// joining the contacts in finger order (closed). `NaN` for fewer than three fingers, where
/// it is undefined and left out of the composite.
pub fn stability(positions: &[Point]) -> f64 {
    let nf = positions.len();
    if nf < 3 {
        return f64::NAN;
    }
    let (bar, max) = stability_constants(nf);
    let mut sum = 0.0;
    for i in 0..nf {
        let (j, k) = neighbours(i, nf);
        let (prev, next) = (&positions[j], &positions[k]);
        sum += (vertex_angle(prev, &positions[i], next) - bar).abs();
    }
    sum / max
}

/// One contact's term of the uncertainty index: its distance from the region centre,
/// relative to the half-extent or absolute. A region of zero extent has only its centre, so
/// its relative term is 0.
#[inline]
pub fn uncertainty_term(p: &Point, centre: &Point, half_extent: f64, mode: UncertaintyMode) -> f64 {
    let d = distance(p, centre);
    match mode {
        UncertaintyMode::Absolute => d,
        UncertaintyMode::Relative => {
            if half_extent > 0.0 {
                d / half_extent
            } else {
                0.0
            }
        }
    }
}

/// The structural rank of a matrix given by its pattern of nonzero entries: `lines[i]` has
/// bit `j` set when entry `(i, j)` (or `(j, i)`: the rank is the transpose's) may be nonzero,
/// at most 64 of either. It is the size of a largest set of nonzero entries no two of which
/// share a row or a column (a maximum bipartite matching, by augmenting paths), and bounds
/// the rank of every real matrix with that pattern from above: a pattern whose structural
/// rank is below `min(rows, cols)` admits no nonsingular square submatrix of that size.
pub fn structural_rank(lines: &[u64]) -> usize {
    // matched[j]: the line matched to column j.
    let mut matched = [usize::MAX; 64];
    fn augment(i: usize, lines: &[u64], seen: &mut u64, matched: &mut [usize; 64]) -> bool {
        let mut free = lines[i] & !*seen;
        while free != 0 {
            let j = free.trailing_zeros() as usize;
            free &= free - 1;
            *seen |= 1 << j;
            if matched[j] == usize::MAX || augment(matched[j], lines, seen, matched) {
                matched[j] = i;
                return true;
            }
        }
        false
    }
    (0..lines.len())
        .filter(|&i| augment(i, lines, &mut 0, &mut matched))
        .count()
}

/// The rank cut-off factor for a `rows x cols` matrix: a smallest singular value at or
/// below `cut * largest` is rounding noise of an exactly rank-deficient matrix and counts
/// as 0 (the cut-off `numpy.linalg.matrix_rank` uses).
#[inline]
pub fn rank_cut_off(rows: usize, cols: usize) -> f64 {
    rows.max(cols) as f64 * f64::EPSILON
}

/// The level, relative to a `rows x cols` matrix's largest entry, at or below which an entry
/// is negligible for [`structurally_singular`]: `cut / (2 sqrt(rows cols))` with `cut` the
/// [`rank_cut_off`]. All of them together have a norm of at most `cut / 2` times the
/// largest singular value (docs/performance.md, section 9).
#[inline]
pub fn negligible_level(rows: usize, cols: usize) -> f64 {
    rank_cut_off(rows, cols) / (2.0 * ((rows * cols) as f64).sqrt())
}

/// Whether `m`'s pattern of entries above the [`negligible_level`] (times its largest entry)
/// alone makes it rank-deficient ([`structural_rank`] below `min(rows, cols)`). Then `m` is
/// a matrix of that rank plus the negligible entries, so by Weyl's inequality its smallest
/// singular value is at most half the rank cut-off times its largest: it counts as 0. With
/// exact zeros only (axis-aligned torsion axes) the value is exactly 0; with rounding noise
/// (radial normals on a sphere centred at the origin: every moment `p x n` is noise) it is
/// noise below the cut-off. `false` (nothing known) for a matrix with more than 64 rows and
/// columns.
pub fn structurally_singular(m: &DMatrix<f64>) -> bool {
    let (r, c) = m.shape();
    let level = negligible_level(r, c) * m.amax();
    let big = |i: usize, j: usize| m[(i, j)].abs() > level;
    let lines: Vec<u64> = if r <= 64 {
        (0..c)
            .map(|j| (0..r).filter(|&i| big(i, j)).fold(0, |a, i| a | 1 << i))
            .collect()
    } else if c <= 64 {
        (0..r)
            .map(|i| (0..c).filter(|&j| big(i, j)).fold(0, |a, j| a | 1 << j))
            .collect()
    } else {
        return false;
    };
    structural_rank(&lines) < r.min(c)
}

/// A line (row or column) of a matrix up to sign, bit for bit: its entries with the sign
/// that makes the first nonzero one positive, zeros as `+0.0`; `None` for a zero line. Two
/// lines with the same key are equal or opposite.
pub fn line_key(values: impl Iterator<Item = f64> + Clone) -> Option<Vec<u64>> {
    let first = values.clone().find(|&v| v != 0.0)?;
    let sign = if first < 0.0 { -1.0 } else { 1.0 };
    Some(
        values
            .map(|v| if v == 0.0 { 0 } else { (sign * v).to_bits() })
            .collect(),
    )
}

/// Whether `m` has fewer distinct nonzero rows, or columns, up to sign ([`line_key`]) than
/// `min(rows, cols)`: its rank is at most that number, so its smallest singular value is
/// exactly 0, whatever the rounding of its SVD (a case of [`proportional_lines`], the rule
/// [`singular_extremes`] applies; this one the kernels apply per candidate from classes
/// of the samples' lines). The case that needs it: two frictionless
/// contacts on opposite faces of a box along one line of action, whose rows of `G` are
/// exact opposites.
pub fn repeated_lines(m: &DMatrix<f64>) -> bool {
    let (r, c) = m.shape();
    let distinct = |keys: Vec<Option<Vec<u64>>>| {
        let mut keys: Vec<Vec<u64>> = keys.into_iter().flatten().collect();
        keys.sort_unstable();
        keys.dedup();
        keys.len()
    };
    let rows = distinct(
        (0..r)
            .map(|i| line_key((0..c).map(|j| m[(i, j)])))
            .collect(),
    );
    let cols = distinct(
        (0..c)
            .map(|j| line_key((0..r).map(|i| m[(i, j)])))
            .collect(),
    );
    rows.min(cols) < r.min(c)
}

/// Whether `m` has fewer nonzero rows, or columns, that are not exact multiples of one
/// another than `min(rows, cols)`: its rank is at most their number, so its smallest
/// singular value is exactly 0. Lines `u` and `v` with the same zeros are multiples when
/// `u_i v_k = u_k v_i` exactly for every `i` (`k` the first nonzero entry), each product
/// compared with its rounding error (`TwoProduct` by a fused multiply-add, exact where the
/// products do not underflow: below `2^-968` they count as not equal). [`repeated_lines`]
/// is the case of the factor `-1` or `1`; the case that needs the others: frictionless
/// contacts on two pairs of opposite faces of a box at equal heights, whose moment columns
/// are multiples of the force columns.
pub fn proportional_lines(m: &DMatrix<f64>) -> bool {
    let (r, c) = m.shape();
    let small = r.min(c);
    // The columns as stored (column-major), the rows copied out.
    let rows: Vec<f64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| m[(i, j)]))
        .collect();
    directions(&rows, r, c, small) < small || directions(m.as_slice(), c, r, small) < small
}

/// The number of distinct directions (classes of exact multiples) among the nonzero ones of
/// the `count` lines of `len` entries in `lines` (line `l` at `l * len..`), counted up to
/// `enough`.
fn directions(lines: &[f64], count: usize, len: usize, enough: usize) -> usize {
    let line = |l: usize| &lines[l * len..(l + 1) * len];
    let mut reps: Vec<usize> = Vec::with_capacity(enough);
    for l in 0..count {
        let u = line(l);
        let Some(k) = u.iter().position(|&x| x != 0.0) else {
            continue;
        };
        // `u = (u_k / v_k) v` exactly: the same zeros, and `u_i v_k = u_k v_i` for every
        // `i` (trivially at `k`; a product that differs after rounding differs exactly, so
        // most lines fail at their first entry past `k` without a fused multiply-add).
        let multiple = |rep: usize| {
            let v = line(rep);
            v[k] != 0.0
                && u.iter().zip(v).enumerate().all(|(i, (&a, &b))| {
                    (a == 0.0) == (b == 0.0)
                        && (i == k || a == 0.0 || same_product(a, v[k], u[k], b))
                })
        };
        if !reps.iter().any(|&rep| multiple(rep)) {
            reps.push(l);
            if reps.len() >= enough {
                break;
            }
        }
    }
    reps.len()
}

/// Whether `a b = c d` exactly: the rounded products and their exact rounding errors
/// agree. `false` where that cannot be told (a product below `2^-968`, whose error may
/// not be representable, or not finite).
fn same_product(a: f64, b: f64, c: f64, d: f64) -> bool {
    const TINY: f64 = 4.5e-292; // above 2^-968
    let (p, q) = (a * b, c * d);
    p == q && p.is_finite() && p.abs() > TINY && a.mul_add(b, -p) == c.mul_add(d, -q)
}

/// The smallest and largest of the `min(rows, cols)` singular values of `m`.
///
/// A smallest value at or below the [`rank_cut_off`] times the largest is rounding noise of
/// an exactly rank-deficient matrix (e.g. collinear spatial contacts) and is returned as 0;
/// so is the smallest value of a [`structurally_singular`] matrix, e.g. the stiffness
/// mapping of soft fingers whose torsion axes repeat, or the grasp matrix of frictionless
/// contacts with radial normals on a sphere, and of a matrix with [`proportional_lines`].
/// Those are known to be singular without an SVD, which they skip: they return `(0, 0)`
/// (the indices do not depend on the largest value when the smallest is 0: the force
/// ratio is infinite and the isotropies 0, [`force_and_task`], [`ratio`]).
pub fn singular_extremes(m: DMatrix<f64>) -> (f64, f64) {
    if structurally_singular(&m) || proportional_lines(&m) {
        return (0.0, 0.0);
    }
    let cut = rank_cut_off(m.nrows(), m.ncols());
    let s = m.singular_values();
    let mut lo = f64::INFINITY;
    let mut hi = 0.0_f64;
    for &v in s.iter() {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo <= cut * hi {
        lo = 0.0;
    }
    (lo, hi)
}

/// `(force_ratio, task_isotropy)` from the extreme singular values of `G`.
#[inline]
pub fn force_and_task(lambda_min: f64, lambda_max: f64) -> (f64, f64) {
    if lambda_min > 0.0 {
        (1.0 / lambda_min, lambda_min / lambda_max)
    } else {
        (f64::INFINITY, 0.0)
    }
}

/// `sigma_min / sigma_max` of `B`, 0 when `B` vanishes.
#[inline]
pub fn ratio(lo: f64, hi: f64) -> f64 {
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// All five raw indices of one grasp by their definitions: SVDs of the dense `G` and `B`.
///
/// `uncertainty` is the already-averaged uncertainty index of the grasp.
pub fn reference_raw(positions: &[Point], dim: Dim, uncertainty: f64) -> Raw {
    let (gmin, gmax) = singular_extremes(grasp_matrix(positions, dim));
    let (force, task) = force_and_task(gmin, gmax);
    let (bmin, bmax) = singular_extremes(stiffness_matrix(positions, dim));
    [
        stability(positions),
        uncertainty,
        force,
        task,
        ratio(bmin, bmax),
    ]
}

/// All five raw indices of one grasp under a contact model (normals as the model needs).
pub fn reference_raw_model(
    positions: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    model: ContactModel,
    uncertainty: f64,
) -> Raw {
    if model == ContactModel::PointFriction {
        return reference_raw(positions, dim, uncertainty);
    }
    let (gmin, gmax) = singular_extremes(grasp_matrix_model(positions, normals, dim, model));
    let (force, task) = force_and_task(gmin, gmax);
    let (bmin, bmax) = singular_extremes(stiffness_matrix_model(positions, normals, dim, model));
    [
        stability(positions),
        uncertainty,
        force,
        task,
        ratio(bmin, bmax),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilateral_triangle_is_perfectly_stable() {
        let pts: Vec<Point> = (0..3)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0 + 0.3;
                [0.04 * a.cos(), 0.04 * a.sin(), 0.0]
            })
            .collect();
        assert!(stability(&pts).abs() < 1e-12);
    }

    #[test]
    fn collapsed_triangle_reaches_theta_max() {
        // Collinear, finger 2 in the middle: angles 0, 180, 0 -> (60 + 120 + 60) / 240 = 1.
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert!((stability(&pts) - 1.0).abs() < 1e-15);
        assert_eq!(stability_constants(3), (60.0, 240.0));
        assert_eq!(stability_constants(4), (90.0, 360.0));
    }

    #[test]
    fn square_has_right_angles() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert!(stability(&pts).abs() < 1e-14);
        assert!(stability(&pts[..2]).is_nan());
    }

    #[test]
    fn structural_rank_is_a_maximum_matching() {
        // A diagonal: full rank; a repeated single column: rank 1.
        assert_eq!(structural_rank(&[0b001, 0b010, 0b100]), 3);
        assert_eq!(structural_rank(&[0b1, 0b1, 0b1]), 1);
        // Greedy matching of line 0 to column 0 must be undone: 0 -> {0,1}, 1 -> {0}.
        assert_eq!(structural_rank(&[0b11, 0b01]), 2);
        // Three lines confined to two columns.
        assert_eq!(structural_rank(&[0b0110, 0b0100, 0b0010, 0b1001]), 3);
        assert_eq!(structural_rank(&[]), 0);
        assert_eq!(structural_rank(&[0, 0]), 0);
    }

    #[test]
    fn structurally_singular_matrices_have_lowest_singular_value_zero() {
        // The two upper rows share their only nonzero column: rank <= 2 whatever the values.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 2.5, 0.0, 0.0, 0.3, 0.7, 0.9]);
        assert!(structurally_singular(&m));
        assert!(structurally_singular(&m.transpose()));
        assert_eq!(singular_extremes(m).0, 0.0);
        // A full pattern is not, though this one's rank is 1 (only the pattern counts).
        let ones = DMatrix::from_element(3, 4, 1.0);
        assert!(!structurally_singular(&ones));
        // A wide matrix: rank at most its rows.
        let wide = DMatrix::from_row_slice(2, 4, &[0.0, 1.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0]);
        assert!(structurally_singular(&wide));
        let eye = DMatrix::<f64>::identity(5, 5);
        assert!(!structurally_singular(&eye));
        assert_eq!(singular_extremes(eye), (1.0, 1.0));
    }

    /// Equal or opposite lines bound the rank: two opposite rows of a 2 x 3 matrix, three
    /// equal columns of a 3 x 3 one; zero lines do not count; distinct lines do not.
    #[test]
    fn repeated_lines_bound_the_rank() {
        let m = DMatrix::from_row_slice(2, 3, &[0.3, -1.7, 2.0, -0.3, 1.7, -2.0]);
        assert!(repeated_lines(&m));
        assert_eq!(singular_extremes(m).0, 0.0);
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 2.0, 2.0, 2.0]);
        assert!(repeated_lines(&m));
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        assert!(repeated_lines(&m));
        // Equal up to a scale is not equal: left to the cut-off.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(!repeated_lines(&m));
        assert!(!repeated_lines(&DMatrix::<f64>::identity(4, 4)));
        assert_eq!(
            line_key([0.0, -2.0, 1.0].into_iter()),
            line_key([-0.0, 2.0, -1.0].into_iter())
        );
        assert_eq!(line_key([0.0, -0.0].into_iter()), None);
    }

    /// Lines that are exact multiples of one another bound the rank; products equal only
    /// after rounding do not make lines multiples.
    #[test]
    fn proportional_lines_bound_the_rank() {
        // Rows 2 and 1 are multiples (factor 2), repeated_lines leaves that to the cut-off.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(proportional_lines(&m) && !repeated_lines(&m));
        assert_eq!(singular_extremes(m), (0.0, 0.0));
        // Every repeated line is a proportional one.
        let m = DMatrix::from_row_slice(2, 3, &[0.3, -1.7, 2.0, -0.3, 1.7, -2.0]);
        assert!(proportional_lines(&m));
        // Full rank, and the same pattern: not.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.5]);
        assert!(!proportional_lines(&m));
        assert!(singular_extremes(m).0 > 0.0);
        assert!(!proportional_lines(&DMatrix::<f64>::identity(4, 4)));
        // (1 + e)(1 - e) = 1 - e^2 rounds to 1 = 1 * 1, but is not 1.
        let e = f64::EPSILON;
        assert_eq!((1.0 + e) * (1.0 - e), 1.0);
        assert!(!same_product(1.0 + e, 1.0 - e, 1.0, 1.0));
        assert!(same_product(3.0, 0.1, 0.1, 3.0) && same_product(-0.5, 0.3, 0.15, -1.0));
        // Products that underflow cannot be told apart.
        assert!(!same_product(1e-200, 1e-200, 1e-200, 1e-200));
        // Frictionless contacts on opposite faces of a box at equal heights (z), on both
        // pairs: the moment columns are multiples of the force columns, the rank 3 of 4,
        // whatever the other coordinates (no two rows repeat).
        let positions = [
            [0.04, 0.013, 0.007],
            [-0.04, -0.009, 0.007],
            [0.021, 0.03, -0.011],
            [-0.017, -0.03, -0.011],
        ];
        let normals = [
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let g = grasp_matrix_model(
            &positions,
            Some(&normals),
            Dim::Spatial,
            ContactModel::Frictionless,
        );
        assert!(!repeated_lines(&g) && !structurally_singular(&g));
        assert!(proportional_lines(&g));
        let s = g.singular_values();
        assert!(s.min() < 1e-15 * s.max(), "{s:?}");
        assert_eq!(singular_extremes(g), (0.0, 0.0));
        // One height moved: full rank.
        let mut moved = positions;
        moved[3][2] = -0.012;
        let g = grasp_matrix_model(
            &moved,
            Some(&normals),
            Dim::Spatial,
            ContactModel::Frictionless,
        );
        assert!(!proportional_lines(&g));
        assert!(singular_extremes(g).0 > 1e-4);
    }

    /// The cheap bound of the vertex turns is above the library's `asin` on a dense grid of
    /// `[0, 1)`: strictly where its margin (`~0.09 x^5`) exceeds the rounding, within a few
    /// ulps below (which `ANGLE_MARGIN` covers, as it covers the library's) elsewhere; and
    /// close to it where turns are small.
    #[test]
    fn asin_upper_bounds_asin() {
        for i in 0..100_000 {
            let x = i as f64 / 100_000.0;
            let (b, a) = (asin_upper(x), x.asin());
            assert!(b >= a * (1.0 - 4.0 * f64::EPSILON), "{x}: {b} < {a}");
            if x >= 0.01 {
                assert!(b > a, "{x}: {b} <= {a}");
            }
            if x <= 0.5 {
                assert!(b <= a * 1.01, "{x}: {b} far above {a}");
            }
        }
    }

    /// Entries at or below the negligible level count as zeros, and what they leave is
    /// within half the cut-off: frictionless contacts on a sphere centred at the origin
    /// (radial normals, every moment rounding noise) have a rank-3 pattern of 4 columns.
    #[test]
    fn negligible_entries_count_as_zeros() {
        let dirs: [[f64; 3]; 4] = [
            [0.3, -0.5, 0.81],
            [-0.7, 0.2, -0.4],
            [0.1, 0.9, 0.35],
            [0.6, 0.45, -0.66],
        ];
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        for d in dirs {
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let u = [d[0] / len, d[1] / len, d[2] / len];
            positions.push([0.04 * u[0], 0.04 * u[1], 0.04 * u[2]]);
            normals.push([-u[0], -u[1], -u[2]]);
        }
        let g = grasp_matrix_model(
            &positions,
            Some(&normals),
            Dim::Spatial,
            ContactModel::Frictionless,
        );
        assert!(structurally_singular(&g));
        let s = g.singular_values();
        let cut = rank_cut_off(g.nrows(), g.ncols());
        assert!(s.min() <= cut / 2.0 * s.max());
        assert_eq!(singular_extremes(g.clone()).0, 0.0);
        // Entries just above the level are not negligible: the same pattern, full rank.
        let level = negligible_level(2, 2);
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.5 * level]);
        assert!(!structurally_singular(&m));
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, level]);
        assert!(structurally_singular(&m));
    }
}
