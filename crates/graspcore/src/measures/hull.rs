//! A d-dimensional convex hull (Quickhull with simplicial facets), for the grasp wrench
//! spaces: `D = 3` for planar grasps, `D = 6` for spatial ones.
//!
//! Start at [`convex_hull`]. The point set is first checked for full rank by a pivoted
//! Gram-Schmidt pass (a rank-revealing QR): it picks the point farthest from the affine hull
//! of those picked so far, `D + 1` times; when the farthest is within the tolerance the set
//! is flat and the answer is [`Hull::Flat`], never a failure. Otherwise the picked points are
//! the initial simplex and Quickhull adds the farthest outside point of some facet until no
//! point lies outside any facet by more than the tolerance.
//!
//! The tolerance is [`TOLERANCE_REL`] times the largest absolute coordinate of the input.
//! Points within it of a facet's hyperplane count as inside: a point exactly coplanar with a
//! facet (the cone edges of one contact all lie on a 2-flat, so wrench sets are full of such
//! coincidences) never creates a sliver facet, and the hull it returns differs from the exact
//! one by at most the tolerance. Facets are simplices (`D` vertices each); coplanar neighbours
//! are not merged, which changes neither the volume nor the facet offsets. Facet
//! hyperplanes come from a Householder QR of the edge vectors and are oriented by an interior
//! point, the centroid of the initial simplex.
//!
//! Should the facet graph ever come out inconsistent (a ridge not shared by exactly two new
//! facets, which only numerically pathological input can cause), the hull is retried with a
//! hundredfold tolerance, twice, before [`HullError`] is returned.

use crate::model::geometry::dot_n as dot;
use std::fmt;

/// The relative tolerance of the hull: distances below `TOLERANCE_REL * max |coordinate|`
/// count as zero.
pub const TOLERANCE_REL: f64 = 1e-11;

/// The hull could not be built consistently, even with a larger tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HullError;

impl fmt::Display for HullError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the convex hull came out inconsistent (numerically degenerate input)"
        )
    }
}

impl std::error::Error for HullError {}

/// One facet of a full-dimensional hull: `normal . x <= offset` for every point of the hull.
#[derive(Debug, Clone, PartialEq)]
pub struct Facet<const D: usize> {
    /// Indices of the facet's `D` vertices in the input.
    pub vertices: [usize; D],
    /// The outward unit normal.
    pub normal: [f64; D],
    /// The signed distance of the facet's hyperplane from the origin along `normal`.
    pub offset: f64,
    /// `(D - 1)!` times the facet's `(D - 1)`-volume.
    scaled_area: f64,
}

/// A convex hull, or the statement that the points do not span `D` dimensions.
#[derive(Debug, Clone, PartialEq)]
pub enum Hull<const D: usize> {
    /// The points lie within the tolerance of a hyperplane (or there are fewer than `D + 1`).
    Flat,
    /// A full-dimensional hull.
    Full {
        /// Its facets.
        facets: Vec<Facet<D>>,
        /// A point strictly inside it.
        interior: [f64; D],
        /// The absolute tolerance used.
        tolerance: f64,
    },
}

impl<const D: usize> Hull<D> {
    /// The `D`-volume: 0 for a flat hull.
    pub fn volume(&self) -> f64 {
        match self {
            Hull::Flat => 0.0,
            Hull::Full {
                facets, interior, ..
            } => {
                let mut fact = 1.0;
                for k in 2..=D {
                    fact *= k as f64;
                }
                facets
                    .iter()
                    .map(|f| f.scaled_area * (f.offset - dot(&f.normal, interior)).max(0.0))
                    .sum::<f64>()
                    / fact
            }
        }
    }

    /// The radius of the largest ball about the origin inside the hull: the smallest facet
    /// offset when the origin is inside by more than the tolerance, else 0 (also for a flat
    /// hull).
    pub fn inner_radius(&self) -> f64 {
        match self {
            Hull::Flat => 0.0,
            Hull::Full {
                facets, tolerance, ..
            } => {
                let m = facets
                    .iter()
                    .map(|f| f.offset)
                    .fold(f64::INFINITY, f64::min);
                if m > *tolerance {
                    m
                } else {
                    0.0
                }
            }
        }
    }

    /// Whether the origin lies inside the hull by more than the tolerance.
    pub fn contains_origin(&self) -> bool {
        self.inner_radius() > 0.0
    }

    /// The indices of the hull's vertices, sorted, without repeats (empty when flat).
    pub fn vertex_indices(&self) -> Vec<usize> {
        match self {
            Hull::Flat => Vec::new(),
            Hull::Full { facets, .. } => {
                let mut v: Vec<usize> = facets.iter().flat_map(|f| f.vertices).collect();
                v.sort_unstable();
                v.dedup();
                v
            }
        }
    }
}

