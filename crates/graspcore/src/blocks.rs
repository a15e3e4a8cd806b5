//! What each sample contributes to the grasp Jacobian `G` and the stiffness mapping `B`:
//! `G` stacks one block of rows per finger, `B` concatenates one block of columns per
//! finger (MODEL.md sections 2 and 3), so a candidate's matrices are assembled from
//! per-sample blocks computed once, for any dimension and contact model.

use crate::candidates::Sampled;
use crate::jacobian::{grasp_matrix_model, stiffness_matrix_model};
use crate::spectrum::{cut_off, decide, Decision, Inside, Kind, SingularBrackets};

/// Per finger, per sample: the blocks of `G` and `B`, row-major.
pub(crate) struct Blocks {
    g: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    /// Rows of `G` (columns of `B`) per contact.
    pub(crate) m: usize,
    /// Columns of `G`: 3 planar, 6 spatial.
    pub(crate) t: usize,
    /// Rows of `B`.
    pub(crate) rows: usize,
}

impl Blocks {
    pub(crate) fn new(s: &Sampled) -> Self {
        let (mut g, mut b) = (Vec::new(), Vec::new());
        let (mut m, mut t, mut rows) = (0, 0, 0);
        for f in 0..s.fingers() {
            let (mut gf, mut bf) = (Vec::new(), Vec::new());
            for (j, p) in s.points[f].iter().enumerate() {
                let n = s.normals.as_ref().map(|all| all[f][j]);
                let n = n.as_ref().map(std::slice::from_ref);
                let gm = grasp_matrix_model(std::slice::from_ref(p), n, s.dim, s.contact);
                let bm = stiffness_matrix_model(std::slice::from_ref(p), n, s.dim, s.contact);
                (m, t, rows) = (gm.nrows(), gm.ncols(), bm.nrows());
                // nalgebra is column-major: the transpose's storage is the row-major block.
                gf.extend(gm.transpose().iter());
                bf.extend(bm.transpose().iter());
            }
            g.push(gf);
            b.push(bf);
        }
        Blocks { g, b, m, t, rows }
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

    /// `(rows, cols)` of `G` for `nf` fingers.
    #[inline]
    fn grasp_dims(&self, nf: usize) -> (usize, usize) {
        (self.m * nf, self.t)
    }

    /// `(rows, cols)` of `B` for `nf` fingers.
    #[inline]
    fn stiffness_dims(&self, nf: usize) -> (usize, usize) {
        (self.rows, self.m * nf)
    }

    /// Line `k` of the larger dimension of the candidate's `G` (see
    /// [`crate::spectrum::decide`]).
    #[inline]
    fn grasp_line(&self, digits: &[usize], k: usize, out: &mut [f64]) {
        let (rows, cols) = self.grasp_dims(digits.len());
        if cols <= rows {
            let (f, r) = (k / self.m, k % self.m);
            out.copy_from_slice(&self.g(f, digits[f])[r * self.t..(r + 1) * self.t]);
        } else {
            for (i, v) in out.iter_mut().enumerate() {
                let (f, r) = (i / self.m, i % self.m);
                *v = self.g(f, digits[f])[r * self.t + k];
            }
        }
    }

    /// Line `k` of the larger dimension of the candidate's `B`, as
    /// [`Blocks::grasp_line`].
    #[inline]
    fn stiffness_line(&self, digits: &[usize], k: usize, out: &mut [f64]) {
        let (rows, cols) = self.stiffness_dims(digits.len());
        let m = self.m;
        if cols <= rows {
            for (f, &j) in digits.iter().enumerate() {
                out[f * m..(f + 1) * m].copy_from_slice(&self.b(f, j)[k * m..(k + 1) * m]);
            }
        } else {
            let (f, a) = (k / m, k % m);
            let block = self.b(f, digits[f]);
            for (r, v) in out.iter_mut().enumerate() {
                *v = block[r * m + a];
            }
        }
    }

    /// `(rows, cols)` of the candidate's matrix of this kind, for `nf` fingers.
    #[inline]
    fn dims(&self, kind: Kind, nf: usize) -> (usize, usize) {
        match kind {
            Kind::Grasp => self.grasp_dims(nf),
            Kind::Stiffness => self.stiffness_dims(nf),
        }
    }

    /// Line `k` of the larger dimension of the candidate's matrix of this kind.
    #[inline]
    fn line(&self, kind: Kind, digits: &[usize], k: usize, out: &mut [f64]) {
        match kind {
            Kind::Grasp => self.grasp_line(digits, k, out),
            Kind::Stiffness => self.stiffness_line(digits, k, out),
        }
    }

    /// [`decide`] for the candidate's matrix of this kind, with the kernels' rank cut-off
    /// factor for it.
    #[inline]
    pub(crate) fn decide(
        &self,
        kind: Kind,
        digits: &[usize],
        need: Option<Inside>,
    ) -> Option<(Decision, f64)> {
        let (rows, cols) = self.dims(kind, digits.len());
        let d = decide(
            kind,
            rows,
            cols,
            |k, out| self.line(kind, digits, k, out),
            need,
        )?;
        Some((d, cut_off(rows, cols)))
    }

    /// Certified brackets of the extreme singular values of the candidate's matrix of this
    /// kind, with the rank cut-off factor.
    #[inline]
    pub(crate) fn brackets(&self, kind: Kind, digits: &[usize]) -> Option<(SingularBrackets, f64)> {
        match self.decide(kind, digits, None)? {
            (Decision::Brackets(b), cut) => Some((b, cut)),
            (Decision::Certain, _) => None, // not reached: nothing was asked
        }
    }
}
