//! Pass 2 over cells ([`pruned_top`]): the top `k`, skipping every cell whose best possible
//! composite is below the running threshold.

use crate::kernel::candidates::{Kernel, Scored};
use crate::model::composite::Scorer;
use crate::model::indices::idx;
use crate::progress::Progress;
use crate::search::cells::{Cell, LEAF};
use crate::search::intervals::{best_possible, certainly_zero, first_index, CellBounds, CellInfo};
use crate::search::policy::{BracketPolicy, BRACKET_COST};
use crate::search::shared::SharedF64;
use crate::search::topk::{merge_top, TopK};
use crate::search::work::{each_seed, map_units, unit_size, BatchedProgress};

/// Pass 2 over the cells: the top `k` (exactly the exhaustive pass's) and the number
/// scored.
/// `floor` is a composite that `k` candidates of the problem are known to reach (the
/// `k`-th best of global seeds; `-inf` for none): cells and candidates certainly below it
/// are skipped, so the range's list may hold fewer than `k`, but every candidate of the
/// global top `k` is in it.
pub(crate) fn pruned_top<K: Kernel>(
    kern: &K,
    scorer: &Scorer,
    cells: Vec<Cell>,
    k: usize,
    floor: f64,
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
    let threshold = SharedF64::new(seeds.threshold().max(floor));
    let payoff = BracketPolicy::new(BRACKET_COST);
    let cb = &cb;
    let seeds = &seeds;
    // Each unit's top k, merged as they finish (exact: any grouping merges to the same
    // list), with the number scored.
    let (top, scored) = map_units(
        nf,
        cells,
        unit_size(total, 0),
        progress,
        || (Vec::new(), 0),
        |unit| {
            let mut pending = BatchedProgress { progress, n: 0 };
            let mut top = TopK::new(k);
            let mut excluded = 0;
            let mut stack: Vec<(Cell, Option<CellInfo>)> = vec![(*unit, None)];
            // A cell whose every composite is exactly 0 ([`certainly_zero`]) adds nothing
            // to a full top list whose last entry beats 0: a positive score, or 0 at an
            // index before the cell's first ([`first_index`]). Exact, no margin: the
            // tie-break by index is the list's own.
            let beaten_ties = |info: &CellInfo, cell: &Cell, top: &TopK| {
                certainly_zero(info, scorer)
                    && top.last().is_some_and(|(score, index)| {
                        score > 0.0 || (score == 0.0 && index < first_index(cb.s, cell))
                    })
            };
            while let Some((cell, info)) = stack.pop() {
                if progress.stopped() {
                    break;
                }
                let vol = cell.volume(nf);
                let t = threshold.get().max(top.threshold());
                // A leaf bounded when its parent was split: the same tests, no new bounds.
                if let Some(info) = info.as_ref().filter(|i| vol <= LEAF && !i.coincide) {
                    if best_possible(info, scorer) < t {
                        payoff.pruned(info, vol);
                        pending.add(vol);
                        continue;
                    }
                    if beaten_ties(info, &cell, &top) || beaten_ties(info, &cell, seeds) {
                        pending.add(vol);
                        continue;
                    }
                }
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
                    if !info.coincide
                        && (beaten_ties(&info, &cell, &top) || beaten_ties(&info, &cell, seeds))
                    {
                        pending.add(vol);
                        continue;
                    }
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        // Bound the halves now and visit the more promising one first
                        // (of two equals, the one holding the user's earlier candidates:
                        // ties enter by index).
                        let (va, vb) = (a.volume(nf), b.volume(nf));
                        let (ia, ib) = (
                            cb.bound_below(&a, scorer, t, payoff.worth(va)),
                            cb.bound_below(&b, scorer, t, payoff.worth(vb)),
                        );
                        payoff.tried(&ia, va);
                        payoff.tried(&ib, vb);
                        let (ba, bb) = (best_possible(&ia, scorer), best_possible(&ib, scorer));
                        let a_first =
                            ba > bb || (ba == bb && first_index(cb.s, &a) <= first_index(cb.s, &b));
                        if a_first {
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
            (TopK::merge(vec![top], k), scored)
        },
        |(a, x): (Vec<(f64, u64)>, u64), (b, y)| {
            let top = match (a.is_empty(), b.is_empty()) {
                // A merged list merges to itself.
                (true, _) => b,
                (_, true) => a,
                _ => merge_top(a.into_iter().chain(b).collect(), k),
            };
            (top, x + y)
        },
    );
    let seeds = TopK::merge(vec![seeds.clone()], k);
    (merge_top(seeds.into_iter().chain(top).collect(), k), scored)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::kernel::blocks::Blocks;
    use crate::kernel::candidates::{GenericKernel, Sampled};
    use crate::model::composite::Bounds;
    use crate::model::contact::ContactModel;
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::indices::N_INDICES;
    use crate::model::problem::{Problem, Task};
    use crate::progress::Silent;
    use crate::search::cells::range_cells;
    use crate::search::pass1::pruned_bounds;

    /// Both passes give the same bits with the pair tables (under the cap) as without them
    /// (a budget of 0: every pair block computed from the per-sample blocks).
    #[test]
    fn both_passes_are_the_same_without_pair_tables() {
        let seg = |a: [f64; 3], b: [f64; 3], n: [f64; 3]| {
            Region::Segment(Segment::new(a, b).with_normal(n))
        };
        let faces = vec![
            seg(
                [-0.05, -0.03, -0.02],
                [-0.05, 0.031, 0.017],
                [1.0, 0.0, 0.0],
            ),
            seg([0.05, -0.026, 0.02], [0.05, 0.03, -0.013], [-1.0, 0.0, 0.0]),
            seg(
                [-0.018, 0.05, -0.03],
                [0.024, 0.05, 0.029],
                [0.0, -1.0, 0.0],
            ),
            seg(
                [0.02, -0.05, -0.027],
                [-0.021, -0.05, 0.026],
                [0.0, 1.0, 0.0],
            ),
            seg([-0.03, 0.02, 0.05], [0.025, -0.02, 0.05], [0.0, 0.0, -1.0]),
        ];
        let problems = [
            // Point contacts, four fingers: B's Gram matrices have the column layout.
            Problem::new(Dim::Spatial, faces[..4].to_vec(), vec![7, 6, 8, 5]).unwrap(),
            // Frictionless, five fingers: G's too.
            Problem::new(Dim::Spatial, faces.clone(), vec![4, 3, 4, 5, 3])
                .unwrap()
                .with_contact(ContactModel::Frictionless)
                .unwrap(),
        ];
        let task = Task::new(&[1.0, 1.5, 1.0, 2.0, 0.5][..N_INDICES]).unwrap();
        for problem in problems {
            let tabled = Sampled::new(&problem).unwrap();
            let capped = Sampled::new(&problem).unwrap();
            let s = &capped;
            let blocks = Blocks::with_pair_budget(
                s.dim,
                s.contact,
                &s.counts,
                &s.points,
                s.normals.as_deref(),
                0,
            );
            assert_eq!(blocks.pair_table_entries(), 0);
            capped.blocks.set(blocks).unwrap();
            assert!(tabled.blocks().pair_table_entries() > 0);
            let count = problem.candidate_count().unwrap();
            let run = |s: &Sampled| {
                let kern = GenericKernel::new(s);
                let cells = || range_cells(&s.counts, 0, count);
                let progress = Progress::passes(&Silent, count, 2);
                let (bounds, excluded) =
                    pruned_bounds(&kern, cells(), &Bounds::default(), &progress);
                let scorer = Scorer::new(bounds, &task, s.fingers()).unwrap();
                let (top, scored) =
                    pruned_top(&kern, &scorer, cells(), 25, f64::NEG_INFINITY, &progress);
                let bits = |b: &Bounds| {
                    b.min
                        .iter()
                        .chain(&b.max)
                        .map(|v| v.to_bits())
                        .collect::<Vec<_>>()
                };
                let top: Vec<_> = top.iter().map(|&(v, i)| (v.to_bits(), i)).collect();
                (bits(&bounds), excluded, top, scored)
            };
            let (a, b) = (run(&tabled), run(&capped));
            assert_eq!(a, b);
            assert_eq!(a.2.len(), 25);
        }
    }
}
