//! The bracket policy of pass 2 ([`BracketPolicy`]): whether computing a cell's
//! singular-value brackets is worth it, learnt per cell size while the pass runs.

use crate::search::intervals::CellInfo;
use std::sync::atomic::{AtomicU64, Ordering};

/// Whether pass 2's brackets pay, across its threads, by cell size. Cells of a size (a
/// power of two) are bracketed during the first [`BRACKET_TRIAL`] of them, then while their
/// brackets pruned at least [`BRACKET_COST`] candidates per bracketed cell, and one in
/// [`BRACKET_RETRY`] after that (the threshold rises: they may pay later). The results do
/// not depend on it. What a bracketed cell costs and prunes: docs/performance.md, section 6.
pub(crate) struct BracketPolicy {
    pub(crate) asked: [AtomicU64; 64],
    pub(crate) tried: [AtomicU64; 64],
    pub(crate) saved: [AtomicU64; 64],
}

/// Candidates a bracketed cell must prune, on average, for pass 2 to go on bracketing.
pub(crate) const BRACKET_COST: u64 = 16;
/// Cells of each size bracketed before [`BRACKET_COST`] is applied.
pub(crate) const BRACKET_TRIAL: u64 = 8;
/// One in this many cells of a size is bracketed anyway.
pub(crate) const BRACKET_RETRY: u64 = 64;

impl BracketPolicy {
    pub(crate) fn new() -> Self {
        BracketPolicy {
            asked: std::array::from_fn(|_| AtomicU64::new(0)),
            tried: std::array::from_fn(|_| AtomicU64::new(0)),
            saved: std::array::from_fn(|_| AtomicU64::new(0)),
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
            || self.saved[b].load(Ordering::Relaxed) >= BRACKET_COST * tried
            || asked.is_multiple_of(BRACKET_RETRY)
    }

    /// Counts a bound cell of `vol` candidates.
    pub(crate) fn tried(&self, info: &CellInfo, vol: u64) {
        if info.bracketed {
            self.tried[Self::size_class(vol)].fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Counts a pruned cell of `vol` candidates.
    pub(crate) fn pruned(&self, info: &CellInfo, vol: u64) {
        if info.bracketed {
            self.saved[Self::size_class(vol)].fetch_add(vol, Ordering::Relaxed);
        }
    }
}
