//! Pass 2 over cells ([`pruned_top`]): the top `k`, skipping every cell whose best possible
//! composite is below the running threshold.

use crate::kernel::candidates::{Kernel, Scored};
use crate::model::composite::Scorer;
use crate::model::indices::idx;
use crate::search::cells::{Cell, LEAF};
use crate::search::intervals::{best_possible, CellBounds, CellInfo};
use crate::search::policy::BracketPolicy;
use crate::search::progress::Progress;
use crate::search::shared::SharedF64;
use crate::search::topk::TopK;
use crate::search::work::{each_seed, unit_limit, units, BatchedProgress};
use rayon::prelude::*;

/// Pass 2 over the cells: the top `k` (exactly the exhaustive pass's) and the number
/// scored.
pub(crate) fn pruned_top<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    cells: Vec<Cell>,
    k: usize,
    progress: &Progress,
) -> (Vec<(f64, u64)>, u64) {
    let mut cb = CellBounds::new(kern.sampled());
    cb.cap_stiffness(scorer.bounds().max[idx::STIFFNESS_ISOTROPY]);
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    // The seeds' own top-k: its threshold is a lower bound of the final one. They are met
    // again below; the merge counts each candidate once.
    let mut seeds = TopK::new(k);
    // Once `k` are in, a seed below the k-th needs no exact score (ties may still enter
    // with a lower index, as below).
    each_seed(&cb, &cells, |d, index| {
        if let Scored::Above(score) = kern.score_above(d, scorer, seeds.threshold().next_down()) {
            seeds.push(score, index);
        }
    });
    let threshold = SharedF64::new(seeds.threshold());
    let payoff = BracketPolicy::new();
    let work = units(&cb, cells, unit_limit(total));
    let lists: Vec<(TopK, u64)> = work
        .par_iter()
        .map(|unit| {
            let mut pending = BatchedProgress { progress, n: 0 };
            let mut top = TopK::new(k);
            let mut excluded = 0;
            let mut stack: Vec<(Cell, Option<CellInfo>)> = vec![(*unit, None)];
            while let Some((cell, info)) = stack.pop() {
                if progress.stopped() {
                    break;
                }
                let vol = cell.volume(nf);
                let t = threshold.get().max(top.threshold());
                if vol > LEAF {
                    let info = info.unwrap_or_else(|| {
                        let info = cb.bound_below(&cell, scorer, t, payoff.worth(vol));
                        payoff.tried(&info, vol);
                        info
                    });
                    if !info.coincide && best_possible(&info, scorer) < t {
                        payoff.pruned(&info, vol);
                        pending.add(vol);
                        continue;
                    }
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        // Bound the halves now and visit the more promising one first.
                        let (va, vb) = (a.volume(nf), b.volume(nf));
                        let (ia, ib) = (
                            cb.bound_below(&a, scorer, t, payoff.worth(va)),
                            cb.bound_below(&b, scorer, t, payoff.worth(vb)),
                        );
                        payoff.tried(&ia, va);
                        payoff.tried(&ib, vb);
                        if best_possible(&ia, scorer) >= best_possible(&ib, scorer) {
                            stack.push((b, Some(ib)));
                            stack.push((a, Some(ia)));
                        } else {
                            stack.push((a, Some(ia)));
                            stack.push((b, Some(ib)));
                        }
                        continue;
                    }
                }
                // Ties at the threshold may still enter with a lower index.
                let mut t = t.next_down();
                cb.each(&cell, |d| match kern.score_above(d, scorer, t) {
                    Scored::Above(score) => {
                        top.push(score, cb.index(d));
                        t = t.max(top.threshold().next_down());
                    }
                    Scored::Below => {}
                    Scored::Excluded => excluded += 1,
                });
                threshold.update(top.threshold(), |v, cur| v > cur);
                if !pending.add(vol) {
                    break;
                }
            }
            let scored = unit.volume(nf) - excluded;
            (top, scored)
        })
        .collect();
    let scored = lists.iter().map(|l| l.1).sum();
    let lists = std::iter::once(seeds).chain(lists.into_iter().map(|l| l.0));
    (TopK::merge(lists.collect(), k), scored)
}
