//! Pass 1's single-factorization test ([`crate::spectrum`]) along a *row* of candidates:
//! candidates that differ only in the last finger's sample.
//!
//! Where a kind's Gram matrix has the column layout ([`Blocks::column_layout`]: `m x m`
//! blocks `N_f N_g^T` per pair of fingers, the stiffness mapping of spatial grasps with few
//! point contacts), the candidates of a row share its leading `p x p` block (`p = n - m`,
//! the fingers before the last) and differ in the last block row and column only. So the
//! `L D L^T` factorization of `A - tau I` is computed row by row (left-looking) and its
//! first `p` rows once per row of candidates; each candidate then factors its `m` border
//! rows (about `m p^2 / 2` multiply-adds where the whole factorization costs `n^3 / 6`)
//! with one shift `tau` for the whole row, chosen from bounds that hold for every candidate
//! of the row (the largest trace). All pivots positive proves `lambda_min > tau - delta`
//! as in [`crate::spectrum`]. From above, with `M = A - tau I` and the row's warm vector
//! `b` (fixed along the row: the forward solve `y_1 = L_11^-1 b_1` is the row's too),
//! `b^T M^-1 b <= ||b||^2 / lambda_min(M)`, so
//! `lambda_min(A) <= tau + ||b||^2 / sum_i y_i^2 / d_i` with `y = L^-1 b`: the forward
//! solve of the border alone. Where that does not settle the candidate, the backward solve
//! completes the inverse step `z = M^-1 b` and its Rayleigh quotient is tried, as in
//! [`crate::spectrum`]. `lambda_max` is bounded from below by the Rayleigh quotient of the
//! row's fixed top vector. At the end of a row, the inverse step of its last candidate is
//! the next warm vector.
//!
//! Rounding: the factors are those of an `L D L^T` factorization computed in a different
//! order of the same operations (each entry `a_ij - sum_k (d_k l_ik) l_jk`, then scaled by
//! the reciprocal pivot), so the backward error bound of [`crate::spectrum`] holds as it
//! is; `delta` and the solve's allowance use the candidate's own trace, `tau` the row's
//! largest (a larger `tau` only demands more). The computed `y` solves
//! `(L + dL) y = b` with `|dL| <= gamma_n |L|`, so `sum y_i^2 / d_i` is `b^T` times the
//! inverse of `M + E`, `|E| <= (2 gamma_n + gamma_n^2) |L| |D| |L^T|` (whose norm is at
//! most the trace), within the solve's allowance of [`crate::spectrum`]; the sum's own
//! rounding is relative (a factor `1 + 2 (n + 2) eps` on the bound).

// Dense small-matrix kernels read most clearly with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::blocks::Blocks;
use crate::planar::MAX_FINGERS;
use crate::spectrum::{
    cut_off, rounding, solve_rounding, with_warm, Inside, Kind, Requirements, MAX_N,
};

/// What [`Row::start`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Start {
    /// Not tried yet, or no warm vectors yet (try again at the next candidate).
    Untried,
    /// The row's leading block is factored: [`Row::settles`] may be called.
    Ready,
    /// The test cannot settle any candidate of the row (the leading block is not
    /// positive definite above the shift, or nothing can be shown).
    Useless,
}

/// Whether rows of candidates of `nf` fingers can use the test for `kind`: its Gram
/// matrices have the column layout, of a supported size.
pub(crate) fn applies(blocks: &Blocks, kind: Kind, nf: usize) -> bool {
    nf >= 2 && blocks.column_layout(kind) && blocks.dims(kind, nf).0 <= MAX_N
}

