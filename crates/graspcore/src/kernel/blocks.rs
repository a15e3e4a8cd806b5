//! What each sample contributes to the grasp Jacobian `G` and the stiffness mapping `B`:
//! `G` stacks one block of rows per finger, `B` concatenates one block of columns per
//! finger (docs/model.md, sections 2 and 3), so a candidate's matrices are assembled from
//! per-sample blocks computed once, for any dimension and contact model.

use crate::certify::force_block::{self, ForceBlockGram};
use crate::certify::spectrum::{
    certain, cut_off, decide, Decision, Mapping, SingularBrackets, SingularLimits,
};
use crate::model::contact::ContactModel;
use crate::model::geometry::{Dim, Point};
use crate::model::indices::{line_key, negligible_level, structural_rank};
use crate::model::jacobian::{grasp_matrix_model, stiffness_matrix_model};
use crate::model::problem::MAX_FINGERS;
use std::collections::HashMap;

/// Per finger, per sample: the blocks of `G` and `B`, row-major, and the tables their Gram
/// matrices are assembled from.
#[derive(Clone)]
pub(crate) struct Blocks {
    g: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    /// One per [`Mapping`], built on first use ([`Blocks::grams`]): a candidate's exact
    /// values (the seeds, the plan's top list) need only the blocks.
    grams: std::sync::OnceLock<[GramTable; 2]>,
    /// Samples per finger and the pair tables' entry budget, for building `grams`.
    counts: Vec<usize>,
    max_pairs: usize,
    /// Rows of `G` (columns of `B`) per contact.
    pub(crate) m: usize,
    /// Columns of `G`: 3 planar, 6 spatial.
    pub(crate) t: usize,
    /// Rows of `B`.
    pub(crate) rows: usize,
    /// One per [`Mapping`]: whether every candidate's matrix of that kind is
    /// [`crate::model::indices::structurally_singular`] (then the index is constant, docs/performance.md, section 9).
    singular: [bool; 2],
    /// One per [`Mapping`], per finger: the [`line_key`] class of each sample's block rows
    /// (`j * m + a`), [`ZERO_LINE`] for a zero row; empty when no class is held by two
    /// rows of different fingers or of one block (then no candidate has repeated lines).
    line_class: [Vec<Vec<u32>>; 2],
}

/// The class of a zero row ([`Blocks::repeated_lines`] leaves it out).
const ZERO_LINE: u32 = u32::MAX;

impl std::fmt::Debug for Blocks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Blocks")
            .field("m", &self.m)
            .field("t", &self.t)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

impl Blocks {
    pub(crate) fn new(
        dim: Dim,
        contact: ContactModel,
        counts: &[usize],
        points: &[Vec<Point>],
        normals: Option<&[Vec<Point>]>,
    ) -> Self {
        Self::with_pair_budget(dim, contact, counts, points, normals, MAX_PAIR_ENTRIES)
    }

    /// [`Blocks::new`] with pair tables of at most `max_pairs` entries in all (both
    /// mappings together); the bits of every Gram matrix are the same for any budget.
    pub(crate) fn with_pair_budget(
        dim: Dim,
        contact: ContactModel,
        counts: &[usize],
        points: &[Vec<Point>],
        normals: Option<&[Vec<Point>]>,
        max_pairs: usize,
    ) -> Self {
        let (mut g, mut b) = (Vec::new(), Vec::new());
        let (mut m, mut t, mut rows) = (0, 0, 0);
        for f in 0..counts.len() {
            let (mut gf, mut bf) = (Vec::new(), Vec::new());
            for (j, p) in points[f].iter().enumerate() {
                let n = normals.map(|all| all[f][j]);
                let n = n.as_ref().map(std::slice::from_ref);
                let gm = grasp_matrix_model(std::slice::from_ref(p), n, dim, contact);
                let bm = stiffness_matrix_model(std::slice::from_ref(p), n, dim, contact);
                (m, t, rows) = (gm.nrows(), gm.ncols(), bm.nrows());
                // nalgebra is column-major: the transpose's storage is the row-major block.
                gf.extend(gm.transpose().iter());
                bf.extend(bm.transpose().iter());
            }
            g.push(gf);
            b.push(bf);
        }
        let mut blocks = Blocks {
            g,
            b,
            grams: std::sync::OnceLock::new(),
            counts: counts.to_vec(),
            max_pairs,
            m,
            t,
            rows,
            singular: [false; 2],
            line_class: [Vec::new(), Vec::new()],
        };
        blocks.line_class =
            [Mapping::Grasp, Mapping::Stiffness].map(|kind| blocks.classes(kind, counts));
        // (Not for planar point contacts: their kernels' closed forms decide there.)
        if !(dim == Dim::Planar && contact == ContactModel::PointFriction) {
            blocks.singular = [Mapping::Grasp, Mapping::Stiffness]
                .map(|kind| blocks.union_rank(kind, counts) < blocks.dims(kind, counts.len()).0);
        }
        blocks
    }

    /// The Gram tables, one per [`Mapping`], built on the first call: one budget for both
    /// mappings' pair tables, `G`'s first.
    #[inline]
    fn grams(&self) -> &[GramTable; 2] {
        self.grams.get_or_init(|| {
            let grasp = GramTable::new(self, Mapping::Grasp, &self.counts, self.max_pairs);
            let left = self.max_pairs - grasp.pair_entries();
            [
                grasp,
                GramTable::new(self, Mapping::Stiffness, &self.counts, left),
            ]
        })
    }

