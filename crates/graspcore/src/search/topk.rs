//! The running top-k ([`TopK`]) and the exact merge of top lists ([`merge_top`]): score, then
//! lowest index, so any partition of the candidates merges to the same list.

/// Keeps the best `k` of the `(score, index)` pairs it is shown, best first.
#[derive(Debug, Clone)]
pub(crate) struct TopK {
    k: usize,
    items: Vec<(f64, u64)>,
}

#[inline]
fn better(a: (f64, u64), b: (f64, u64)) -> bool {
    a.0 > b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl TopK {
    pub(crate) fn new(k: usize) -> Self {
        TopK {
            k,
            items: Vec::with_capacity(k.min(1024) + 1),
        }
    }

    #[inline]
    pub(crate) fn push(&mut self, score: f64, index: u64) {
        let item = (score, index);
        if self.items.len() == self.k {
            match self.items.last() {
                Some(&last) if better(item, last) => {}
                _ => return,
            }
        }
        let pos = self.items.partition_point(|&it| better(it, item));
        self.items.insert(pos, item);
        self.items.truncate(self.k);
    }

    /// The score a candidate must beat to enter: the k-th best once full.
    #[inline]
    pub(crate) fn threshold(&self) -> f64 {
        if self.items.len() == self.k {
            self.items.last().map_or(f64::NEG_INFINITY, |it| it.0)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// The k-th best `(score, index)` once full: a candidate enters only if it beats it.
    #[inline]
    pub(crate) fn last(&self) -> Option<(f64, u64)> {
        (self.items.len() == self.k)
            .then(|| self.items.last().copied())
            .flatten()
    }

    pub(crate) fn merge(lists: Vec<TopK>, k: usize) -> Vec<(f64, u64)> {
        merge_top(lists.into_iter().flat_map(|t| t.items).collect(), k)
    }
}

/// The best `k` of `(score, index)` pairs, best first, ties to the lowest index; a
/// candidate listed twice counts once. Exact, so any partition of the candidates merges to
/// the same list.
pub(crate) fn merge_top(mut all: Vec<(f64, u64)>, k: usize) -> Vec<(f64, u64)> {
    all.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    all.dedup_by_key(|it| it.1);
    all.truncate(k);
    all
}