/// The shared part of the test for one row of candidates, `M = m` rows per contact.
pub(crate) struct Row<const M: usize> {
    kind: Kind,
    nf: usize,
    /// Gram dimension `m nf`, leading block `p = n - m`, the matrix's larger dimension.
    n: usize,
    p: usize,
    inner: usize,
    /// Sample indices of the fingers before the last.
    prefix: [usize; MAX_FINGERS],
    /// The unit lower factor, by rows: `l[i][k] = L_ik` for `k < i`; rows `p..n` are the
    /// current candidate's.
    l: [[f64; MAX_N]; MAX_N],
    /// Reciprocal pivots `1 / d_i`.
    inv: [f64; MAX_N],
    tau: f64,
    req: Option<Requirements>,
    /// Trace of the leading block.
    trace_lead: f64,
    /// The row's top vector (the warm one when the row started), `x^T x`, and
    /// `x_1^T A_11 x_1` over the leading block.
    x: [f64; MAX_N],
    xx: f64,
    x_lead: f64,
    /// The row's bottom vector `b` (the warm one when the row started), `b^T b`, the
    /// forward solve `y = L^-1 b` (rows `p..` the current candidate's) and
    /// `sum_{i < p} y_i^2 / d_i`.
    b: [f64; MAX_N],
    bb: f64,
    y: [f64; MAX_N],
    q_lead: f64,
    /// Whether rows `p..` of `l`, `inv` and `y` hold a factored candidate.
    factored: bool,
}

impl<const M: usize> Row<M> {
    /// Storage for the rows of candidates of `nf` fingers, for `kind`'s Gram matrix, which
    /// must have the column layout with `m = M`.
    pub(crate) fn new(blocks: &Blocks, kind: Kind, nf: usize) -> Self {
        let (n, inner) = blocks.dims(kind, nf);
        debug_assert!(blocks.column_layout(kind) && blocks.m == M && n == M * nf);
        Row {
            kind,
            nf,
            n,
            p: n - M,
            inner,
            prefix: [0; MAX_FINGERS],
            l: [[0.0; MAX_N]; MAX_N],
            inv: [0.0; MAX_N],
            tau: 0.0,
            req: None,
            trace_lead: 0.0,
            x: [0.0; MAX_N],
            xx: 0.0,
            x_lead: 0.0,
            b: [0.0; MAX_N],
            bb: 0.0,
            y: [0.0; MAX_N],
            q_lead: 0.0,
            factored: false,
        }
    }