    /// The [`structural_rank`] of the union of every candidate's pattern of entries above
    /// the [`negligible_level`]: finger `f`'s block row `a` (a row of `G`, a column of `B`)
    /// may be above it where it is, at some sample, above half that level times the
    /// smallest largest entry any candidate can have (the largest over fingers of the
    /// smallest over samples of the block's largest entry; the half covers rounding).
    /// Every candidate's pattern lies within that union, hence its structural rank is at
    /// most this.
    fn union_rank(&self, kind: Mapping, counts: &[usize]) -> usize {
        let q0 = self.q0(kind);
        let block_max = |f: usize, j: usize| {
            (0..self.m)
                .flat_map(|a| (0..q0).map(move |c| (a, c)))
                .map(|(a, c)| self.n_at(kind, f, j, a, c).abs())
                .fold(0.0f64, f64::max)
        };
        let smallest_max = (0..counts.len())
            .map(|f| {
                (0..counts[f])
                    .map(|j| block_max(f, j))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0f64, f64::max);
        let level = 0.5 * negligible_level(self.m * counts.len(), q0) * smallest_max;
        let mut lines = Vec::with_capacity(self.m * counts.len());
        for (f, &n) in counts.iter().enumerate() {
            for a in 0..self.m {
                let mut mask = 0u64;
                for j in 0..n {
                    for c in 0..q0 {
                        if self.n_at(kind, f, j, a, c).abs() > level {
                            mask |= 1 << c;
                        }
                    }
                }
                lines.push(mask);
            }
        }
        if lines.len() > 64 || q0 > 64 {
            return self.dims(kind, counts.len()).0; // nothing known
        }
        structural_rank(&lines)
    }

    /// The [`line_key`] classes of every block row of this kind (see `line_class`), or none
    /// when no candidate can have enough repeated or zero rows to be singular by them.
    fn classes(&self, kind: Mapping, counts: &[usize]) -> Vec<Vec<u32>> {
        let (q0, m, nf) = (self.q0(kind), self.m, counts.len());
        let mut ids: HashMap<Vec<u64>, u32> = HashMap::new();
        let classes: Vec<Vec<u32>> = (0..nf)
            .map(|f| {
                (0..counts[f] * m)
                    .map(|line| {
                        let values = (0..q0).map(|c| self.n_at(kind, f, line / m, line % m, c));
                        match line_key(values) {
                            None => ZERO_LINE,
                            Some(key) => {
                                let next = ids.len() as u32;
                                *ids.entry(key).or_insert(next)
                            }
                        }
                    })
                    .collect()
            })
            .collect();
        // Which classes occur at two places a candidate can hold together: two fingers, or
        // one block twice.
        let mut holder = vec![(usize::MAX, usize::MAX); ids.len()];
        let mut shared = vec![false; ids.len()];
        for (f, row) in classes.iter().enumerate() {
            for (line, &id) in row.iter().enumerate() {
                if id == ZERO_LINE {
                    continue;
                }
                let (h, j) = (&mut holder[id as usize], line / m);
                if h.0 == usize::MAX {
                    *h = (f, j);
                } else if h.0 != f || h.1 == j {
                    shared[id as usize] = true;
                }
            }
        }
        // A candidate's lines that are zero or have a twin, at most.
        let most: usize = classes
            .iter()
            .zip(counts)
            .map(|(row, &n)| {
                (0..n)
                    .map(|j| {
                        row[j * m..(j + 1) * m]
                            .iter()
                            .filter(|&&id| id == ZERO_LINE || shared[id as usize])
                            .count()
                    })
                    .max()
                    .unwrap_or(0)
            })
            .sum();
        // Singular by them needs `lines - distinct > lines - min(rows, cols)`.
        if most > m * nf - self.dims(kind, nf).0 {
            classes
        } else {
            Vec::new()
        }
    }

    /// Whether the candidate's matrix of this kind has [`repeated_lines`] by its rows of
    /// `N` (rows of `G`, columns of `B`): fewer distinct nonzero ones up to sign than its
    /// smaller dimension. Then its smallest singular value is exactly 0 and
    /// [`crate::model::indices::singular_extremes`] says so without its SVD.
    #[inline]
    pub(crate) fn repeated_lines(&self, kind: Mapping, digits: &[usize]) -> bool {
        let classes = &self.line_class[kind as usize];
        if classes.is_empty() {
            return false;
        }
        let mut ids = [0u32; MAX_FINGERS * 4];
        let n = nonzero_classes(classes, self.m, digits, &mut ids);
        let ids = &mut ids[..n];
        ids.sort_unstable();
        let distinct = 1 + ids.windows(2).filter(|w| w[0] != w[1]).count();
        (if n == 0 { 0 } else { distinct }) < self.dims(kind, digits.len()).0
    }

    /// [`Blocks::repeated_lines`] for a candidate of a row (candidates that differ in the
    /// last finger's sample only): the distinct classes of the fingers before the last are
    /// found once per row (`row`, found again once its `ready` is reset), each candidate's own
    /// counted against them. The same count, so the same answer.
    #[inline]
    pub(crate) fn repeated_lines_in_row(
        &self,
        kind: Mapping,
        digits: &[usize],
        row: &mut RowLines,
    ) -> bool {
        let classes = &self.line_class[kind as usize];
        if classes.is_empty() {
            return false;
        }
        let (m, last) = (self.m, digits.len() - 1);
        if !row.ready {
            let n = nonzero_classes(classes, m, &digits[..last], &mut row.ids);
            let ids = &mut row.ids[..n];
            ids.sort_unstable();
            // Distinct, in order.
            let mut d = 0;
            for i in 0..n {
                if d == 0 || row.ids[i] != row.ids[d - 1] {
                    row.ids[d] = row.ids[i];
                    d += 1;
                }
            }
            row.distinct = d;
            row.ready = true;
        }
        // The row's own lines add at most `m` classes, and none removes one.
        let small = self.dims(kind, digits.len()).0;
        if row.distinct >= small {
            return false;
        }
        if row.distinct + m < small {
            return true;
        }
        let lead = &row.ids[..row.distinct];
        let own = &classes[last][digits[last] * m..(digits[last] + 1) * m];
        let mut distinct = row.distinct;
        for (a, &id) in own.iter().enumerate() {
            if id != ZERO_LINE && lead.binary_search(&id).is_err() && !own[..a].contains(&id) {
                distinct += 1;
            }
        }
        distinct < small
    }

    /// Whether every candidate's matrix of this kind is
    /// [`crate::model::indices::structurally_singular`], by the
    /// union of their patterns ([`Blocks::union_rank`]): its smallest singular value is then
    /// 0 for every candidate, and the index constant.
    #[inline]
    pub(crate) fn structurally_singular(&self, kind: Mapping) -> bool {
        self.singular[kind as usize]
    }

    /// Entries of the pair tables built, both mappings.
    #[cfg(test)]
    pub(crate) fn pair_table_entries(&self) -> usize {
        self.grams().iter().map(GramTable::pair_entries).sum()
    }

    /// Finger `f`'s block of `G` at sample `j` (`m x t`).
    #[inline]
    pub(crate) fn g(&self, f: usize, j: usize) -> &[f64] {
        let len = self.m * self.t;
        &self.g[f][j * len..(j + 1) * len]
    }

    /// Finger `f`'s block of `B` at sample `j` (`rows x m`).
    #[inline]
    pub(crate) fn b(&self, f: usize, j: usize) -> &[f64] {
        let len = self.rows * self.m;
        &self.b[f][j * len..(j + 1) * len]
    }

    /// Element `(a, c)` of finger `f`'s block at sample `j` as rows, `N_f` (`m x q0`): the
    /// block of `G` itself, the transposed block of `B`.
    #[inline]
    pub(crate) fn n_at(&self, kind: Mapping, f: usize, j: usize, a: usize, c: usize) -> f64 {
        match kind {
            Mapping::Grasp => self.g(f, j)[a * self.t + c],
            Mapping::Stiffness => self.b(f, j)[c * self.m + a],
        }
    }

    /// The dot product of two block rows `(finger, sample, row)` of `N` ([`Blocks::n_at`]):
    /// an entry of `N N^T`, in the one summation order the Gram tables use.
    #[inline]
    fn row_dot(&self, kind: Mapping, x: (usize, usize, usize), y: (usize, usize, usize)) -> f64 {
        (0..self.q0(kind))
            .map(|c| self.n_at(kind, x.0, x.1, x.2, c) * self.n_at(kind, y.0, y.1, y.2, c))
            .sum()
    }

    /// Row `a` of `N_f` (see [`Blocks::n_at`]) at sample `j`, into `out[..q0]`.
    #[inline]
    pub(crate) fn n_row(&self, kind: Mapping, f: usize, j: usize, a: usize, out: &mut [f64]) {
        match kind {
            Mapping::Grasp => out[..self.t].copy_from_slice(&self.g(f, j)[a * self.t..][..self.t]),
            Mapping::Stiffness => {
                let b = self.b(f, j);
                for (c, v) in out[..self.rows].iter_mut().enumerate() {
                    *v = b[c * self.m + a];
                }
            }
        }
    }

    /// The candidate's Gram matrix of this kind (of the smaller dimension, as [`decide`]
    /// forms it) into `out`, zero on entry, entry `(i, k)` at `out[i * stride + k]`.
    #[inline]
    pub(crate) fn gram(&self, kind: Mapping, digits: &[usize], out: &mut [f64], stride: usize) {
        self.grams()[kind as usize].fill(self, kind, digits, out, stride);
    }

    /// Whether the candidate's Gram matrix of this kind is `N N^T` (`m x m` blocks per pair
    /// of fingers, [`GramTable`]'s column layout): then a change of one finger changes one
    /// block row and column only.
    #[inline]
    pub(crate) fn column_layout(&self, kind: Mapping) -> bool {
        !self.grams()[kind as usize].rows_layout
    }

    /// Column layout, `M = m`: the `M x M` block `(f, g)` (`f <= g`) of a candidate's Gram
    /// matrix whose fingers `f` and `g` are at samples `j` and `k`, as [`Blocks::gram`]
    /// forms it (bit for bit).
    #[inline(always)]
    pub(crate) fn gram_block<const M: usize>(
        &self,
        kind: Mapping,
        (f, j): (usize, usize),
        (g, k): (usize, usize),
    ) -> [[f64; M]; M] {
        let table = &self.grams()[kind as usize];
        debug_assert!(!table.rows_layout && self.m == M && f <= g);
        if f == g {
            table.diagonal::<M>(f, j)
        } else {
            table.pair::<M>(self, kind, (f, j), (g, k))
        }
    }

    /// `q0`, the columns of the blocks as rows (see [`Blocks::n_at`]).
    #[inline]
    pub(crate) fn q0(&self, kind: Mapping) -> usize {
        match kind {
            Mapping::Grasp => self.t,
            Mapping::Stiffness => self.rows,
        }
    }

    /// `(n, inner)` of the candidate's matrix of this kind for `nf` fingers: its smaller and
    /// larger dimension.
    #[inline]
    pub(crate) fn dims(&self, kind: Mapping, nf: usize) -> (usize, usize) {
        let (a, b) = (self.m * nf, self.q0(kind));
        (a.min(b), a.max(b))
    }

    /// [`decide`] for the candidate's matrix of this kind, with the kernels' rank cut-off
    /// factor for it.
    #[inline]
    pub(crate) fn decide(
        &self,
        kind: Mapping,
        digits: &[usize],
        need: Option<SingularLimits>,
    ) -> Option<(Decision, f64)> {
        self.decide_filled(
            kind,
            digits,
            need,
            |a, stride| self.gram(kind, digits, a, stride),
            None,
        )
    }

    /// [`decide`] for the candidate's Gram matrix of this kind as `fill` writes it, with
    /// the rank cut-off factor.
    #[inline(always)]
    fn decide_filled(
        &self,
        kind: Mapping,
        digits: &[usize],
        need: Option<SingularLimits>,
        fill: impl Fn(&mut [f64], usize),
        lead: Option<&[f64]>,
    ) -> Option<(Decision, f64)> {
        let (n, inner) = self.dims(kind, digits.len());
        let cut = cut_off(n, inner);
        if let Some(gram) = self.force_block(kind, digits, lead) {
            // The test by the Schur complement, the brackets (where it fails) from the
            // same Gram matrix, filled.
            if need.is_some_and(|need| force_block::certain(&gram, need)) {
                return Some((Decision::Certain, cut));
            }
            return Some((decide(kind, n, inner, fill, None)?, cut));
        }
        Some((decide(kind, n, inner, fill, need)?, cut))
    }

    /// The candidate's Gram matrix of `G` as a [`ForceBlockGram`] where its tables have
    /// the force block ([`GramTable::force_identity`]), its entries those
    /// [`Blocks::gram`] (or, from a row's `lead`, [`Blocks::decide_after`]) forms: the same
    /// sums, bit for bit.
    #[inline(always)]
    fn force_block(
        &self,
        kind: Mapping,
        digits: &[usize],
        lead: Option<&[f64]>,
    ) -> Option<ForceBlockGram> {
        if kind != Mapping::Grasp {
            return None;
        }
        let table = &self.grams()[kind as usize];
        if !table.force_identity {
            return None;
        }
        const Q: usize = 6;
        let last = digits.len() - 1;
        // (As arrays: the entries' indices are then checked at compile time.)
        let own: &[f64; Q * Q] = table.diag[last][digits[last] * Q * Q..][..Q * Q]
            .try_into()
            .ok()?;
        let lead: Option<&[f64; Q * Q]> = match lead {
            Some(lead) => Some(lead.get(..Q * Q)?.try_into().ok()?),
            None => None,
        };
        let entry = |i: usize, j: usize| match lead {
            Some(lead) => lead[i * Q + j] + own[i * Q + j],
            None => {
                let mut v = 0.0;
                for (f, &k) in digits.iter().enumerate() {
                    v += table.diag[f][k * Q * Q + i * Q + j];
                }
                v
            }
        };
        let (_, inner) = self.dims(kind, digits.len());
        Some(ForceBlockGram {
            a: entry(0, 0),
            // The lower triangle, as the factorization reads it (the tables are symmetric,
            // bit for bit).
            c: std::array::from_fn(|k| std::array::from_fn(|j| entry(3 + j, k))),
            d: std::array::from_fn(|i| std::array::from_fn(|l| entry(3 + i.max(l), 3 + i.min(l)))),
            inner,
        })
    }

    /// Row layout ([`GramTable`]): whether the candidate's Gram matrix of this kind is a
    /// sum of per-sample tables, so that a row of candidates (differing in the last
    /// finger's sample) shares the sum over the fingers before the last ([`Blocks::lead_gram`]).
    #[inline]
    pub(crate) fn row_layout(&self, kind: Mapping) -> bool {
        self.grams()[kind as usize].rows_layout
    }

    /// Row layout: the sum of the tables of the fingers before the last, at the samples
    /// `prefix`, into `out` (`q0 x q0`, resized), added in the order [`Blocks::gram`]
    /// adds them, so that [`Blocks::decide_after`] forms the same Gram matrix bit for bit.
    pub(crate) fn lead_gram(&self, kind: Mapping, prefix: &[usize], out: &mut Vec<f64>) {
        let table = &self.grams()[kind as usize];
        debug_assert!(table.rows_layout);
        let q = self.q0(kind);
        out.clear();
        out.resize(q * q, 0.0);
        for (f, &j) in prefix.iter().enumerate() {
            for (o, v) in out.iter_mut().zip(&table.diag[f][j * q * q..][..q * q]) {
                *o += v;
            }
        }
    }

    /// [`Blocks::decide`]'s single-factorization test alone ([`certain`]): whether it
    /// shows `need` for the candidate's matrix of this kind (`None`: too large a matrix).
    #[inline]
    pub(crate) fn certain(
        &self,
        kind: Mapping,
        digits: &[usize],
        need: SingularLimits,
    ) -> Option<bool> {
        if let Some(gram) = self.force_block(kind, digits, None) {
            return Some(force_block::certain(&gram, need));
        }
        let (n, inner) = self.dims(kind, digits.len());
        certain(
            kind,
            n,
            inner,
            |a, stride| self.gram(kind, digits, a, stride),
            need,
        )
    }

    /// [`Blocks::decide`] for a candidate of a row whose fingers before the last sum to
    /// `lead` ([`Blocks::lead_gram`]): the Gram matrix is `lead` plus the last finger's
    /// table, the same sums as [`Blocks::gram`]'s (one table added instead of `nf`).
    #[inline]
    pub(crate) fn decide_after(
        &self,
        kind: Mapping,
        digits: &[usize],
        lead: &[f64],
        need: Option<SingularLimits>,
    ) -> Option<(Decision, f64)> {
        self.decide_filled(
            kind,
            digits,
            need,
            |a, stride| self.gram_after(kind, digits, lead, a, stride),
            Some(lead),
        )
    }

    /// Row layout: [`Blocks::gram`] from the row's `lead` ([`Blocks::lead_gram`]) and the
    /// last finger's table, the same bits.
    #[inline]
    fn gram_after(
        &self,
        kind: Mapping,
        digits: &[usize],
        lead: &[f64],
        out: &mut [f64],
        stride: usize,
    ) {
        let table = &self.grams()[kind as usize];
        debug_assert!(table.rows_layout);
        let q = self.q0(kind);
        let last = digits.len() - 1;
        let own = &table.diag[last][digits[last] * q * q..][..q * q];
        for i in 0..q {
            let row = &mut out[i * stride..][..q];
            for ((o, l), v) in row.iter_mut().zip(&lead[i * q..][..q]).zip(&own[i * q..]) {
                *o = l + v;
            }
        }
    }

    /// Certified brackets of the extreme singular values of the candidate's matrix of this
    /// kind, with the rank cut-off factor.
    #[inline]
    pub(crate) fn brackets(
        &self,
        kind: Mapping,
        digits: &[usize],
    ) -> Option<(SingularBrackets, f64)> {
        match self.decide(kind, digits, None)? {
            (Decision::Brackets(b), cut) => Some((b, cut)),
            (Decision::Certain, _) => None, // not reached: nothing was asked
        }
    }
}

/// Writes the line classes other than [`ZERO_LINE`] of the fingers at samples `digits`
/// (`m` lines each, `classes` as in [`Blocks::repeated_lines`]) to `out`, in order; their
/// count.
#[inline(always)]
fn nonzero_classes(classes: &[Vec<u32>], m: usize, digits: &[usize], out: &mut [u32]) -> usize {
    let mut n = 0;
    for (f, &j) in digits.iter().enumerate() {
        for &id in &classes[f][j * m..(j + 1) * m] {
            if id != ZERO_LINE {
                out[n] = id;
                n += 1;
            }
        }
    }
    n
}

/// The distinct line classes of a row's fingers before the last, sorted
/// ([`Blocks::repeated_lines_in_row`]), found at the row's first candidate (`ready`).
pub(crate) struct RowLines {
    ids: [u32; MAX_FINGERS * 4],
    distinct: usize,
    pub(crate) ready: bool,
}

impl Default for RowLines {
    fn default() -> Self {
        RowLines {
            ids: [0; MAX_FINGERS * 4],
            distinct: 0,
            ready: false,
        }
    }
}

/// Most entries the column-layout [`GramTable`]s of both mappings keep together for the
/// pairs of fingers: `8 m^2 sum_{f < g} n_f n_g` bytes per table, at most 64 MiB in all
/// (docs/performance.md, section 8). A table that does not fit is not built: its pair
/// blocks are then computed when needed, from the per-sample blocks, with the same
/// products summed in the same order (the same bits).
pub(crate) const MAX_PAIR_ENTRIES: usize = (64 << 20) / std::mem::size_of::<f64>();

/// What a candidate's Gram matrix of the smaller dimension is assembled from. With the
/// blocks as rows `N_f` (`m x q0`, [`Blocks::n_at`]) stacked into `N` (`m nf x q0`):
/// * row layout (`m nf >= q0`): `N^T N = sum_f N_f^T N_f`, one `q0 x q0` table per sample;
/// * column layout (`m nf < q0`): `N N^T`, whose `m x m` blocks `N_f N_g^T` are tabled per
///   sample (`f = g`) and per pair of samples (`f < g`).
///
/// Every entry is a sum of at most `inner` products in some order, so the rounding bound
/// of [`crate::certify::spectrum`] (`gamma_inner |N|^T |N|`) holds as for a Gram matrix formed
/// directly.
#[derive(Clone)]
struct GramTable {
    rows_layout: bool,
    /// Row layout, 6 x 6 (spatial `G`): whether every table's force block (the leading
    /// 3 x 3) is exactly the identity, as each contact's force rows `[I, K_f]` of point
    /// contacts with friction and soft fingers make it. Then every candidate's is exactly
    /// `nf I` (sums of ones and zeros) and its test runs on the 3 x 3 Schur complement
    /// ([`ForceBlockGram`]).
    force_identity: bool,
    /// Per finger, per sample: the `q0 x q0` (row layout) or `m x m` (column layout) block.
    diag: Vec<Vec<f64>>,
    /// Column layout, pair `f < g` at `f * nf + g`: `N_f(j) N_g(k)^T` at `(j n_g + k) m^2`.
    pairs: Vec<Vec<f64>>,
    /// Samples per finger.
    counts: Vec<usize>,
}

impl GramTable {
    /// The tables of this kind, pair blocks only up to `max_pairs` entries in all.
    fn new(blocks: &Blocks, kind: Mapping, counts: &[usize], max_pairs: usize) -> Self {
        let (m, q0, nf) = (blocks.m, blocks.q0(kind), counts.len());
        let rows_layout = m * nf >= q0;
        let dot = |f, j, a, g, k, b| blocks.row_dot(kind, (f, j, a), (g, k, b));
        let mut diag = Vec::with_capacity(nf);
        for (f, &n) in counts.iter().enumerate() {
            let mut d = Vec::new();
            for j in 0..n {
                if rows_layout {
                    let mut t = vec![0.0; q0 * q0];
                    for a in 0..m {
                        for i in 0..q0 {
                            let v = blocks.n_at(kind, f, j, a, i);
                            if v == 0.0 {
                                continue;
                            }
                            for c in 0..=i {
                                t[i * q0 + c] += v * blocks.n_at(kind, f, j, a, c);
                            }
                        }
                    }
                    for i in 0..q0 {
                        for c in 0..i {
                            t[c * q0 + i] = t[i * q0 + c];
                        }
                    }
                    d.extend(t);
                } else {
                    for a in 0..m {
                        for b in 0..m {
                            d.push(dot(f, j, a.min(b), f, j, a.max(b)));
                        }
                    }
                }
            }
            diag.push(d);
        }
        let mut pairs = vec![Vec::new(); nf * nf];
        // Checked: the product of two sample counts may not fit (then nothing is built).
        let entries = (0..nf)
            .flat_map(|f| (f + 1..nf).map(move |g| (f, g)))
            .try_fold(0usize, |sum, (f, g)| {
                counts[f]
                    .checked_mul(counts[g])?
                    .checked_mul(m * m)?
                    .checked_add(sum)
            });
        if !rows_layout && entries.is_some_and(|e| e <= max_pairs) {
            for f in 0..nf {
                for g in f + 1..nf {
                    let mut t = Vec::with_capacity(counts[f] * counts[g] * m * m);
                    for j in 0..counts[f] {
                        for k in 0..counts[g] {
                            for a in 0..m {
                                for b in 0..m {
                                    t.push(dot(f, j, a, g, k, b));
                                }
                            }
                        }
                    }
                    pairs[f * nf + g] = t;
                }
            }
        }
        let force_identity = rows_layout
            && kind == Mapping::Grasp
            && q0 == 6
            && diag.iter().all(|tables| {
                tables.chunks_exact(q0 * q0).all(|t| {
                    (0..3).all(|i| (0..3).all(|j| t[i * q0 + j] == if i == j { 1.0 } else { 0.0 }))
                })
            });
        GramTable {
            rows_layout,
            force_identity,
            diag,
            pairs,
            counts: counts.to_vec(),
        }
    }

