//! The bracket policies ([`BracketPolicy`]): whether computing a cell's singular-value
//! brackets is worth it, learnt per cell size while a pass runs (pass 2: the cell's
//! brackets; pass 1: those of the stiffness mapping).

use crate::search::intervals::CellInfo;
use std::sync::atomic::{AtomicU64, Ordering};

/// Whether brackets pay, across a pass's threads, by cell size. Cells of a size (a
/// power of two) are bracketed during the first [`BRACKET_TRIAL`] of them, then while their
/// brackets pruned at least a cost's candidates per bracketed cell, and one in
/// [`BRACKET_RETRY`] after that (the threshold rises: they may pay later). The results do
/// not depend on it. What a bracketed cell costs and prunes: docs/performance.md, section 6.
/// Pass 1 asks it whether to bracket a cell it splits unless the cell is settled whole (the
/// stiffness mapping's brackets, and with them the others'), and counts the cells settled
/// so ([`BracketPolicy::tried_if`], [`BracketPolicy::pruned_if`]); and, with policies of
/// their own, whether to bracket a leaf's stiffness mapping and its grasp matrix, counting
/// the leaves whose stiffness isotropy (or force ratio and task isotropy) that settles.
pub(crate) struct BracketPolicy {
    pub(crate) asked: [AtomicU64; 64],
    pub(crate) tried: [AtomicU64; 64],
    pub(crate) saved: [AtomicU64; 64],
    /// Candidates a bracketed cell must settle, on average, for the brackets to go on.
    cost: u64,
}

/// Candidates a bracketed cell must prune, on average, for pass 2 to go on bracketing.
pub(crate) const BRACKET_COST: u64 = 16;
/// Candidates a bracketed cell that pass 1 splits unless it is settled whole must settle,
/// on average, for pass 1 to go on bracketing such cells (its brackets cost a few
/// candidates' tests there).
pub(crate) const STIFFNESS_BRACKET_COST: u64 = 4;
/// Candidates a leaf of pass 1 must save their test of `B`, on average per leaf whose
/// stiffness mapping was bracketed, for pass 1 to go on bracketing it at leaves (the
/// brackets and the relative bounds cost several candidates' tests).
pub(crate) const LEAF_STIFFNESS_COST: u64 = 8;
/// The same for the brackets of `G` at a leaf of pass 1, which save the candidates their
/// test of `G` where they settle both the force ratio and the task isotropy (the brackets
/// and the relative bounds of the small `G` cost a few candidates' tests).
pub(crate) const LEAF_GRASP_COST: u64 = 4;

/// Cells of each size bracketed before [`BRACKET_COST`] is applied.
pub(crate) const BRACKET_TRIAL: u64 = 8;
/// One in this many cells of a size is bracketed anyway.
pub(crate) const BRACKET_RETRY: u64 = 64;

impl BracketPolicy {
    /// A policy that goes on bracketing cells of a size while they settle at least `cost`
    /// candidates per bracketed cell ([`BRACKET_COST`], [`STIFFNESS_BRACKET_COST`]).
    pub(crate) fn new(cost: u64) -> Self {
        BracketPolicy {
            asked: std::array::from_fn(|_| AtomicU64::new(0)),
            tried: std::array::from_fn(|_| AtomicU64::new(0)),
            saved: std::array::from_fn(|_| AtomicU64::new(0)),
            cost,
        }
    }

    /// The counters' index for a cell of `vol` candidates: its size's power of two.
    pub(crate) fn size_class(vol: u64) -> usize {
        vol.max(1).ilog2() as usize
    }

    /// Whether the brackets of a cell of `vol` candidates are worth computing.
    pub(crate) fn worth(&self, vol: u64) -> bool {
        let b = Self::size_class(vol);
        let asked = self.asked[b].fetch_add(1, Ordering::Relaxed);
        let tried = self.tried[b].load(Ordering::Relaxed);
        tried < BRACKET_TRIAL
            || self.saved[b].load(Ordering::Relaxed) >= self.cost * tried
            || asked.is_multiple_of(BRACKET_RETRY)
    }

    /// Counts a bound cell of `vol` candidates.
    pub(crate) fn tried(&self, info: &CellInfo, vol: u64) {
        self.tried_if(info.bracketed, vol);
    }

    /// Counts a pruned cell of `vol` candidates.
    pub(crate) fn pruned(&self, info: &CellInfo, vol: u64) {
        self.pruned_if(info.bracketed, vol);
    }

    /// Counts a cell of `vol` candidates if it was `bracketed`.
    pub(crate) fn tried_if(&self, bracketed: bool, vol: u64) {
        if bracketed {
            self.tried[Self::size_class(vol)].fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Counts the `vol` candidates of a cell the brackets settled if it was `bracketed`.
    pub(crate) fn pruned_if(&self, bracketed: bool, vol: u64) {
        if bracketed {
            self.saved[Self::size_class(vol)].fetch_add(vol, Ordering::Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A size whose brackets settle nothing is bracketed for its trial, then one cell in
    /// [`BRACKET_RETRY`]; one whose brackets settle the cost's candidates per cell, on
    /// average, goes on; the sizes are counted apart.
    #[test]
    fn brackets_go_on_while_they_pay() {
        let policy = BracketPolicy::new(4);
        // Cells of 64 candidates never settled; of 8, every second one (4 per cell).
        let (idle, paying) = (64, 8);
        let rounds = 10 * BRACKET_RETRY;
        let mut worth = 0;
        for r in 0..rounds {
            if policy.worth(idle) {
                worth += 1;
                policy.tried_if(true, idle);
                policy.pruned_if(false, idle);
            }
            assert!(policy.worth(paying), "round {r}");
            policy.tried_if(true, paying);
            policy.pruned_if(r % 2 == 0, paying);
        }
        // The trial, then the retries among the rounds after it (asked counts from 0).
        let retries = (BRACKET_TRIAL..rounds)
            .filter(|a| a.is_multiple_of(BRACKET_RETRY))
            .count() as u64;
        assert_eq!(worth, BRACKET_TRIAL + retries);
        // Cells that were not bracketed count nothing.
        let before = policy.tried[BracketPolicy::size_class(idle)].load(Ordering::Relaxed);
        policy.tried_if(false, idle);
        policy.pruned_if(false, idle);
        assert_eq!(
            policy.tried[BracketPolicy::size_class(idle)].load(Ordering::Relaxed),
            before
        );
    }
}