#[inline]
fn sub<const D: usize>(a: &[f64; D], b: &[f64; D]) -> [f64; D] {
    let mut out = [0.0; D];
    for k in 0..D {
        out[k] = a[k] - b[k];
    }
    out
}

/// The unit vector orthogonal to the first `D - 1` columns of `cols`, and the product of
/// the absolute diagonal of their QR factor `R` (the `(D - 1)`-volume of the parallelotope
/// they span). Householder QR; `None` when a column is exactly dependent on the previous
/// ones.
pub(crate) fn null_vector<const D: usize>(cols: &[[f64; D]; D]) -> Option<([f64; D], f64)> {
    let mut a = *cols;
    let mut vs = [[0.0; D]; D];
    let mut betas = [0.0; D];
    let mut measure = 1.0;
    for j in 0..D.saturating_sub(1) {
        let norm2: f64 = a[j][j..D].iter().map(|x| x * x).sum();
        let norm = norm2.sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return None;
        }
        let alpha = if a[j][j] > 0.0 { -norm } else { norm };
        let mut v = [0.0; D];
        v[j..D].copy_from_slice(&a[j][j..D]);
        v[j] -= alpha;
        let vv: f64 = v[j..D].iter().map(|x| x * x).sum();
        measure *= norm;
        if vv > 0.0 {
            let beta = 2.0 / vv;
            for col in a.iter_mut().take(D - 1).skip(j + 1) {
                let s: f64 = (j..D).map(|i| v[i] * col[i]).sum::<f64>() * beta;
                for i in j..D {
                    col[i] -= s * v[i];
                }
            }
            betas[j] = beta;
        }
        vs[j] = v;
    }
    // u = H_0 H_1 ... H_{D-2} e_{D-1}
    let mut u = [0.0; D];
    u[D - 1] = 1.0;
    for j in (0..D.saturating_sub(1)).rev() {
        let v = &vs[j];
        let s: f64 = (j..D).map(|i| v[i] * u[i]).sum::<f64>() * betas[j];
        for i in j..D {
            u[i] -= s * v[i];
        }
    }
    let len = dot(&u, &u).sqrt();
    if len.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !len.is_finite() {
        return None;
    }
    for x in &mut u {
        *x /= len;
    }
    Some((u, measure))
}

/// The hyperplane through `D` points, oriented away from `interior`.
fn plane<const D: usize>(
    pts: &[[f64; D]],
    verts: &[usize; D],
    interior: &[f64; D],
) -> Option<([f64; D], f64, f64)> {
    let base = &pts[verts[0]];
    let mut cols = [[0.0; D]; D];
    for j in 1..D {
        cols[j - 1] = sub(&pts[verts[j]], base);
    }
    let (mut n, area) = null_vector(&cols)?;
    let mut off = verts.iter().map(|&v| dot(&n, &pts[v])).sum::<f64>() / D as f64;
    if dot(&n, interior) > off {
        for x in &mut n {
            *x = -*x;
        }
        off = -off;
    }
    Some((n, off, area))
}

/// Marks a ridge-table slot whose two facets have been paired.
const MATCHED: usize = usize::MAX - 1;

/// Sorts `verts` ascending, carrying `nbr` along (insertion sort; `D` is small).
fn sort_pairs<const D: usize>(verts: &mut [usize; D], nbr: &mut [usize; D]) {
    for i in 1..D {
        let mut j = i;
        while j > 0 && verts[j - 1] > verts[j] {
            verts.swap(j - 1, j);
            nbr.swap(j - 1, j);
            j -= 1;
        }
    }
}

struct Work<const D: usize> {
    verts: [usize; D],
    nbr: [usize; D],
    normal: [f64; D],
    offset: f64,
    area: f64,
    alive: bool,
    outside: Vec<usize>,
    far: usize,
    far_dist: f64,
    mark: u64,
}

impl<const D: usize> Work<D> {
    #[inline]
    fn dist(&self, p: &[f64; D]) -> f64 {
        dot(&self.normal, p) - self.offset
    }

    fn take(&mut self, q: usize, d: f64) {
        if self.outside.is_empty() || d > self.far_dist {
            self.far = q;
            self.far_dist = d;
        }
        self.outside.push(q);
    }
}

/// The convex hull of `points` (see the module docs).
///
/// # Errors
/// [`HullError`] when the facet graph cannot be built consistently even with a tolerance
/// 10^4 times the default (numerically pathological input).
pub fn convex_hull<const D: usize>(points: &[[f64; D]]) -> Result<Hull<D>, HullError> {
    let scale = points
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if !scale.is_finite() {
        return Err(HullError);
    }
    let mut tol = TOLERANCE_REL * scale;
    for _ in 0..3 {
        match quickhull(points, tol) {
            Some(h) => return Ok(h),
            None => tol *= 100.0,
        }
    }
    Err(HullError)
}