    /// Entries of the pair tables built.
    fn pair_entries(&self) -> usize {
        self.pairs.iter().map(Vec::len).sum()
    }

    /// The candidate's Gram matrix into `out` (zero on entry), entry `(i, k)` at
    /// `out[i * stride + k]`.
    #[inline]
    fn fill(
        &self,
        blocks: &Blocks,
        kind: Mapping,
        digits: &[usize],
        out: &mut [f64],
        stride: usize,
    ) {
        let m = blocks.m;
        if self.rows_layout {
            // `out` is zero on entry ([`decide`]). The common sizes with compile-time
            // lengths (the run-time loops were a tenth of the spatial search).
            let q = blocks.q0(kind);
            match (q, stride) {
                (3, 3) => return self.fill_rows::<3>(digits, out),
                (6, 6) => return self.fill_rows::<6>(digits, out),
                // The stiffness mapping of four or more soft fingers (15 rows).
                (15, 15) => return self.fill_rows::<15>(digits, out),
                _ => {}
            }
            for (f, &j) in digits.iter().enumerate() {
                let t = &self.diag[f][j * q * q..][..q * q];
                for i in 0..q {
                    for (o, v) in out[i * stride..i * stride + q]
                        .iter_mut()
                        .zip(&t[i * q..][..q])
                    {
                        *o += v;
                    }
                }
            }
            return;
        }
        // The block size as a compile-time constant: the small copies are then moves (with
        // a run-time `m` they compile to calls to memcpy, a tenth of the search's time).
        match m {
            1 => self.fill_columns::<1>(blocks, kind, digits, out, stride),
            2 => self.fill_columns::<2>(blocks, kind, digits, out, stride),
            3 => self.fill_columns::<3>(blocks, kind, digits, out, stride),
            _ => self.fill_columns::<4>(blocks, kind, digits, out, stride),
        }
    }

