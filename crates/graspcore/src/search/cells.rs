//! Cells: boxes of candidates, one range of sample indices per finger; a flat index range
//! cut into cells ([`range_cells`]) and cells cut in halves ([`Cell::halves`]).

use crate::model::problem::MAX_FINGERS;

/// Cells of at most this many candidates are evaluated candidate by candidate.
pub(crate) const LEAF: u64 = 32;

/// A box of candidates: sample indices `lo[f]..hi[f]` of each finger `f`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Cell {
    pub(crate) lo: [usize; MAX_FINGERS],
    pub(crate) hi: [usize; MAX_FINGERS],
}

impl Cell {
    /// Number of candidates in the cell.
    pub(crate) fn volume(&self, nf: usize) -> u64 {
        (0..nf).map(|f| (self.hi[f] - self.lo[f]) as u64).product()
    }

    /// The two halves of the cell along finger `f` (which must hold two samples or more).
    pub(crate) fn halves(&self, f: usize) -> (Cell, Cell) {
        let mid = self.lo[f] + (self.hi[f] - self.lo[f]) / 2;
        let (mut a, mut b) = (*self, *self);
        a.hi[f] = mid;
        b.lo[f] = mid;
        (a, b)
    }
}

/// How far the flat index moves per sample of each finger (finger 1 slowest).
pub(crate) fn strides(counts: &[usize]) -> [u64; MAX_FINGERS] {
    let mut strides = [1u64; MAX_FINGERS];
    for f in (0..counts.len().saturating_sub(1)).rev() {
        strides[f] = strides[f + 1] * counts[f + 1] as u64;
    }
    strides
}

/// The flat range `start..end` (finger 1 slowest) as disjoint cells, at most `2 nf - 1`.
pub(crate) fn range_cells(counts: &[usize], start: u64, end: u64) -> Vec<Cell> {
    let nf = counts.len();
    let strides = strides(counts);
    let mut out = Vec::new();
    let mut cell = Cell {
        lo: [0; MAX_FINGERS],
        hi: [1; MAX_FINGERS],
    };
    cell.hi[..nf].copy_from_slice(&counts[..nf]);
    split_range(&mut out, cell, 0, &strides, 0, start, end);
    out
}

/// Appends the cells of `[start, end)` inside `cell`, whose fingers before `f` are fixed
/// and which covers the flat indices from `base` on.
#[allow(clippy::too_many_arguments)]
pub(crate) fn split_range(
    out: &mut Vec<Cell>,
    cell: Cell,
    f: usize,
    strides: &[u64; MAX_FINGERS],
    base: u64,
    start: u64,
    end: u64,
) {
    let n = (cell.hi[f] - cell.lo[f]) as u64;
    let size = n * strides[f];
    let (s, e) = (start.max(base), end.min(base + size));
    if s >= e {
        return;
    }
    if s == base && e == base + size {
        out.push(cell);
        return;
    }
    let st = strides[f];
    let first_full = (s - base).div_ceil(st);
    let last_full = (e - base) / st; // exclusive
    if first_full < last_full {
        let mut c = cell;
        c.lo[f] = first_full as usize;
        c.hi[f] = last_full as usize;
        if first_full > (s - base) / st {
            // A partial block before the full ones.
            let d = (s - base) / st;
            let mut p = cell;
            p.lo[f] = d as usize;
            p.hi[f] = d as usize + 1;
            split_range(out, p, f + 1, strides, base + d * st, start, end);
        }
        out.push(c);
        if last_full * st < e - base {
            let mut p = cell;
            p.lo[f] = last_full as usize;
            p.hi[f] = last_full as usize + 1;
            split_range(out, p, f + 1, strides, base + last_full * st, start, end);
        }
    } else {
        // No full block: the range touches one or two partial blocks.
        for d in (s - base) / st..=(e - 1 - base) / st {
            let mut p = cell;
            p.lo[f] = d as usize;
            p.hi[f] = d as usize + 1;
            split_range(out, p, f + 1, strides, base + d * st, start, end);
        }
    }
}