    /// Starts the row of candidates whose fingers before the last are at samples `prefix`
    /// and whose last finger takes the samples `last`, for the requirement `need` (which
    /// must hold, or be looser, for every candidate the row is then used for).
    pub(crate) fn start(
        &mut self,
        blocks: &Blocks,
        prefix: &[usize],
        last: std::ops::Range<usize>,
        need: Inside,
    ) -> Start {
        let (n, p, nf) = (self.n, self.p, self.nf);
        let ready = with_warm(self.kind, |w| {
            if w.n != n {
                return false;
            }
            self.x[..n].copy_from_slice(&w.top[..n]);
            self.b[..n].copy_from_slice(&w.bottom[..n]);
            true
        });
        self.factored = false;
        if !ready {
            return Start::Untried;
        }
        self.prefix[..nf - 1].copy_from_slice(prefix);
        // The leading block's lower triangle into `l`, factored below in place.
        for f in 0..nf - 1 {
            for g in 0..=f {
                let block = blocks.gram_block::<M>(self.kind, (g, prefix[g]), (f, prefix[f]));
                for a in 0..M {
                    for b in 0..M {
                        // Block (f, g) is the transpose of (g, f).
                        self.l[f * M + a][g * M + b] = block[b][a];
                    }
                }
            }
        }
        self.trace_lead = (0..p).map(|i| self.l[i][i]).sum();
        let x = &self.x;
        self.xx = x[..n].iter().map(|v| v * v).sum();
        self.x_lead = (0..p)
            .map(|i| {
                let off: f64 = (0..i).map(|k| self.l[i][k] * x[k]).sum();
                x[i] * (self.l[i][i] * x[i] + 2.0 * off)
            })
            .sum();
        // Bounds for every candidate of the row: its trace is at most `trace_max`, and its
        // largest eigenvalue at most `gershgorin` (the largest absolute row sum, from the
        // leading block's rows and the largest border entries over the row).
        let mut lead_rows = [0.0f64; MAX_N];
        for i in 0..p {
            lead_rows[i] = (0..p)
                .map(|k| if k <= i { self.l[i][k] } else { self.l[k][i] }.abs())
                .sum();
        }
        let (mut last_trace, mut border_rows) = (0.0f64, 0.0f64);
        let mut border_max = [[0.0f64; MAX_N]; M];
        for j in last {
            let own = blocks.gram_block::<M>(self.kind, (nf - 1, j), (nf - 1, j));
            last_trace = last_trace.max((0..M).map(|a| own[a][a]).sum());
            for b in 0..M {
                let mut sum: f64 = own[b].iter().map(|v| v.abs()).sum();
                for g in 0..nf - 1 {
                    let block = blocks.gram_block::<M>(self.kind, (g, prefix[g]), (nf - 1, j));
                    for a in 0..M {
                        let v = block[a][b].abs();
                        sum += v;
                        border_max[b][g * M + a] = border_max[b][g * M + a].max(v);
                    }
                }
                border_rows = border_rows.max(sum);
            }
        }
        let gershgorin = (0..p)
            .map(|i| lead_rows[i] + (0..M).map(|b| border_max[b][i]).sum::<f64>())
            .fold(border_rows, f64::max);
        let trace_max = self.trace_lead + last_trace;
        let delta = rounding(n, self.inner, trace_max);
        let max_hi = gershgorin.min(trace_max) + delta;
        let Some(req) = Requirements::new(need, max_hi, cut_off(n, self.inner)) else {
            return Start::Useless;
        };
        self.req = Some(req);
        self.tau = req.tau(delta);
        for i in 0..p {
            if !self.factor_row(i) {
                return Start::Useless;
            }
        }
        let b = &self.b;
        self.bb = b[..n].iter().map(|v| v * v).sum();
        for i in 0..p {
            let s: f64 = self.l[i][..i]
                .iter()
                .zip(&self.y[..i])
                .map(|(l, y)| l * y)
                .sum();
            self.y[i] = b[i] - s;
        }
        self.q_lead = (0..p).map(|i| self.y[i] * self.y[i] * self.inv[i]).sum();
        if !(self.bb > 0.0 && self.xx > 0.0) {
            return Start::Useless;
        }
        Start::Ready
    }