    /// [`GramTable::fill`] for the row layout with `Q = q0` and a stride of `Q`: the same
    /// sums in the same order.
    #[inline(always)]
    fn fill_rows<const Q: usize>(&self, digits: &[usize], out: &mut [f64]) {
        let out = &mut out[..Q * Q];
        for (f, &j) in digits.iter().enumerate() {
            let t = &self.diag[f][j * Q * Q..][..Q * Q];
            for (o, v) in out.iter_mut().zip(t) {
                *o += v;
            }
        }
    }

    /// Column layout: the block `N_f(j) N_g(k)^T` (`f < g`) of a candidate's Gram matrix,
    /// `(f, j)` and `(g, k)` the fingers and their samples.
    #[inline(always)]
    fn pair<const M: usize>(
        &self,
        blocks: &Blocks,
        kind: Mapping,
        (f, j): (usize, usize),
        (g, k): (usize, usize),
    ) -> [[f64; M]; M] {
        let nf = self.counts.len();
        let table = &self.pairs[f * nf + g];
        let mut block = [[0.0; M]; M];
        if table.is_empty() {
            for (a, row) in block.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v = blocks.row_dot(kind, (f, j, a), (g, k, b));
                }
            }
        } else {
            let base = (j * self.counts[g] + k) * M * M;
            let t = &table[base..base + M * M];
            for (a, row) in block.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v = t[a * M + b];
                }
            }
        }
        block
    }

    /// Column layout: the diagonal block `N_f(j) N_f(j)^T`.
    #[inline(always)]
    fn diagonal<const M: usize>(&self, f: usize, j: usize) -> [[f64; M]; M] {
        let d = &self.diag[f][j * M * M..][..M * M];
        std::array::from_fn(|a| std::array::from_fn(|b| d[a * M + b]))
    }

    /// [`GramTable::fill`] for the column layout with `M = m` rows per contact (`M <= 4`).
    #[inline(always)]
    fn fill_columns<const M: usize>(
        &self,
        blocks: &Blocks,
        kind: Mapping,
        digits: &[usize],
        out: &mut [f64],
        stride: usize,
    ) {
        debug_assert_eq!(blocks.m, M);
        let nf = digits.len();
        for f in 0..nf {
            let d = self.diagonal::<M>(f, digits[f]);
            for a in 0..M {
                let row: &mut [f64; M] = (&mut out[(f * M + a) * stride + f * M..][..M])
                    .try_into()
                    .unwrap_or_else(|_| unreachable!());
                *row = d[a];
            }
            for g in f + 1..nf {
                let block = self.pair::<M>(blocks, kind, (f, digits[f]), (g, digits[g]));
                // Block (f, g) and its transpose (g, f).
                for (a, row) in block.iter().enumerate() {
                    for (b, &v) in row.iter().enumerate() {
                        out[(f * M + a) * stride + g * M + b] = v;
                        out[(g * M + b) * stride + f * M + a] = v;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::kernel::sampled::Sampled;
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::problem::Problem;

    /// The grasp matrix's test by the Schur complement ([`ForceBlockGram`]) decides every
    /// candidate as the general test on the filled 6 x 6 Gram matrix does and leaves the
    /// same warm vectors, bit for bit: point contacts and soft fingers, three to five
    /// fingers on random point sets, limits just inside and just outside the exact singular
    /// values (SVD), warm vectors from earlier candidates; and a row's `lead` gives the same
    /// matrix as the whole sum.
    #[test]
    fn force_block_test_is_the_general_one() {
        use crate::certify::spectrum::{certain, with_warm, WarmStart};
        use crate::model::contact::ContactModel;
        use crate::model::indices::singular_extremes;
        use crate::model::jacobian::grasp_matrix_model;
        let mut state = 0x0123_4567_89ab_cdefu64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut settled, mut open) = (0, 0);
        for (nf, contact) in [
            (3, ContactModel::PointFriction),
            (4, ContactModel::PointFriction),
            (5, ContactModel::PointFriction),
            (3, ContactModel::SoftFinger),
            (4, ContactModel::SoftFinger),
        ] {
            let regions: Vec<Region> = (0..nf)
                .map(|_| {
                    let (mut points, mut normals) = (Vec::new(), Vec::new());
                    for _ in 0..6 {
                        let u = [next(), next(), next()];
                        let l = u.iter().map(|a| a * a).sum::<f64>().sqrt();
                        points.push([0.05 * next(), 0.05 * next(), 0.05 * next()]);
                        normals.push([u[0] / l, u[1] / l, u[2] / l]);
                    }
                    Region::Points {
                        points,
                        normals: Some(normals),
                        reference: None,
                    }
                })
                .collect();
            let problem = Problem::new(Dim::Spatial, regions, vec![6; nf])
                .unwrap()
                .with_contact(contact)
                .unwrap();
            let s = Sampled::new(&problem).unwrap();
            let blocks = s.blocks();
            assert!(blocks.grams()[0].force_identity);
            let (n, inner) = blocks.dims(Mapping::Grasp, nf);
            let set = |w: WarmStart| with_warm(Mapping::Grasp, |v| *v = w);
            let get = || with_warm(Mapping::Grasp, |v| *v);
            let mut warm = WarmStart {
                n,
                top: [0.0; crate::certify::spectrum::MAX_N],
                bottom: [0.0; crate::certify::spectrum::MAX_N],
            };
            for i in 0..n {
                warm.top[i] = 1.0 + 0.1 * i as f64;
                warm.bottom[i] = next();
            }
            for _ in 0..200 {
                let digits: Vec<usize> = (0..nf).map(|_| ((next() + 0.5) * 6.0) as usize).collect();
                let mut lead = Vec::new();
                blocks.lead_gram(Mapping::Grasp, &digits[..nf - 1], &mut lead);
                let whole = blocks.force_block(Mapping::Grasp, &digits, None).unwrap();
                let row = blocks
                    .force_block(Mapping::Grasp, &digits, Some(&lead))
                    .unwrap();
                let bits = |g: &ForceBlockGram| {
                    let mut v = vec![g.a.to_bits()];
                    v.extend(g.c.iter().chain(&g.d).flatten().map(|x| x.to_bits()));
                    v
                };
                assert_eq!(bits(&whole), bits(&row));
                let p: Vec<_> = (0..nf).map(|f| s.points[f][digits[f]]).collect();
                let normals: Option<Vec<_>> = s
                    .normals
                    .as_ref()
                    .map(|ns| (0..nf).map(|f| ns[f][digits[f]]).collect());
                let g = grasp_matrix_model(&p, normals.as_deref(), s.dim, s.contact);
                let (lo, hi) = singular_extremes(g);
                for _ in 0..4 {
                    // Within 1e-1 to 1e-7 of the exact value: every limit on its side of it
                    // for half the tests, on either side for the others.
                    let r: [f64; 10] = std::array::from_fn(|_| next());
                    let inside = r[9] < 0.0;
                    let near = |v: f64, k: usize, side: f64| {
                        let e = [1e-1, 1e-3, 1e-7, 1e-2, 1e-5][((r[k] + 0.5) * 5.0) as usize];
                        v * (1.0 + e * if inside { side } else { r[k + 4].signum() })
                    };
                    let need = SingularLimits {
                        lo_abs: near(lo, 0, -1.0),
                        hi_abs: near(lo, 1, 1.0),
                        lo_rel: near(lo / hi, 2, -1.0),
                        hi_rel: near(lo / hi, 3, 1.0),
                        any: r[8] > 0.3,
                    };
                    set(warm);
                    let general = certain(
                        Mapping::Grasp,
                        n,
                        inner,
                        |a, stride| blocks.gram(Mapping::Grasp, &digits, a, stride),
                        need,
                    );
                    let after_general = get();
                    set(warm);
                    let by_block = blocks.certain(Mapping::Grasp, &digits, need);
                    let after_block = get();
                    assert_eq!(general, by_block, "{digits:?} {need:?}");
                    let vectors = |w: &WarmStart| {
                        w.top
                            .iter()
                            .chain(&w.bottom)
                            .map(|x| x.to_bits())
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(vectors(&after_general), vectors(&after_block));
                    if by_block == Some(true) {
                        settled += 1;
                    } else {
                        open += 1;
                    }
                    warm = after_block;
                }
            }
        }
        assert!(
            settled > 300 && open > 1000,
            "{settled} settled, {open} open"
        );
    }

    /// The per-candidate test of repeated lines is the dense one's, on every candidate of
    /// box faces whose samples line up across opposite faces (frictionless and point
    /// contacts: repeated rows of `G`, repeated columns of `B`), and finds some.
    #[test]
    fn repeated_lines_agree_with_the_dense_matrices() {
        use crate::kernel::sampled::each_digits;
        use crate::model::contact::ContactModel;
        use crate::model::geometry::{Patch, PatchShape};
        use crate::model::indices::repeated_lines;
        let face = |c: [f64; 3], u: [f64; 3], v: [f64; 3]| {
            Region::from(Patch {
                centre: c,
                u,
                v,
                shape: PatchShape::Rectangle,
                normal: None,
            })
        };
        let regions = vec![
            face([0.04, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]),
            face([-0.04, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.02]),
            face([0.0, 0.03, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.02]),
            face([0.0, -0.03, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.02]),
        ];
        for contact in [ContactModel::Frictionless, ContactModel::PointFriction] {
            let problem = Problem::new(Dim::Spatial, regions.clone(), vec![3; 4])
                .unwrap()
                .with_contact(contact)
                .unwrap();
            let s = Sampled::new(&problem).unwrap();
            let blocks = s.blocks();
            let mut found = [0; 2];
            let mut rows = [RowLines::default(), RowLines::default()];
            each_digits(&[0; 4], &s.counts, |d| {
                if d[3] == 0 {
                    rows.iter_mut().for_each(|r| r.ready = false);
                }
                let p = s.positions(d);
                let n: Option<Vec<Point>> = s
                    .normals
                    .as_ref()
                    .map(|all| (0..4).map(|f| all[f][d[f]]).collect());
                let n = n.as_deref();
                let dense = [
                    grasp_matrix_model(&p, n, Dim::Spatial, contact),
                    stiffness_matrix_model(&p, n, Dim::Spatial, contact),
                ];
                for (k, kind) in [Mapping::Grasp, Mapping::Stiffness].into_iter().enumerate() {
                    let fast = blocks.repeated_lines(kind, d);
                    // The fast test may only ever be a subset of the dense one.
                    assert!(
                        !fast || repeated_lines(&dense[k]),
                        "{contact:?} {kind:?} {d:?}"
                    );
                    found[k] += usize::from(fast);
                    // Along a row: the same answer.
                    let in_row = blocks.repeated_lines_in_row(kind, d, &mut rows[k]);
                    assert_eq!(in_row, fast, "{contact:?} {kind:?} {d:?}");
                }
            });
            match contact {
                ContactModel::Frictionless => assert!(found[0] > 0 && found[1] > 0),
                _ => assert!(found[1] > 0, "{found:?}"),
            }
        }
    }

    /// A row's sum of the tables before the last finger plus the last one's is the
    /// candidate's Gram matrix to the bit, for both row-layout mappings (point contacts:
    /// `G`, 6 x 6; soft fingers: `G` and `B`, 15 x 15), at every stride the kernels use.
    #[test]
    fn row_sums_give_the_same_gram_matrices() {
        use crate::kernel::sampled::each_digits;
        use crate::model::contact::ContactModel;
        let mut next = {
            let mut state = 0x2545_f491_4f6c_dd1du64;
            move || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            }
        };
        let mut cloud = |k: usize| {
            let points: Vec<[f64; 3]> = (0..k).map(|_| [next(), next(), next()]).collect();
            let normals: Vec<[f64; 3]> = (0..k)
                .map(|_| {
                    let n = [next(), next(), next() + 0.7];
                    let r = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                    [n[0] / r, n[1] / r, n[2] / r]
                })
                .collect();
            Region::Points {
                points,
                normals: Some(normals),
                reference: None,
            }
        };
        let regions: Vec<Region> = (0..4).map(|_| cloud(3)).collect();
        let mut checked = 0;
        for contact in [ContactModel::PointFriction, ContactModel::SoftFinger] {
            let problem = Problem::new(Dim::Spatial, regions.clone(), vec![1; 4])
                .unwrap()
                .with_contact(contact)
                .unwrap();
            let s = Sampled::new(&problem).unwrap();
            let blocks = s.blocks();
            for kind in [Mapping::Grasp, Mapping::Stiffness] {
                if !blocks.row_layout(kind) {
                    continue;
                }
                let q = blocks.q0(kind);
                let mut lead = Vec::new();
                each_digits(&[0; 4], &s.counts, |d| {
                    blocks.lead_gram(kind, &d[..3], &mut lead);
                    for stride in [q, q + 3] {
                        let (mut a, mut b) = (vec![0.0; q * stride], vec![0.0; q * stride]);
                        blocks.gram(kind, d, &mut a, stride);
                        blocks.gram_after(kind, d, &lead, &mut b, stride);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&a), bits(&b), "{contact:?} {kind:?} {d:?}");
                    }
                    checked += 1;
                });
            }
        }
        // G for point contacts; G and B for soft fingers.
        assert_eq!(checked, 3 * 81);
    }

    /// Without pair tables (beyond the cap) the Gram matrices are the tabled ones to the
    /// bit: the same products summed in the same order.
    #[test]
    fn capped_pair_tables_give_the_same_gram_matrices() {
        let seg = |a: [f64; 3], b: [f64; 3]| Region::Segment(Segment::new(a, b));
        let problem = Problem::new(
            Dim::Spatial,
            vec![
                seg([-0.05, -0.03, -0.02], [-0.05, 0.031, 0.017]),
                seg([0.05, -0.026, 0.02], [0.05, 0.03, -0.013]),
                seg([-0.018, 0.05, -0.03], [0.024, 0.05, 0.029]),
                seg([0.02, -0.05, -0.027], [-0.021, -0.05, 0.026]),
            ],
            vec![5; 4],
        )
        .unwrap();
        let s = Sampled::new(&problem).unwrap();
        let blocks = s.blocks().clone();
        // Spatial point contacts, four fingers: B's blocks are columns (pair tables).
        let capped = GramTable::new(&blocks, Mapping::Stiffness, &s.counts, 0);
        assert!(capped.pairs.iter().all(Vec::is_empty));
        assert!(blocks.grams()[1].pairs.iter().any(|t| !t.is_empty()));
        let n = blocks.m * 4;
        for digits in [[0, 1, 2, 3], [4, 4, 0, 2], [2, 0, 3, 1]] {
            let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
            blocks.gram(Mapping::Stiffness, &digits, &mut a, n);
            capped.fill(&blocks, Mapping::Stiffness, &digits, &mut b, n);
            assert_eq!(a, b, "{digits:?}");
            assert!(a.iter().all(|v| v.is_finite()) && a.iter().any(|&v| v != 0.0));
        }
    }
}