/// Pivoted Gram-Schmidt: `D + 1` affinely independent points, or `None` when the set is flat.
fn initial_simplex<const D: usize>(pts: &[[f64; D]], tol: f64) -> Option<Vec<usize>> {
    if pts.len() < D + 1 || D == 0 {
        return None;
    }
    // Start at the point with the smallest first coordinate (a vertex of the hull).
    let mut first = 0;
    for (i, p) in pts.iter().enumerate() {
        if p[0] < pts[first][0] {
            first = i;
        }
    }
    let origin = pts[first];
    let mut chosen = vec![first];
    let mut basis: Vec<[f64; D]> = Vec::with_capacity(D);
    for _ in 0..D {
        let mut best = (0.0, usize::MAX, [0.0; D]);
        for (i, p) in pts.iter().enumerate() {
            let mut r = sub(p, &origin);
            for _ in 0..2 {
                for b in &basis {
                    let s = dot(b, &r);
                    for k in 0..D {
                        r[k] -= s * b[k];
                    }
                }
            }
            let len = dot(&r, &r).sqrt();
            if len > best.0 {
                best = (len, i, r);
            }
        }
        if best.1 == usize::MAX || best.0 <= tol {
            return None;
        }
        let mut b = best.2;
        for x in &mut b {
            *x /= best.0;
        }
        basis.push(b);
        chosen.push(best.1);
    }
    Some(chosen)
}

