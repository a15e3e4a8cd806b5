//! How both pruned passes cut and seed their work: work units ([`units`]), the seed
//! candidates evaluated first ([`each_seed`]) and batched progress reports ([`BatchedProgress`]).

use crate::model::problem::MAX_FINGERS;
use crate::progress::Progress;
use crate::search::cells::Cell;
use crate::search::intervals::CellBounds;
use rayon::prelude::*;

/// Candidates per chunk: the unit of parallel work, progress and cancellation of the
/// unpruned passes.
pub const CHUNK: u64 = 1 << 15;

/// Candidates `c * CHUNK ..` of the `c`-th chunk of `0..count`.
pub(crate) fn chunk_range(c: usize, count: u64) -> (u64, u64) {
    let start = c as u64 * CHUNK;
    (start, (start + CHUNK).min(count))
}

/// Number of chunks of `0..count`.
pub(crate) fn chunks(count: u64) -> usize {
    count.div_ceil(CHUNK) as usize
}

/// Candidates per progress report and cancellation check.
pub(crate) const REPORT: u64 = 1 << 16;

/// The finger along which [`units`] cuts a cell of more than `limit` candidates (the
/// widest, the last of equals; not the last finger while it has at most `row` samples and
/// another finger can be cut), `None` for a work unit.
#[inline]
fn unit_split(c: &Cell, nf: usize, limit: u64, row: usize) -> Option<usize> {
    let extent = |f: usize| c.hi[f] - c.lo[f];
    let keep_row = extent(nf - 1) <= row && (0..nf - 1).any(|f| extent(f) > 1);
    let fingers = if keep_row { nf - 1 } else { nf };
    match (0..fingers).max_by_key(|&f| extent(f)) {
        Some(f) if c.volume(nf) > limit && extent(f) > 1 => Some(f),
        _ => None,
    }
}

/// Work units: the cells cut until none holds more than `limit` candidates, in order.
/// Their number grows with the candidate count (a product of the sample counts): the
/// passes walk them with [`map_units`] instead, which holds none of them.
#[cfg(test)]
fn units(nf: usize, cells: Vec<Cell>, limit: u64, row: usize) -> Vec<Cell> {
    let mut out = Vec::new();
    let mut stack = cells;
    stack.reverse();
    while let Some(c) = stack.pop() {
        match unit_split(&c, nf, limit, row) {
            Some(f) => {
                let (a, b) = c.halves(f);
                stack.push(b);
                stack.push(a);
            }
            None => out.push(c),
        }
    }
    out
}

/// `map` of every work unit of `cells` (of `nf` fingers) ([`units`]: the same units), in parallel, combined
/// with `reduce` (which must not depend on how the units are grouped), `identity` when
/// there are none. The units are cut as they are visited (a cell's halves in parallel), so
/// memory stays that of one path of halvings per thread, whatever the candidate count;
/// once `progress` is stopped the units not yet visited are skipped.
pub(crate) fn map_units<T: Send>(
    nf: usize,
    cells: Vec<Cell>,
    size: UnitSize,
    progress: &Progress,
    identity: impl Fn() -> T + Sync,
    map: impl Fn(&Cell) -> T + Sync,
    reduce: impl Fn(T, T) -> T + Sync,
) -> T {
    fn walk<T: Send>(
        c: Cell,
        nf: usize,
        size: UnitSize,
        progress: &Progress,
        ops: &(
            impl Fn() -> T + Sync,
            impl Fn(&Cell) -> T + Sync,
            impl Fn(T, T) -> T + Sync,
        ),
    ) -> T {
        if progress.stopped() {
            return (ops.0)();
        }
        match unit_split(&c, nf, size.limit, size.row) {
            Some(f) => {
                let (a, b) = c.halves(f);
                let (x, y) = rayon::join(
                    || walk(a, nf, size, progress, ops),
                    || walk(b, nf, size, progress, ops),
                );
                (ops.2)(x, y)
            }
            None => (ops.1)(&c),
        }
    }
    let ops = (identity, map, reduce);
    cells
        .into_par_iter()
        .map(|c| walk(c, nf, size, progress, &ops))
        .reduce(&ops.0, &ops.2)
}

/// How [`map_units`] cuts cells into work units: into at most `limit` candidates, keeping
/// the last finger's samples together up to `row` of them ([`unit_split`]; 0 for none).
#[derive(Debug, Clone, Copy)]
pub(crate) struct UnitSize {
    pub(crate) limit: u64,
    pub(crate) row: usize,
}

/// The work units' size for `total` candidates, keeping rows of up to `row` samples.
pub(crate) fn unit_size(total: u64, row: usize) -> UnitSize {
    UnitSize {
        limit: (total / 256).clamp(1 << 12, 1 << 22),
        row,
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::search::cells::range_cells;
    use std::sync::Mutex;

    /// [`map_units`] visits exactly [`units`]' cells, each once, whatever the grouping,
    /// with and without rows kept together; kept rows are longer.
    #[test]
    fn map_units_visits_the_units() {
        for (counts, start, end, limit) in [
            (vec![7, 5, 9], 0u64, 315u64, 16u64),
            (vec![7, 5, 9], 13, 301, 1),
            (vec![3, 4, 5, 6], 17, 299, 7),
            (vec![1000, 1000, 1000], 12_345, 987_654_321, 1 << 12),
            (vec![25, 25, 25, 25], 0, 390_625, 1 << 12),
            (vec![4], 0, 4, 1),
        ] {
            let nf = counts.len();
            let mut mean_row = Vec::new();
            for row in [0, 4, 16] {
                let cells = range_cells(&counts, start, end);
                let progress = Progress::new(&Silent, 1);
                let seen = Mutex::new(Vec::new());
                let size = UnitSize { limit, row };
                let total = map_units(
                    nf,
                    cells.clone(),
                    size,
                    &progress,
                    || 0u64,
                    |c| {
                        seen.lock().unwrap_or_else(|e| e.into_inner()).push(*c);
                        c.volume(nf)
                    },
                    |a, b| a + b,
                );
                assert_eq!(total, end - start);
                let mut seen = seen.into_inner().unwrap_or_else(|e| e.into_inner());
                let mut want = units(nf, cells, limit, row);
                let key = |c: &Cell| (c.lo, c.hi);
                seen.sort_by_key(key);
                want.sort_by_key(key);
                assert_eq!(seen, want);
                assert!(want
                    .iter()
                    .all(|c| c.volume(nf) <= limit || (0..nf).all(|f| c.hi[f] - c.lo[f] == 1)));
                let rows: u64 = want
                    .iter()
                    .map(|c| c.volume(nf) / (c.hi[nf - 1] - c.lo[nf - 1]) as u64)
                    .sum();
                mean_row.push(total as f64 / rows as f64);
            }
            assert!(
                mean_row[0] <= mean_row[1] && mean_row[1] <= mean_row[2],
                "{mean_row:?}"
            );
        }
        // The spatial four-finger boxes: rows of 6.5 without, 12.5 with rows kept.
        let cells = range_cells(&[25; 4], 0, 390_625);
        let row_mean = |row: usize| {
            let u = units(4, cells.clone(), 1 << 12, row);
            390_625.0
                / u.iter()
                    .map(|c| c.volume(4) / (c.hi[3] - c.lo[3]) as u64)
                    .sum::<u64>() as f64
        };
        assert!(
            row_mean(16) > 12.0 && row_mean(0) < 7.0,
            "{} {}",
            row_mean(0),
            row_mean(16)
        );
    }
}
