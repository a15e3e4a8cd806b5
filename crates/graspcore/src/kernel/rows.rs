//! Row factorizations: pass 1's single-factorization test ([`crate::certify::spectrum`])
//! along a *row* of candidates, those that differ only in the last finger's sample. Where a
//! Gram matrix has the column layout ([`Blocks::column_layout`]), the leading block's
//! `L D L^T` is computed once per row ([`Row::start`]) and each candidate factors only its
//! border rows ([`Row::settles`]); [`applies`] says where it is used. The derivation and its
//! rounding analysis: docs/performance.md, section 3.

// Dense small-matrix kernels read most clearly with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::certify::spectrum::{
    cut_off, half_step_bound, ldl_columns, rounding, solve_rounding, with_warm, Mapping,
    Requirements, SingularLimits, MAX_N,
};
use crate::kernel::blocks::Blocks;
use crate::model::geometry::dot_n as dot;
use crate::model::problem::MAX_FINGERS;

/// What [`Row::start`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowStart {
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
pub(crate) fn applies(blocks: &Blocks, kind: Mapping, nf: usize) -> bool {
    let lead = blocks.m * nf.saturating_sub(1);
    nf >= 2
        && blocks.column_layout(kind)
        && blocks.dims(kind, nf).0 <= MAX_N
        && with_row_sizes!(blocks.m, lead, |_P, _M| true, false)
}

/// The shared part of the test for one row of candidates, `M = m` rows per contact, the
/// leading block (`p` rows) padded to the capacity `P >= p` with a decoupled unit block:
/// every loop then has a compile-time length. Entries past `p` (and above the diagonal)
/// of the factors, vectors and border rows are zero; the dot products run over the whole
/// capacity, adding exact zeros.
pub(crate) struct Row<const P: usize, const M: usize> {
    kind: Mapping,
    nf: usize,
    /// Gram dimension `m nf`, leading block `p = n - m`, the matrix's larger dimension.
    n: usize,
    p: usize,
    inner: usize,
    /// Sample indices of the fingers before the last.
    prefix: [usize; MAX_FINGERS],
    /// The leading block's unit lower factor by columns, `lead[k][i] = L_ik` (`i > k`,
    /// zero elsewhere).
    lead: [[f64; P]; P],
    /// Its reciprocal pivots `1 / d_i`.
    inv: [f64; P],
    /// The current candidate's border rows of the factor (`L_21`, by rows, and the unit
    /// lower `L_22`) and their reciprocal pivots.
    border: [[f64; P]; M],
    corner: [[f64; M]; M],
    inv_border: [f64; M],
    tau: f64,
    req: Option<Requirements>,
    /// Trace of the leading block.
    trace_lead: f64,
    /// The row's top vector (the warm one when the row started), over the leading block
    /// and the border, `x^T x`, and `x_1^T A_11 x_1`.
    x: [f64; P],
    x_border: [f64; M],
    xx: f64,
    x_lead: f64,
    /// The row's bottom vector `b` (the warm one when the row started), `b^T b`, the
    /// forward solve `y = L^-1 b` (the border part the current candidate's) and
    /// `sum_{i < p} y_i^2 / d_i`.
    b: [f64; P],
    b_border: [f64; M],
    bb: f64,
    /// `b_1^T A_11 b_1` for the Rayleigh quotient of `b` where there is no lower
    /// requirement, and whether that quotient is tried: until it first fails to settle a
    /// candidate of the row, or `b` is renewed.
    b_lead: f64,
    rayleigh: bool,
    y: [f64; P],
    y_border: [f64; M],
    q_lead: f64,
}