    /// Row `i` of the factors of `A - tau I` from row `i` of `A` (in `l[i][..=i]`), the
    /// rows before it factored: `false` unless its pivot is positive.
    #[inline(always)]
    fn factor_row(&mut self, i: usize) -> bool {
        let (done, rest) = self.l.split_at_mut(i);
        let row = &mut rest[0];
        // u_k = a_ik - sum_q u_q L_kq (the unscaled d_k L_ik), then L_ik = u_k / d_k.
        let mut u = [0.0; MAX_N];
        let mut d = row[i] - self.tau;
        for k in 0..i {
            let lk = &done[k][..k];
            let s: f64 = lk.iter().zip(&u[..k]).map(|(l, u)| l * u).sum();
            let uk = row[k] - s;
            u[k] = uk;
            let lik = uk * self.inv[k];
            row[k] = lik;
            d -= uk * lik;
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        self.inv[i] = 1.0 / d;
        true
    }

    /// Whether the test settles the candidate of the row whose last finger is at sample
    /// `j`: its exact extreme singular values then certainly satisfy the row's `need`.
    #[inline]
    pub(crate) fn settles(&mut self, blocks: &Blocks, j: usize) -> bool {
        let (n, p, nf) = (self.n, self.p, self.nf);
        let Some(req) = self.req else {
            return false;
        };
        self.factored = false;
        // The border rows of A (rows p.. of `l`): blocks (g, last) for the fingers g
        // before the last, then the last finger's own block.
        let last = nf - 1;
        for g in 0..last {
            let block = blocks.gram_block::<M>(self.kind, (g, self.prefix[g]), (last, j));
            for b in 0..M {
                for a in 0..M {
                    self.l[p + b][g * M + a] = block[a][b];
                }
            }
        }
        let own = blocks.gram_block::<M>(self.kind, (last, j), (last, j));
        let mut trace = self.trace_lead;
        for b in 0..M {
            self.l[p + b][p..p + M].copy_from_slice(&own[b]);
            trace += own[b][b];
        }
        // x^T A x from the leading block's part and the border's.
        let x = &self.x;
        let mut cross = 0.0;
        let mut own_q = 0.0;
        for b in 0..M {
            let row = &self.l[p + b];
            let r: f64 = row[..p].iter().zip(&x[..p]).map(|(a, v)| a * v).sum();
            let o: f64 = (0..M).map(|c| row[p + c] * x[p + c]).sum();
            cross += x[p + b] * r;
            own_q += x[p + b] * o;
        }
        let xax = self.x_lead + 2.0 * cross + own_q;
        if !self.factor_border() {
            return false;
        }
        // The forward solve of the border and the bound from above.
        for b in 0..M {
            let i = p + b;
            let s: f64 = self.l[i][..i]
                .iter()
                .zip(&self.y[..i])
                .map(|(l, y)| l * y)
                .sum();
            self.y[i] = self.b[i] - s;
        }
        self.factored = true;
        let q = self.q_lead
            + (p..n)
                .map(|i| self.y[i] * self.y[i] * self.inv[i])
                .sum::<f64>();
        let delta = rounding(n, self.inner, trace);
        let solve_err = solve_rounding(n, trace);
        let max_lo = (xax / self.xx - solve_err - delta).max(0.0);
        let half = self.bb / q * (1.0 + 2.0 * (n as f64 + 2.0) * f64::EPSILON);
        if q > 0.0 && req.met(half + self.tau + solve_err + delta, max_lo) {
            return true;
        }
        // The whole inverse step.
        let z = self.inverse_step();
        let zb: f64 = z[..n].iter().zip(&self.b[..n]).map(|(a, b)| a * b).sum();
        let zz: f64 = z[..n].iter().map(|a| a * a).sum();
        zz > 0.0 && req.met(zb / zz + self.tau + solve_err + delta, max_lo)
    }

    /// The factors' rows `p..n` from the border rows of `A` in them: the `m` rows' first
    /// `p` columns side by side (independent chains), then the `m x m` corner.
    #[inline(always)]
    fn factor_border(&mut self) -> bool {
        let p = self.p;
        let (lead, border) = self.l.split_at_mut(p);
        let border = &mut border[..M];
        let mut u = [[0.0; MAX_N]; M];
        let mut d: [f64; M] = std::array::from_fn(|b| border[b][p + b] - self.tau);
        for k in 0..p {
            let lk = &lead[k][..k];
            let r = self.inv[k];
            for b in 0..M {
                let s: f64 = lk.iter().zip(&u[b][..k]).map(|(l, u)| l * u).sum();
                let ub = border[b][k] - s;
                u[b][k] = ub;
                let l = ub * r;
                border[b][k] = l;
                d[b] -= ub * l;
            }
        }
        for c in 0..M {
            let dc = d[c];
            if dc.is_nan() || dc <= 0.0 {
                return false;
            }
            let r = 1.0 / dc;
            self.inv[p + c] = r;
            let (upto, after) = border.split_at_mut(c + 1);
            let lc = &upto[c][..p + c];
            for (off, row) in after.iter_mut().enumerate() {
                let b = c + 1 + off;
                let s: f64 = lc.iter().zip(&u[b][..p + c]).map(|(l, u)| l * u).sum();
                let ub = row[p + c] - s;
                u[b][p + c] = ub;
                let l = ub * r;
                row[p + c] = l;
                d[b] -= ub * l;
            }
        }
        true
    }

    /// `z = (A - tau I)^-1 b` for the factored candidate: `D^-1` and the backward solve
    /// on its forward solve `y`.
    #[inline]
    fn inverse_step(&self) -> [f64; MAX_N] {
        let n = self.n;
        let mut z = [0.0; MAX_N];
        for i in 0..n {
            z[i] = self.y[i] * self.inv[i];
        }
        for i in (0..n).rev() {
            let v = z[i];
            for (zk, l) in z[..i].iter_mut().zip(&self.l[i][..i]) {
                *zk -= l * v;
            }
        }
        z
    }

    /// Ends the row: the inverse step of its last factored candidate becomes the warm
    /// bottom vector.
    pub(crate) fn finish(&self) {
        if !self.factored {
            return;
        }
        let n = self.n;
        let z = self.inverse_step();
        let norm = z[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 0.0 && norm.is_finite() {
            with_warm(self.kind, |w| {
                if w.n == n {
                    for (w, v) in w.bottom[..n].iter_mut().zip(&z[..n]) {
                        *w = v / norm;
                    }
                }
            });
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::candidates::{GenericKernel, Kernel, Sampled};
    use crate::geometry::{Dim, Region, Segment};
    use crate::problem::{ContactModel, Problem};
    use crate::prune::each_digits;

    fn seg(a: [f64; 3], b: [f64; 3], n: [f64; 3]) -> Region {
        Region::Segment(Segment::new(a, b).with_normal(n))
    }

    /// Problems whose stiffness mapping has column-layout Gram matrices: spatial point
    /// contacts (four fingers, m = 3), soft fingers (three, m = 4), frictionless contacts
    /// (spatial, five fingers, and planar, four; m = 1); each with whether its stiffness
    /// isotropy is 0 everywhere (then nothing may settle).
    fn problems() -> Vec<(Problem, bool)> {
        let cube = [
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
        let spatial = |faces: &[usize], model| {
            let regions = faces.iter().map(|&f| cube[f].clone()).collect();
            Problem::new(Dim::Spatial, regions, vec![5; faces.len()])
                .unwrap()
                .with_contact(model)
                .unwrap()
        };
        let planar = Problem::new(
            Dim::Planar,
            vec![
                seg([-0.03, -0.07, 0.0], [-0.03, -0.03, 0.0], [1.0, 0.0, 0.0]),
                seg([0.03, -0.07, 0.0], [0.03, -0.04, 0.0], [-1.0, 0.0, 0.0]),
                seg([-0.02, -0.1, 0.0], [0.02, -0.1, 0.0], [0.0, 1.0, 0.0]),
                seg([-0.01, -0.02, 0.0], [0.015, -0.02, 0.0], [0.0, -1.0, 0.0]),
            ],
            vec![6; 4],
        )
        .unwrap()
        .with_contact(ContactModel::Frictionless)
        .unwrap();
        vec![
            (spatial(&[0, 1, 2, 3], ContactModel::PointFriction), false),
            (spatial(&[0, 2, 4], ContactModel::SoftFinger), false),
            // Two torsion axes alike: the stiffness mapping is rank-deficient.
            (spatial(&[0, 1, 2], ContactModel::SoftFinger), true),
            (spatial(&[0, 1, 2, 3, 4], ContactModel::Frictionless), false),
            (planar, false),
        ]
    }

    fn need(lo_rel: f64, hi_rel: f64) -> Inside {
        Inside {
            lo_abs: 0.0,
            lo_rel,
            hi_abs: f64::INFINITY,
            hi_rel,
            any: false,
        }
    }

    /// What `settles` certifies holds for the kernels' exact values: for every candidate
    /// and requirements around its own stiffness isotropy `r` (some just excluding it), a
    /// settled candidate has `lo < r < hi`, also along whole rows from one warm start; and
    /// the test is not idle (with the candidate's own warm vectors it settles most
    /// candidates whose requirement leaves room). Returns (roomy, settled of them, settled
    /// along rows).
    fn check<const M: usize>(s: &Sampled) -> (usize, usize, usize) {
        let kern = GenericKernel::new(s);
        let blocks = Blocks::new(s);
        let nf = s.fingers();
        assert!(blocks.column_layout(Kind::Stiffness) && blocks.m == M);
        let last = nf - 1;
        let lo: Vec<usize> = vec![0; last];
        let hi: Vec<usize> = s.counts[..last].to_vec();
        let range = 0..s.counts[last];
        let (mut roomy, mut settled, mut along) = (0, 0, 0);
        let mut row = Row::<M>::new(&blocks, Kind::Stiffness, nf);
        each_digits(&lo, &hi, |prefix| {
            let mut digits = prefix.to_vec();
            digits.push(0);
            // The kernels' values along the row, and warm vectors from its first candidate.
            let r: Vec<f64> = range
                .clone()
                .map(|j| {
                    digits[last] = j;
                    kern.raw(&digits).unwrap()[4]
                })
                .collect();
            digits[last] = 0;
            blocks.decide(Kind::Stiffness, &digits, None).unwrap();
            for j in range.clone() {
                let rj = r[j];
                for (a, b) in [
                    (0.5, 2.0),
                    (0.99, 1.01),
                    (1.0 - 1e-7, 1.0 + 1e-7),
                    (1.0 - 1e-12, 1.0 + 1e-12),
                    (0.9, 1.0),
                    (1.0, 1.1),
                    (1.0 + 1e-9, 3.0),
                    (0.2, 1.0 - 1e-9),
                ] {
                    let (lo_rel, hi_rel) = (rj * a, rj * b);
                    if row.start(&blocks, prefix, range.clone(), need(lo_rel, hi_rel))
                        != Start::Ready
                    {
                        continue;
                    }
                    if row.settles(&blocks, j) {
                        assert!(
                            lo_rel < rj && rj < hi_rel,
                            "{prefix:?} {j}: {rj:e} settled inside ({lo_rel:e}, {hi_rel:e})"
                        );
                    }
                    row.finish();
                }
                // A roomy requirement, with warm vectors of the candidate itself.
                digits[last] = j;
                blocks.decide(Kind::Stiffness, &digits, None).unwrap();
                roomy += 1;
                let ok = row.start(&blocks, prefix, range.clone(), need(rj * 0.5, rj * 2.0))
                    == Start::Ready
                    && row.settles(&blocks, j);
                settled += ok as usize;
            }
            // Along the row, from one warm start: settled or not, never wrongly.
            let (rmin, rmax) = r
                .iter()
                .fold((1.0f64, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            let (lo_rel, hi_rel) = (rmin * 0.5, rmax * 2.0);
            if row.start(&blocks, prefix, range.clone(), need(lo_rel, hi_rel)) == Start::Ready {
                for j in range.clone() {
                    if row.settles(&blocks, j) {
                        assert!(lo_rel < r[j] && r[j] < hi_rel);
                        along += 1;
                    }
                }
                row.finish();
            }
        });
        (roomy, settled, along)
    }

    #[test]
    fn settled_candidates_satisfy_the_need() {
        for (problem, degenerate) in problems() {
            let s = Sampled::new(&problem).unwrap();
            let (roomy, settled, along) = match Blocks::new(&s).m {
                1 => check::<1>(&s),
                3 => check::<3>(&s),
                4 => check::<4>(&s),
                m => unreachable!("m = {m}"),
            };
            eprintln!(
                "{:?} {:?}: {settled} of {roomy} settled, {along} along rows",
                s.dim, s.contact
            );
            if degenerate {
                assert_eq!(settled, 0);
            } else {
                assert!(settled * 10 >= roomy * 9, "{settled} of {roomy}");
            }
        }
    }
}