/// One Quickhull run at tolerance `tol`; `None` when the facet graph came out inconsistent.
fn quickhull<const D: usize>(pts: &[[f64; D]], tol: f64) -> Option<Hull<D>> {
    let Some(simplex) = initial_simplex(pts, tol) else {
        return Some(Hull::Flat);
    };
    let mut interior = [0.0; D];
    for &s in &simplex {
        for k in 0..D {
            interior[k] += pts[s][k];
        }
    }
    for x in &mut interior {
        *x /= (D + 1) as f64;
    }
    let mut facets: Vec<Work<D>> = Vec::with_capacity(8 * (D + 1));
    for skip in 0..=D {
        let mut verts = [0; D];
        let mut nbr = [0; D];
        let mut k = 0;
        for (j, &s) in simplex.iter().enumerate() {
            if j != skip {
                verts[k] = s;
                nbr[k] = j; // the facet opposite vertex j omits simplex vertex j
                k += 1;
            }
        }
        sort_pairs(&mut verts, &mut nbr);
        let (normal, offset, area) = plane(pts, &verts, &interior)?;
        facets.push(Work {
            verts,
            nbr,
            normal,
            offset,
            area,
            alive: true,
            outside: Vec::new(),
            far: 0,
            far_dist: 0.0,
            mark: 0,
        });
    }
    let mut is_vertex = vec![false; pts.len()];
    for &s in &simplex {
        is_vertex[s] = true;
    }
    for (q, p) in pts.iter().enumerate() {
        if is_vertex[q] {
            continue;
        }
        let mut best = (tol, usize::MAX);
        for (fi, f) in facets.iter().enumerate() {
            let d = f.dist(p);
            if d > best.0 {
                best = (d, fi);
            }
        }
        if best.1 != usize::MAX {
            facets[best.1].take(q, best.0);
        }
    }
    let mut pending: Vec<usize> = (0..facets.len())
        .filter(|&f| !facets[f].outside.is_empty())
        .collect();
    let mut stamp: u64 = 0;
    let mut visible: Vec<usize> = Vec::new();
    let mut horizon: Vec<(usize, usize)> = Vec::new();
    let mut created: Vec<usize> = Vec::new();
    let mut ridges: Vec<(u128, usize, usize)> = Vec::new();
    let mut table: Vec<(u128, usize, usize)> = Vec::new();
    let bits = 125 / D.saturating_sub(1).max(1);
    if bits < 64 && pts.len() >= (1usize << bits) {
        return None;
    }
    let mut orphans: Vec<usize> = Vec::new();
    while let Some(f0) = pending.pop() {
        if !facets[f0].alive || facets[f0].outside.is_empty() {
            continue;
        }
        let p_idx = facets[f0].far;
        let p = pts[p_idx];
        stamp += 2;
        let (vis_mark, hid_mark) = (stamp, stamp + 1);
        visible.clear();
        horizon.clear();
        visible.push(f0);
        facets[f0].mark = vis_mark;
        let mut head = 0;
        while head < visible.len() {
            let f = visible[head];
            head += 1;
            for k in 0..D {
                let nb = facets[f].nbr[k];
                let m = facets[nb].mark;
                if m == vis_mark {
                    continue;
                }
                if m == hid_mark {
                    horizon.push((f, k));
                    continue;
                }
                if facets[nb].dist(&p) > tol {
                    facets[nb].mark = vis_mark;
                    visible.push(nb);
                } else {
                    facets[nb].mark = hid_mark;
                    horizon.push((f, k));
                }
            }
        }
        // The cone of new facets from p over the horizon ridges.
        created.clear();
        ridges.clear();
        for &(f, k) in &horizon {
            let mut verts = facets[f].verts;
            verts[k] = p_idx;
            let nb = facets[f].nbr[k];
            let id = facets.len();
            let mut nbr = [usize::MAX; D];
            nbr[k] = nb;
            let slot = facets[nb].nbr.iter().position(|&x| x == f)?;
            facets[nb].nbr[slot] = id;
            sort_pairs(&mut verts, &mut nbr);
            let (normal, offset, area) = plane(pts, &verts, &interior)?;
            facets.push(Work {
                verts,
                nbr,
                normal,
                offset,
                area,
                alive: true,
                outside: Vec::new(),
                far: 0,
                far_dist: 0.0,
                mark: 0,
            });
            created.push(id);
            for j in 0..D {
                if verts[j] == p_idx {
                    continue;
                }
                // verts is sorted, so the ridge without vertex j is too: pack it
                let mut key: u128 = 0;
                for (i, &v) in verts.iter().enumerate() {
                    if i != j {
                        key = (key << bits) | v as u128;
                    }
                }
                ridges.push((key, id, j));
            }
        }
        // Pair the ridges through p: an open-addressing table keyed by the packed ridge.
        let cap = (2 * ridges.len()).next_power_of_two().max(16);
        let shift = 64 - cap.trailing_zeros();
        table.clear();
        table.resize(cap, (0, usize::MAX, 0));
        for &(key, id, j) in &ridges {
            let mut h = (key ^ (key >> 64)) as u64;
            h = h.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let mut slot = (h >> shift) as usize;
            loop {
                let (k2, f2, j2) = table[slot];
                if f2 == usize::MAX {
                    table[slot] = (key, id, j);
                    break;
                }
                if k2 == key {
                    if f2 == MATCHED {
                        return None; // a ridge shared by more than two new facets
                    }
                    facets[id].nbr[j] = f2;
                    facets[f2].nbr[j2] = id;
                    table[slot].1 = MATCHED;
                    break;
                }
                slot = (slot + 1) & (cap - 1);
            }
        }
        if table
            .iter()
            .any(|&(_, f, _)| f != usize::MAX && f != MATCHED)
        {
            return None; // a ridge of only one new facet
        }
        // Hand the visible facets' outside points to the new facets.
        orphans.clear();
        for &f in &visible {
            facets[f].alive = false;
            orphans.append(&mut facets[f].outside);
        }
        is_vertex[p_idx] = true;
        for &q in &orphans {
            if is_vertex[q] {
                continue;
            }
            for &c in &created {
                let d = facets[c].dist(&pts[q]);
                if d > tol {
                    facets[c].take(q, d);
                    break;
                }
            }
        }
        for &c in &created {
            if !facets[c].outside.is_empty() {
                pending.push(c);
            }
        }
    }
    let out = facets
        .into_iter()
        .filter(|f| f.alive)
        .map(|f| Facet {
            vertices: f.verts,
            normal: f.normal,
            offset: f.offset,
            scaled_area: f.area,
        })
        .collect();
    Some(Hull::Full {
        facets: out,
        interior,
        tolerance: tol,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_volume_and_radius() {
        let mut pts = Vec::new();
        for a in [-1.0, 1.0] {
            for b in [-1.0, 1.0] {
                for c in [-1.0, 1.0] {
                    pts.push([a, b, c]);
                }
            }
        }
        pts.push([0.2, 0.1, -0.3]);
        let h = convex_hull(&pts).unwrap();
        assert!((h.volume() - 8.0).abs() < 1e-12);
        assert!((h.inner_radius() - 1.0).abs() < 1e-12);
        assert_eq!(h.vertex_indices().len(), 8);
    }

    #[test]
    fn flat_and_tiny_sets_are_flat() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert_eq!(convex_hull(&pts).unwrap(), Hull::Flat);
        assert_eq!(convex_hull::<3>(&pts[..2]).unwrap(), Hull::Flat);
        assert_eq!(Hull::<3>::Flat.volume(), 0.0);
    }

    #[test]
    fn six_dimensional_cross_polytope() {
        let mut pts = Vec::new();
        for k in 0..6 {
            for s in [-1.0, 1.0] {
                let mut p = [0.0; 6];
                p[k] = s;
                pts.push(p);
            }
        }
        let h = convex_hull(&pts).unwrap();
        // volume 2^6 / 6!, inradius 1 / sqrt(6)
        assert!((h.volume() - 64.0 / 720.0).abs() < 1e-13);
        assert!((h.inner_radius() - 1.0 / 6f64.sqrt()).abs() < 1e-13);
    }
}