impl<const P: usize, const M: usize> Row<P, M> {
    /// Storage for the rows of candidates of `nf` fingers, for `kind`'s Gram matrix, which
    /// must have the column layout with `m = M` and `m (nf - 1) <= P`.
    pub(crate) fn new(blocks: &Blocks, kind: Mapping, nf: usize) -> Self {
        let (n, inner) = blocks.dims(kind, nf);
        debug_assert!(blocks.column_layout(kind) && blocks.m == M && n == M * nf);
        debug_assert!(n - M <= P);
        Row {
            kind,
            nf,
            n,
            p: n - M,
            inner,
            prefix: [0; MAX_FINGERS],
            lead: [[0.0; P]; P],
            inv: [0.0; P],
            border: [[0.0; P]; M],
            corner: [[0.0; M]; M],
            inv_border: [0.0; M],
            tau: 0.0,
            req: None,
            trace_lead: 0.0,
            x: [0.0; P],
            x_border: [0.0; M],
            xx: 0.0,
            x_lead: 0.0,
            b: [0.0; P],
            b_border: [0.0; M],
            bb: 0.0,
            b_lead: 0.0,
            rayleigh: false,
            y: [0.0; P],
            y_border: [0.0; M],
            q_lead: 0.0,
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
        need: SingularLimits,
    ) -> RowStart {
        let (n, p, nf) = (self.n, self.p, self.nf);
        let ready = with_warm(self.kind, |w| {
            if w.n != n {
                return false;
            }
            self.x[..p].copy_from_slice(&w.top[..p]);
            self.x_border.copy_from_slice(&w.top[p..n]);
            self.b[..p].copy_from_slice(&w.bottom[..p]);
            self.b_border.copy_from_slice(&w.bottom[p..n]);
            true
        });
        if !ready {
            return RowStart::Untried;
        }
        self.prefix[..nf - 1].copy_from_slice(prefix);
        // The leading block's lower triangle into `lead` by columns (factored below in
        // place): lead[k][i] = A_ik for i >= k.
        for f in 0..nf - 1 {
            for g in 0..=f {
                let block = blocks.gram_block::<M>(self.kind, (g, prefix[g]), (f, prefix[f]));
                for c in 0..M {
                    let col = &mut self.lead[g * M + c];
                    for a in 0..M {
                        // Block (f, g) is the transpose of (g, f).
                        if g < f || a >= c {
                            col[f * M + a] = block[c][a];
                        }
                    }
                }
            }
        }
        let lead = &self.lead;
        self.trace_lead = (0..p).map(|i| lead[i][i]).sum();
        let x = &self.x;
        self.xx = dot(x, x) + dot(&self.x_border, &self.x_border);
        let quadratic = |x: &[f64; P]| -> f64 {
            (0..p)
                .map(|i| {
                    let off: f64 = (0..i).map(|k| lead[k][i] * x[k]).sum();
                    x[i] * (lead[i][i] * x[i] + 2.0 * off)
                })
                .sum()
        };
        self.x_lead = quadratic(x);
        self.b_lead = quadratic(&self.b);
        self.rayleigh = true;
        // Bounds for every candidate of the row: its trace is at most `trace_max`, and its
        // largest eigenvalue at most `lambda_max(A_11) + lambda_max(A_22)` (A is the Gram
        // matrix of the concatenation of two blocks of columns), each at most its
        // Gershgorin bound (the largest absolute row sum).
        // (The row sums by columns of the lower triangle, over the whole capacity: the
        // entries past `p` are zero but for the padding's diagonal, which only rows past
        // `p` see. Compile-time lengths; the loop by `at` was a quarter of the start.)
        let mut sums = [0.0f64; P];
        for k in 0..P {
            let col = &lead[k];
            sums[k] += col[k].abs();
            for i in k + 1..P {
                let v = col[i].abs();
                sums[i] += v;
                sums[k] += v;
            }
        }
        let lead_rows = sums[..p].iter().fold(0.0, |m: f64, &v| m.max(v));
        let (mut last_trace, mut last_rows) = (0.0f64, 0.0f64);
        for j in last {
            let own = blocks.gram_block::<M>(self.kind, (nf - 1, j), (nf - 1, j));
            last_trace = last_trace.max((0..M).map(|a| own[a][a]).sum());
            for row in &own {
                last_rows = last_rows.max(row.iter().map(|v| v.abs()).sum());
            }
        }
        let trace_max = self.trace_lead + last_trace;
        let delta = rounding(n, self.inner, trace_max);
        let max_hi = (lead_rows + last_rows).min(trace_max) + delta;
        let Some(req) = Requirements::new(need, max_hi, cut_off(n, self.inner)) else {
            return RowStart::Useless;
        };
        self.req = Some(req);
        self.tau = req.tau(delta);
        // A_11 - tau I, the padding a unit block; then the diagonal cleared (the dot
        // products over whole columns must not see the pivots).
        for i in 0..P {
            self.lead[i][i] = if i < p {
                self.lead[i][i] - self.tau
            } else {
                1.0
            };
        }
        if !ldl_columns(&mut self.lead, &mut self.inv) {
            return RowStart::Useless;
        }
        for i in 0..P {
            self.lead[i][i] = 0.0;
        }
        let b = &self.b;
        self.bb = dot(b, b) + dot(&self.b_border, &self.b_border);
        self.forward_lead();
        if !(self.bb > 0.0 && self.xx > 0.0) {
            return RowStart::Useless;
        }
        RowStart::Ready
    }

    /// [`Row::settles`] for the candidate at sample `j` of the row `prefix` (last finger
    /// at `last`), the row started at its first use with `need()` (not while that is
    /// `None`); `state` is the row's [`RowStart`], `Untried` when it begins.
    #[inline]
    pub(crate) fn settles_started(
        &mut self,
        state: &mut RowStart,
        blocks: &Blocks,
        (prefix, last): (&[usize], std::ops::Range<usize>),
        j: usize,
        need: impl FnOnce() -> Option<SingularLimits>,
    ) -> bool {
        if *state == RowStart::Untried {
            if let Some(need) = need() {
                *state = self.start(blocks, prefix, last, need);
            }
        }
        *state == RowStart::Ready && self.settles(blocks, j)
    }

    /// Whether the test settles the candidate of the row whose last finger is at sample
    /// `j`: its exact extreme singular values then certainly satisfy the row's `need`.
    #[inline]
    pub(crate) fn settles(&mut self, blocks: &Blocks, j: usize) -> bool {
        let (n, nf) = (self.n, self.nf);
        let Some(req) = self.req else {
            return false;
        };
        // The border rows of A: blocks (g, last) for the fingers g before the last, then
        // the last finger's own block (columns past p stay zero).
        let last = nf - 1;
        for g in 0..last {
            let block = blocks.gram_block::<M>(self.kind, (g, self.prefix[g]), (last, j));
            for (b, row) in self.border.iter_mut().enumerate() {
                for a in 0..M {
                    row[g * M + a] = block[a][b];
                }
            }
        }
        let own = blocks.gram_block::<M>(self.kind, (last, j), (last, j));
        let trace = self.trace_lead + (0..M).map(|b| own[b][b]).sum::<f64>();
        // x^T A x from the leading block's part and the border's.
        let quadratic = |lead: f64, v: &[f64; P], v_border: &[f64; M]| {
            let mut cross = 0.0;
            let mut own_q = 0.0;
            for b in 0..M {
                cross += v_border[b] * dot(&self.border[b], v);
                own_q += v_border[b] * dot(&own[b], v_border);
            }
            lead + 2.0 * cross + own_q
        };
        let xax = quadratic(self.x_lead, &self.x, &self.x_border);
        let delta = rounding(n, self.inner, trace);
        let solve_err = solve_rounding(n, trace);
        let max_lo = (xax / self.xx - solve_err - delta).max(0.0);
        // Without a lower requirement, the Rayleigh quotient of the bottom vector b may
        // already bound lambda_min from above well enough: no factorization.
        if self.rayleigh && !req.lower() {
            let bab = quadratic(self.b_lead, &self.b, &self.b_border);
            if req.met(bab / self.bb + solve_err + delta, max_lo) {
                return true;
            }
            self.rayleigh = false;
        }
        if !self.factor_border(&own) {
            return false;
        }
        // The forward solve of the border and the bound from above.
        for b in 0..M {
            self.y_border[b] = self.b_border[b]
                - dot(&self.border[b], &self.y)
                - dot(&self.corner[b], &self.y_border);
        }
        let q = self.q_lead
            + (0..M)
                .map(|b| self.y_border[b] * self.y_border[b] * self.inv_border[b])
                .sum::<f64>();
        let half = half_step_bound(self.bb, q, n);
        if q > 0.0 && req.met(half + self.tau + solve_err + delta, max_lo) {
            return true;
        }
        // The whole inverse step; it is also the better vector for the rest of the row.
        let (z, z_border) = self.inverse_step();
        let zb = dot(&z, &self.b) + dot(&z_border, &self.b_border);
        let zz = dot(&z, &z) + dot(&z_border, &z_border);
        let settled = zz > 0.0 && req.met(zb / zz + self.tau + solve_err + delta, max_lo);
        self.renew_bottom(&z, &z_border, zz);
        settled
    }

    /// Takes `(z, z_border)` (of squared norm `zz`), scaled to unit length, as the row's
    /// bottom vector `b` and as the warm one: the leading forward solve again.
    fn renew_bottom(&mut self, z: &[f64; P], z_border: &[f64; M], zz: f64) {
        let norm = zz.sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return;
        }
        let r = 1.0 / norm;
        self.b = z.map(|v| v * r);
        self.b_border = z_border.map(|v| v * r);
        self.bb = dot(&self.b, &self.b) + dot(&self.b_border, &self.b_border);
        self.rayleigh = false;
        self.forward_lead();
        let (n, p) = (self.n, self.p);
        with_warm(self.kind, |w| {
            if w.n == n {
                w.bottom[..p].copy_from_slice(&self.b[..p]);
                w.bottom[p..n].copy_from_slice(&self.b_border);
            }
        });
    }

