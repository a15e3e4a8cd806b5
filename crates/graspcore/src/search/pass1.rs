//! Pass 1 over cells ([`pruned_bounds`]): the raw-index bounds and the excluded count,
//! skipping every cell whose intervals cannot move the running bounds.

use crate::kernel::candidates::Kernel;
use crate::model::composite::Bounds;
use crate::model::indices::idx;
use crate::progress::Progress;
use crate::search::cells::Cell;
use crate::search::intervals::{wanted, CellBounds, ROW};
use crate::search::policy::{
    BracketPolicy, LEAF_GRASP_COST, LEAF_STIFFNESS_COST, STIFFNESS_BRACKET_COST,
};
use crate::search::shared::SharedBounds;
use crate::search::work::{each_seed, map_units, unit_size, BatchedProgress};

/// Pass 1 over the cells: the bounds and the excluded count, exactly as the exhaustive
/// pass gives them.
/// `start` are bounds some candidates of the problem are known to reach (global seeds;
/// `Bounds::default()` for none): the result is the union of theirs and the cells', so a
/// merge over any cut of the range is the exact global one.
pub(crate) fn pruned_bounds<K: Kernel>(
    kern: &K,
    cells: Vec<Cell>,
    start: &Bounds,
    progress: &Progress,
) -> (Bounds, u64) {
    let mut cb = CellBounds::new(kern.sampled());
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let shared = SharedBounds::new();
    let mut seeded = *start;
    each_seed(&cb, &cells, |d, _| {
        kern.include(d, &mut seeded);
    });
    shared.publish(&seeded);
    // The running maximum only grows from the seeds'.
    cb.cap_stiffness(seeded.max[idx::STIFFNESS_ISOTROPY]);
    cb.keep_rows();
    let cb = &cb;
    // Whether a cell that is split unless it is settled whole is worth bracketing (the
    // brackets of `G` and `B`): on point clouds with soft fingers such cells are never
    // settled, nor on box patches with soft fingers, whose `B` is structurally singular
    // (docs/performance.md, section 11).
    let policy = BracketPolicy::new(STIFFNESS_BRACKET_COST);
    // Whether a leaf's stiffness brackets pay: a leaf is settled index by index, and its
    // stiffness interval saves the leaf's candidates their test of `B` only where it
    // settles that index.
    let leaf_policy = BracketPolicy::new(LEAF_STIFFNESS_COST);
    // And those of `G`: on box patches they settle the force ratio and the task isotropy
    // of almost no leaf (docs/performance.md, section 11).
    let leaf_grasp_policy = BracketPolicy::new(LEAF_GRASP_COST);
    let excluded = map_units(
        nf,
        cells,
        unit_size(total, if cb.long_rows { ROW } else { 0 }),
        progress,
        || 0,
        |unit| {
            let mut pending = BatchedProgress { progress, n: 0 };
            let mut excluded = 0;
            let mut bounds = shared.load();
            let mut stack = vec![*unit];
            while let Some(cell) = stack.pop() {
                if progress.stopped() {
                    break;
                }
                let vol = cell.volume(nf);
                let split = vol > K::PASS1_LEAF;
                let info = if split {
                    cb.bound_or_split(&cell, policy.worth(vol))
                } else {
                    cb.bound_leaf(&cell, leaf_grasp_policy.worth(vol), leaf_policy.worth(vol))
                };
                bounds = bounds.merge(&shared.load());
                let want = wanted(&info, &bounds, nf);
                let settled = !info.coincide && !want.contains(&true);
                if split {
                    policy.tried_if(info.bracketed, vol);
                    policy.pruned_if(info.bracketed && settled, vol);
                } else {
                    let stiffness_settled = settled || !want[idx::STIFFNESS_ISOTROPY];
                    leaf_policy.tried_if(info.stiffness_bracketed, vol);
                    leaf_policy.pruned_if(info.stiffness_bracketed && stiffness_settled, vol);
                    let grasp_settled =
                        settled || !(want[idx::FORCE_RATIO] || want[idx::TASK_ISOTROPY]);
                    leaf_grasp_policy.tried_if(info.grasp_bracketed, vol);
                    leaf_grasp_policy.pruned_if(info.grasp_bracketed && grasp_settled, vol);
                }
                if settled {
                    pending.add(vol);
                    continue;
                }
                if vol > K::PASS1_LEAF {
                    if let Some(f) = info.split {
                        let (a, b) = cell.halves(f);
                        stack.push(b);
                        stack.push(a);
                        continue;
                    }
                }
                // Indices the cell's intervals settle need no work per candidate.
                let before = bounds;
                excluded += kern.include_cell(&cell.lo[..nf], &cell.hi[..nf], &mut bounds, &want);
                if bounds != before {
                    shared.publish(&bounds);
                }
                if !pending.add(vol) {
                    break;
                }
            }
            shared.publish(&bounds);
            excluded
        },
        |a, b| a + b,
    );
    (shared.load(), excluded)
}
