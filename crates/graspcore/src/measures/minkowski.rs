//! The Ferrari-Canny epsilon of the L-infinity grasp wrench space, the Minkowski sum
//! `W = P_1 + ... + P_nf` of the per-contact hulls `P_i = conv(cone-edge wrenches of i)`,
//! without building its hull.
//!
//! The support function of a Minkowski sum is the sum of the parts' support functions,
//! `h(u) = sum_i max_j u . w_ij`, and the largest origin-centred ball inside a convex body
//! with the origin inside has radius `min_{|u| = 1} h(u)`, attained at a facet normal. A
//! facet of `W` is the sum of faces `F_i(u)` of the parts whose directions span `D - 1`
//! dimensions; each `P_i` is a polygon (spatial: a regular `k`-gon on a 2-flat) or a segment
//! (planar), whose faces are its vertices, edges and itself. So every facet normal is
//! orthogonal to `D - 1` independent directions chosen as: nothing, one edge direction, or
//! the polygon's plane, per contact. Enumerating these choices gives a finite set of
//! candidate normals containing every facet normal; since `h(u)` bounds the radius from
//! above for *any* unit `u`, the minimum of `min(h(u), h(-u))` over the candidates is the
//! radius exactly, and spurious candidates cannot lower it. A sum that is not
//! full-dimensional has no candidate (radius 0) or a candidate with `h(u) + h(-u) = 0`
//! (radius <= 0, reported as 0). Planar sums are zonotopes: the candidates are the
//! `nf (nf - 1) / 2` normals of pairs of segments.

use super::hull::null_vector;
use crate::error::{GraspError, Result};
use crate::model::geometry::dot_n as dot;

/// The most candidate normals one grasp may need (about a second of work per grasp).
pub const MAX_CANDIDATES: u64 = 2_000_000;

/// How many candidate normals the enumeration visits for `nf` contacts whose parts have
/// face dimension `part_dim` (1 planar, 2 spatial) and `edges` edges each, in `D`.
pub fn candidate_count(nf: usize, part_dim: usize, edges: u64, d: usize) -> u64 {
    // ways[s] = number of choices over the contacts seen so far using s directions
    let target = d - 1;
    let mut ways = vec![0u64; target + 1];
    ways[0] = 1;
    for _ in 0..nf {
        let mut next = vec![0u64; target + 1];
        for s in 0..=target {
            if ways[s] == 0 {
                continue;
            }
            next[s] = next[s].saturating_add(ways[s]);
            if s < target {
                next[s + 1] = next[s + 1].saturating_add(ways[s].saturating_mul(edges));
            }
            if part_dim == 2 && s + 2 <= target {
                next[s + 2] = next[s + 2].saturating_add(ways[s]);
            }
        }
        ways = next;
    }
    ways[target]
}

struct Parts<'a, const D: usize> {
    groups: &'a [Vec<[f64; D]>],
    /// Per contact: its edge directions.
    edges: Vec<Vec<[f64; D]>>,
    /// Per contact: whether it is a 2-D polygon (its plane is a choice).
    polygon: Vec<bool>,
}

/// The epsilon of the Minkowski sum of the convex polygons / segments `groups` (each
/// group's points in cyclic order), 0 unless the origin is inside by more than `tol`.
///
/// # Errors
/// [`GraspError::InvalidArgument`] when more than [`MAX_CANDIDATES`] candidate normals would
/// be needed (too many contacts or cone edges).
pub fn epsilon_minkowski<const D: usize>(groups: &[Vec<[f64; D]>], tol: f64) -> Result<f64> {
    let mut edges = Vec::with_capacity(groups.len());
    let mut polygon = Vec::with_capacity(groups.len());
    let mut most = 0u64;
    for g in groups {
        let k = g.len();
        let mut e = Vec::new();
        if k == 2 {
            e.push(sub(&g[1], &g[0]));
        } else if k >= 3 {
            for j in 0..k {
                e.push(sub(&g[(j + 1) % k], &g[j]));
            }
        }
        most = most.max(e.len() as u64);
        polygon.push(k >= 3);
        edges.push(e);
    }
    let part_dim = if polygon.iter().any(|&p| p) { 2 } else { 1 };
    let count = candidate_count(groups.len(), part_dim, most, D);
    if count > MAX_CANDIDATES {
        return Err(GraspError::InvalidArgument(format!(
            "epsilon_linf of {} contacts with {most} cone edges needs {count} candidate facet \
             normals (at most {MAX_CANDIDATES}): use fewer cone edges",
            groups.len()
        )));
    }
    let parts = Parts {
        groups,
        edges,
        polygon,
    };
    let mut dirs = [[0.0; D]; D];
    let mut best = f64::INFINITY;
    let mut any = false;
    recurse(&parts, 0, 0, &mut dirs, &mut best, &mut any);
    if !any || best.is_nan() || best <= tol {
        return Ok(0.0);
    }
    Ok(best)
}