    /// `y_1 = L_11^-1 b_1` and `sum_i y_i^2 / d_i` over the leading block.
    fn forward_lead(&mut self) {
        self.y = self.b;
        for k in 0..P {
            let yk = self.y[k];
            for (y, l) in self.y.iter_mut().zip(&self.lead[k]) {
                *y -= l * yk;
            }
        }
        self.q_lead = (0..P).map(|i| self.y[i] * self.y[i] * self.inv[i]).sum();
    }

    /// The factor's border rows from the border rows of `A` in `border` and the last
    /// finger's own block `own`: right-looking over the leading columns (each step one
    /// multiply-subtract on the dependent chain), the `m` rows side by side, then the
    /// `m x m` corner.
    #[inline(always)]
    fn factor_border(&mut self, own: &[[f64; M]; M]) -> bool {
        let mut u = [[0.0; P]; M];
        let mut d: [f64; M] = std::array::from_fn(|b| own[b][b] - self.tau);
        // Row by row in a local copy (kept in registers; the rows' chains still overlap).
        for b in 0..M {
            let mut w = self.border[b];
            let mut ub_row = [0.0; P];
            let mut db = d[b];
            for k in 0..P {
                let ub = w[k];
                ub_row[k] = ub;
                let l = ub * self.inv[k];
                db -= ub * l;
                // Entries up to k of the column are zero (w[k] becomes l): only those
                // below it are updated.
                for (wi, li) in w[k + 1..].iter_mut().zip(&self.lead[k][k + 1..]) {
                    *wi -= ub * li;
                }
                w[k] = l;
            }
            self.border[b] = w;
            u[b] = ub_row;
            d[b] = db;
        }
        let mut uc = [[0.0; M]; M];
        for c in 0..M {
            let dc = d[c];
            if dc.is_nan() || dc <= 0.0 {
                return false;
            }
            let r = 1.0 / dc;
            self.inv_border[c] = r;
            for b in c + 1..M {
                let ub = own[b][c] - dot(&self.border[c], &u[b]) - dot(&self.corner[c], &uc[b]);
                uc[b][c] = ub;
                let l = ub * r;
                self.corner[b][c] = l;
                d[b] -= ub * l;
            }
        }
        true
    }

