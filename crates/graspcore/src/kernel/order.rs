//! The search order of a finger's samples ([`SearchOrder`]): point sets and patches are
//! visited along a k-d split that matches the cells' halving ([`crate::search::cells`]), so
//! that a cell of consecutive samples is a small box in space and its intervals are tight.
//! Flat candidate indices stay the user's (docs/performance.md, section 10).

use crate::model::geometry::Point;

/// Per finger, the order in which the search visits its samples, and its inverse. A
/// finger with `None` is visited in the user's order (segments and polylines: their samples
/// already run along the curve).
#[derive(Debug, Clone, Default)]
pub(crate) struct SearchOrder {
    /// `order[f][j]`: the user's index of the sample at search position `j`.
    order: Vec<Option<Box<[usize]>>>,
    /// `rank[f][u]`: the search position of the user's sample `u`.
    rank: Vec<Option<Box<[usize]>>>,
}

impl SearchOrder {
    /// The user's order for every one of `fingers` fingers.
    pub(crate) fn identity(fingers: usize) -> Self {
        SearchOrder {
            order: vec![None; fingers],
            rank: vec![None; fingers],
        }
    }

    /// Reorders finger `f`'s samples `points` along [`kd_order`]; returns the permutation
    /// (search position to user index) to apply to every per-sample table of the finger.
    pub(crate) fn reorder(&mut self, f: usize, points: &[Point]) -> Option<&[usize]> {
        let order = kd_order(points);
        if order.iter().enumerate().all(|(j, &u)| j == u) {
            return None;
        }
        let mut rank = vec![0; order.len()];
        for (j, &u) in order.iter().enumerate() {
            rank[u] = j;
        }
        self.order[f] = Some(order.into_boxed_slice());
        self.rank[f] = Some(rank.into_boxed_slice());
        self.order[f].as_deref()
    }

    /// The user's index of finger `f`'s sample at search position `j`.
    #[inline(always)]
    pub(crate) fn user(&self, f: usize, j: usize) -> usize {
        match &self.order[f] {
            Some(o) => o[j],
            None => j,
        }
    }

    /// The search position of finger `f`'s user sample `u`.
    #[inline(always)]
    pub(crate) fn search(&self, f: usize, u: usize) -> usize {
        match &self.rank[f] {
            Some(r) => r[u],
            None => u,
        }
    }
}

/// A k-d order of `points`: the widest axis of their bounding box (the lowest on a tie)
/// splits them, sorted along it (ties by index), into a first half of `floor(k / 2)` points
/// and the rest, as [`crate::search::cells::Cell::halves`] splits a range, and each half is
/// ordered the same way. Returns the permutation: position `j` holds the index of the point
/// placed there.
pub(crate) fn kd_order(points: &[Point]) -> Vec<usize> {
    let mut ids: Vec<usize> = (0..points.len()).collect();
    split(&mut ids, points);
    ids
}

fn split(ids: &mut [usize], points: &[Point]) {
    if ids.len() < 2 {
        return;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in ids.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(points[i][k]);
            hi[k] = hi[k].max(points[i][k]);
        }
    }
    let axis = (0..3).fold(0, |best, k| {
        if hi[k] - lo[k] > hi[best] - lo[best] {
            k
        } else {
            best
        }
    });
    ids.sort_unstable_by(|&a, &b| points[a][axis].total_cmp(&points[b][axis]).then(a.cmp(&b)));
    let mid = ids.len() / 2;
    let (a, b) = ids.split_at_mut(mid);
    split(a, points);
    split(b, points);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kd_order_is_a_permutation_whose_halves_are_separated() {
        // A shuffled 1-D set: the order sorts it.
        let xs = [5.0, 1.0, 4.0, 0.0, 3.0, 2.0, 6.0];
        let pts: Vec<Point> = xs.iter().map(|&x| [x, 0.0, 0.0]).collect();
        let o = kd_order(&pts);
        let sorted: Vec<f64> = o.iter().map(|&i| xs[i]).collect();
        assert_eq!(sorted, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        // A 4 x 4 grid in the wrong order: each half of 8 is one side of the widest axis.
        let mut grid = Vec::new();
        for j in 0..4 {
            for i in 0..4 {
                grid.push([3.0 * i as f64, j as f64, 0.0]); // x is the widest
            }
        }
        let o = kd_order(&grid);
        let mut seen = o.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..16).collect::<Vec<_>>());
        assert!(o[..8].iter().all(|&i| grid[i][0] <= 3.0));
        assert!(o[8..].iter().all(|&i| grid[i][0] >= 6.0));
    }

    #[test]
    fn ties_keep_the_users_order_and_identity_is_not_stored() {
        let pts = vec![[1.0, 0.0, 0.0]; 5];
        assert_eq!(kd_order(&pts), [0, 1, 2, 3, 4]);
        let mut order = SearchOrder::identity(1);
        assert!(order.reorder(0, &pts).is_none());
        assert_eq!((order.user(0, 3), order.search(0, 3)), (3, 3));
        let pts: Vec<Point> = [2.0, 0.0, 1.0].iter().map(|&x| [x, 0.0, 0.0]).collect();
        assert_eq!(order.reorder(0, &pts), Some(&[1, 2, 0][..]));
        assert_eq!((order.user(0, 0), order.search(0, 0)), (1, 2));
    }
}