fn sub<const D: usize>(a: &[f64; D], b: &[f64; D]) -> [f64; D] {
    let mut out = [0.0; D];
    for k in 0..D {
        out[k] = a[k] - b[k];
    }
    out
}

fn recurse<const D: usize>(
    parts: &Parts<'_, D>,
    contact: usize,
    used: usize,
    dirs: &mut [[f64; D]; D],
    best: &mut f64,
    any: &mut bool,
) {
    let target = D - 1;
    if used == target {
        evaluate(parts, dirs, best, any);
        return;
    }
    let left = parts.groups.len() - contact;
    if left == 0 {
        return;
    }
    let room: usize = (contact..parts.groups.len())
        .map(|c| {
            if parts.polygon[c] {
                2
            } else {
                usize::from(!parts.edges[c].is_empty())
            }
        })
        .sum();
    if used + room < target {
        return;
    }
    // nothing from this contact
    recurse(parts, contact + 1, used, dirs, best, any);
    // one edge
    for e in &parts.edges[contact] {
        dirs[used] = *e;
        recurse(parts, contact + 1, used + 1, dirs, best, any);
    }
    // the whole polygon
    if parts.polygon[contact] && used + 2 <= target {
        let e = &parts.edges[contact];
        dirs[used] = e[0];
        dirs[used + 1] = e[1];
        recurse(parts, contact + 1, used + 2, dirs, best, any);
    }
}

fn evaluate<const D: usize>(
    parts: &Parts<'_, D>,
    dirs: &[[f64; D]; D],
    best: &mut f64,
    any: &mut bool,
) {
    let Some((u, measure)) = null_vector(dirs) else {
        return;
    };
    let lengths: f64 = dirs[..D - 1].iter().map(|d| dot(d, d).sqrt()).product();
    if measure.is_nan() || measure <= 1e-12 * lengths {
        return; // dependent directions: no facet normal here
    }
    *any = true;
    let (mut hi, mut lo) = (0.0, 0.0);
    for g in parts.groups {
        let mut mx = f64::NEG_INFINITY;
        let mut mn = f64::INFINITY;
        for w in g {
            let v = dot(&u, w);
            mx = mx.max(v);
            mn = mn.min(v);
        }
        hi += mx;
        lo += mn;
    }
    // h(u) = hi, h(-u) = -lo
    *best = best.min(hi).min(-lo);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        // planar: pairs of segments
        assert_eq!(candidate_count(4, 1, 1, 3), 6);
        // spatial 3 contacts, 8 edges: (2,2,1) x 3 orders x 8 + (2,1,1,..) impossible
        // dims summing to 5 over 3 contacts, each 0..2 (1 -> 8 ways): (2,2,1): 3 * 8 = 24
        assert_eq!(candidate_count(3, 2, 8, 6), 24);
    }

    #[test]
    fn square_zonotope() {
        // two segments in the plane z = 0 would be flat; a 3-D cube as a sum of 3 segments
        let g = vec![
            vec![[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            vec![[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]],
        ];
        assert!((epsilon_minkowski(&g, 1e-12).unwrap() - 1.0).abs() < 1e-15);
        assert_eq!(epsilon_minkowski(&g[..2], 1e-12).unwrap(), 0.0);
    }
}
