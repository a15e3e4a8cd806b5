//! How both pruned passes cut and seed their work: work units ([`units`]), the seed
//! candidates evaluated first ([`each_seed`]) and batched progress reports ([`BatchedProgress`]).

use crate::model::problem::MAX_FINGERS;
use crate::search::cells::Cell;
use crate::search::intervals::CellBounds;
use crate::search::progress::Progress;

/// Candidates per progress report and cancellation check.
pub(crate) const REPORT: u64 = 1 << 16;

/// Work units: the cells cut until none holds more than `limit` candidates.
pub(crate) fn units(cb: &CellBounds, cells: Vec<Cell>, limit: u64) -> Vec<Cell> {
    let nf = cb.nf;
    let mut out = Vec::new();
    let mut stack = cells;
    while let Some(c) = stack.pop() {
        let widest = (0..nf).max_by_key(|&f| c.hi[f] - c.lo[f]);
        match widest {
            Some(f) if c.volume(nf) > limit && c.hi[f] - c.lo[f] > 1 => {
                let (a, b) = c.halves(f);
                stack.push(b);
                stack.push(a);
            }
            _ => out.push(c),
        }
    }
    out
}

pub(crate) fn unit_limit(total: u64) -> u64 {
    (total / 256).clamp(1 << 12, 1 << 22)
}

/// Local progress, flushed every [`REPORT`] candidates.
pub(crate) struct BatchedProgress<'p, 'o> {
    pub(crate) progress: &'p Progress<'o>,
    pub(crate) n: u64,
}

impl BatchedProgress<'_, '_> {
    /// Counts `n` decided candidates; `false` once the search is stopped.
    pub(crate) fn add(&mut self, n: u64) -> bool {
        self.n += n;
        if self.n >= REPORT {
            self.progress.finish(self.n);
            self.n = 0;
        }
        !self.progress.stopped()
    }
}

impl Drop for BatchedProgress<'_, '_> {
    fn drop(&mut self) {
        if self.n > 0 {
            self.progress.finish(self.n);
        }
    }
}

/// Candidates spread over the cells (a lattice of at most about [`SEEDS`], and of at most
/// one in [`SEED_SHARE`] candidates), calling `f(digits, flat index)`. Evaluating them first
/// gives the passes bounds and a threshold close to the final ones, so that far fewer
/// candidates look as if they could move them.
#[allow(clippy::needless_range_loop)]
pub(crate) fn each_seed(cb: &CellBounds, cells: &[Cell], mut f: impl FnMut(&[usize], u64)) {
    let nf = cb.nf;
    let total: u64 = cells.iter().map(|c| c.volume(nf)).sum();
    let budget = (SEEDS as u64).min(total / SEED_SHARE).max(1);
    let per = ((budget as f64).powf(1.0 / nf as f64).floor() as usize).max(1);
    for cell in cells {
        let mut lattice = *cell;
        let mut picks = [[0usize; 8]; MAX_FINGERS];
        for d in 0..nf {
            let n = cell.hi[d] - cell.lo[d];
            let k = per.min(n).min(8);
            for (i, p) in picks[d][..k].iter_mut().enumerate() {
                *p = cell.lo[d] + (2 * i + 1) * n / (2 * k);
            }
            (lattice.lo[d], lattice.hi[d]) = (0, k);
        }
        cb.each(&lattice, |ix| {
            let mut digits = [0usize; MAX_FINGERS];
            for d in 0..nf {
                digits[d] = picks[d][ix[d]];
            }
            f(&digits[..nf], cb.index(&digits[..nf]));
        });
    }
}

/// About how many candidates seed each pass...
pub(crate) const SEEDS: usize = 256;
/// ... but no more than one in this many of the candidates.
pub(crate) const SEED_SHARE: u64 = 64;