    /// `z = (A - tau I)^-1 b` for the factored candidate (leading part, border part):
    /// `D^-1` and the backward solve on its forward solve `y`.
    #[inline]
    fn inverse_step(&self) -> ([f64; P], [f64; M]) {
        let mut z: [f64; P] = std::array::from_fn(|i| self.y[i] * self.inv[i]);
        let mut zb: [f64; M] = std::array::from_fn(|b| self.y_border[b] * self.inv_border[b]);
        for b in (0..M).rev() {
            let v = zb[b];
            for c in 0..b {
                zb[c] -= self.corner[b][c] * v;
            }
            for (zk, l) in z.iter_mut().zip(&self.border[b]) {
                *zk -= l * v;
            }
        }
        // z_k -= sum_{i > k} L_ik z_i, the newest term last (the dependent chain).
        for k in (0..P).rev() {
            let s: f64 = (k + 1..P).rev().map(|i| self.lead[k][i] * z[i]).sum();
            z[k] -= s;
        }
        (z, zb)
    }
}

/// Runs `$body` with the consts `$p` (a leading-block capacity of at least `$lead`) and
/// `$m` (`$m_val`, the rows per contact) for the supported combinations, `$none` otherwise.
macro_rules! with_row_sizes {
    ($m_val:expr, $lead:expr, |$p:ident, $m:ident| $body:expr, $none:expr) => {{
        macro_rules! arm {
            ($pv:literal, $mv:literal) => {{
                const $p: usize = $pv;
                const $m: usize = $mv;
                $body
            }};
        }
        match ($m_val, $lead) {
            (1, 0..=3) => arm!(3, 1),
            (1, 4..=6) => arm!(6, 1),
            (1, 7..=9) => arm!(9, 1),
            (1, 10..=12) => arm!(12, 1),
            (1, 13..=20) => arm!(20, 1),
            (2, 0..=3) => arm!(3, 2),
            (3, 0..=3) => arm!(3, 3),
            (3, 4..=6) => arm!(6, 3),
            (3, 7..=9) => arm!(9, 3),
            (4, 0..=4) => arm!(4, 4),
            (4, 5..=8) => arm!(8, 4),
            _ => $none,
        }
    }};
}
pub(crate) use with_row_sizes;

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::kernel::candidates::{GenericKernel, Kernel};
    use crate::kernel::sampled::{each_digits, Sampled};
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::indices::idx;
    use crate::model::problem::{ContactModel, Problem};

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

    fn need(lo_rel: f64, hi_rel: f64) -> SingularLimits {
        SingularLimits {
            lo_abs: 0.0,
            lo_rel,
            hi_abs: f64::INFINITY,
            hi_rel,
            any: false,
        }
    }

    /// The grasp matrix's rows (frictionless contacts: its Gram matrices have the column
    /// layout): a settled candidate has the kernels' exact `sigma_min = 1 / force_ratio`
    /// and `task_isotropy` inside the requirements, for requirements around them (some
    /// just excluding them), with warm vectors of the candidate itself; most comfortable
    /// ones are settled.
    #[test]
    fn grasp_rows_settle_only_what_holds() {
        let mut checked = 0;
        for (problem, _) in problems() {
            let s = Sampled::new(&problem).unwrap();
            let blocks = s.blocks().clone();
            let nf = s.fingers();
            if !applies(&blocks, Mapping::Grasp, nf) {
                continue;
            }
            let lead = blocks.m * (nf - 1);
            let (comfortable, settled) = with_row_sizes!(
                blocks.m,
                lead,
                |P, M| check_grasp::<P, M>(&s),
                unreachable!()
            );
            assert!(
                comfortable > 100 && settled * 10 >= comfortable * 9,
                "{settled} of {comfortable}"
            );
            checked += 1;
        }
        assert!(checked > 0, "no problem with rows of the grasp matrix");
    }

    fn check_grasp<const P: usize, const M: usize>(s: &Sampled) -> (usize, usize) {
        let kern = GenericKernel::new(s);
        let blocks = s.blocks().clone();
        let nf = s.fingers();
        let last = nf - 1;
        let lo: Vec<usize> = vec![0; last];
        let hi: Vec<usize> = s.counts[..last].to_vec();
        let range = 0..s.counts[last];
        let mut row = Row::<P, M>::new(&blocks, Mapping::Grasp, nf);
        let (mut comfortable, mut settled) = (0, 0);
        each_digits(&lo, &hi, |prefix| {
            let mut digits = prefix.to_vec();
            digits.push(0);
            for j in range.clone() {
                digits[last] = j;
                let raw = kern.raw(&digits).unwrap();
                let (force, task) = (raw[idx::FORCE_RATIO], raw[idx::TASK_ISOTROPY]);
                if !force.is_finite() {
                    continue;
                }
                let smin = 1.0 / force;
                blocks.decide(Mapping::Grasp, &digits, None).unwrap();
                let limits = [(0.5, 2.0), (0.999, 1.001), (1.001, 2.0), (0.5, 0.999)];
                for (k, &(a, b)) in limits.iter().enumerate() {
                    for abs in [false, true] {
                        let need = SingularLimits {
                            lo_abs: if abs { smin * a } else { smin * 0.5 },
                            hi_abs: if abs { smin * b } else { smin * 2.0 },
                            lo_rel: if abs { task * 0.5 } else { task * a },
                            hi_rel: if abs { (task * 2.0).min(2.0) } else { task * b },
                            any: false,
                        };
                        if row.start(&blocks, prefix, range.clone(), need) != RowStart::Ready {
                            continue;
                        }
                        let ok = row.settles(&blocks, j);
                        let holds = need.lo_abs < smin
                            && smin < need.hi_abs
                            && need.lo_rel < task
                            && task < need.hi_rel;
                        assert!(
                            !ok || holds,
                            "{prefix:?} {j}: {smin:e}, {task:e} settled inside {need:?}"
                        );
                        if k == 0 && !abs {
                            comfortable += 1;
                            settled += ok as usize;
                        }
                    }
                }
            }
        });
        (comfortable, settled)
    }

    /// What `settles` certifies holds for the kernels' exact values: for every candidate
    /// and requirements around its own stiffness isotropy `r` (some just excluding it), a
    /// settled candidate has `lo < r < hi`, also along whole rows from one warm start; and
    /// the test is not idle (with the candidate's own warm vectors it settles most
    /// candidates whose requirement leaves room, and with an upper requirement alone most
    /// candidates, rank-deficient ones included). Returns (roomy, settled of them, settled
    /// along rows, settled by an upper requirement alone).
    fn check<const P: usize, const M: usize>(s: &Sampled) -> (usize, usize, usize, usize) {
        let kern = GenericKernel::new(s);
        let blocks = s.blocks().clone();
        let nf = s.fingers();
        assert!(blocks.column_layout(Mapping::Stiffness) && blocks.m == M);
        let last = nf - 1;
        let lo: Vec<usize> = vec![0; last];
        let hi: Vec<usize> = s.counts[..last].to_vec();
        let range = 0..s.counts[last];
        let (mut roomy, mut settled, mut along, mut upper) = (0, 0, 0, 0);
        let mut row = Row::<P, M>::new(&blocks, Mapping::Stiffness, nf);
        each_digits(&lo, &hi, |prefix| {
            let mut digits = prefix.to_vec();
            digits.push(0);
            // The kernels' values along the row, and warm vectors from its first candidate.
            let r: Vec<f64> = range
                .clone()
                .map(|j| {
                    digits[last] = j;
                    kern.raw(&digits).unwrap()[idx::STIFFNESS_ISOTROPY]
                })
                .collect();
            digits[last] = 0;
            blocks.decide(Mapping::Stiffness, &digits, None).unwrap();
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
                        != RowStart::Ready
                    {
                        continue;
                    }
                    if row.settles(&blocks, j) {
                        assert!(
                            lo_rel < rj && rj < hi_rel,
                            "{prefix:?} {j}: {rj:e} settled inside ({lo_rel:e}, {hi_rel:e})"
                        );
                    }
                }
                // A roomy requirement, with warm vectors of the candidate itself.
                digits[last] = j;
                blocks.decide(Mapping::Stiffness, &digits, None).unwrap();
                roomy += 1;
                let ok = row.start(&blocks, prefix, range.clone(), need(rj * 0.5, rj * 2.0))
                    == RowStart::Ready
                    && row.settles(&blocks, j);
                settled += ok as usize;
                // No lower requirement (the bounds' minimum at 0).
                let hi_rel = rj * 2.0 + 1e-5;
                if row.start(&blocks, prefix, range.clone(), need(0.0, hi_rel)) == RowStart::Ready
                    && row.settles(&blocks, j)
                {
                    assert!(
                        rj < hi_rel,
                        "{prefix:?} {j}: {rj:e} settled below {hi_rel:e}"
                    );
                    upper += 1;
                }
                // Upper requirements alone at or just below the value (the Rayleigh
                // quotient of the candidate's own bottom vector tried first): never
                // settled.
                for b in [0.5, 0.9, 0.999, 1.0 - 1e-9, 1.0] {
                    let hi_rel = rj * b;
                    if row.start(&blocks, prefix, range.clone(), need(0.0, hi_rel))
                        == RowStart::Ready
                    {
                        assert!(
                            !row.settles(&blocks, j),
                            "{prefix:?} {j}: {rj:e} settled below {hi_rel:e}"
                        );
                    }
                }
            }
            // Along the row, from one warm start: settled or not, never wrongly.
            let (rmin, rmax) = r
                .iter()
                .fold((1.0f64, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            let (lo_rel, hi_rel) = (rmin * 0.5, rmax * 2.0);
            if row.start(&blocks, prefix, range.clone(), need(lo_rel, hi_rel)) == RowStart::Ready {
                for j in range.clone() {
                    if row.settles(&blocks, j) {
                        assert!(lo_rel < r[j] && r[j] < hi_rel);
                        along += 1;
                    }
                }
            }
        });
        (roomy, settled, along, upper)
    }

    #[test]
    fn settled_candidates_satisfy_the_need() {
        for (problem, degenerate) in problems() {
            let s = Sampled::new(&problem).unwrap();
            let blocks = s.blocks().clone();
            let lead = blocks.m * (s.fingers() - 1);
            let (roomy, settled, along, upper) =
                with_row_sizes!(blocks.m, lead, |P, M| check::<P, M>(&s), unreachable!());
            eprintln!(
                "{:?} {:?}: {settled} of {roomy} settled, {along} along rows, {upper} by an \
                 upper requirement alone",
                s.dim, s.contact
            );
            assert!(
                upper * 10 >= roomy * 9,
                "{upper} of {roomy} by an upper requirement"
            );
            if degenerate {
                assert_eq!(settled, 0);
            } else {
                assert!(settled * 10 >= roomy * 9, "{settled} of {roomy}");
            }
        }
    }
}
