//! The single-factorization test of [`crate::certify::spectrum`] for a grasp matrix whose
//! Gram matrix has a force block `a I` (point contacts with friction and soft fingers,
//! spatial: each contact's force rows of `G^T` are `[I, K_f]`, so every per-sample table
//! has the identity there, exactly): the factorization and the solves of the 6 x 6
//! `A = [[a I, C], [C^T, D]]` by its 3 x 3 Schur complement (docs/performance.md,
//! section 2).

use crate::certify::spectrum::{
    cut_off, half_step_bound, ldl_columns, rounding, solve_rounding, with_warm, Mapping,
    Requirements, SingularLimits, WarmStart,
};

/// `A = [[a I, C], [C^T, D]]`, 6 x 6, each of its matrices' entries a sum of at most
/// `inner` products (the rounding bound assumes it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ForceBlockGram {
    /// The force block's diagonal (the number of contacts).
    pub(crate) a: f64,
    /// `C`: row `k` the force row `k` of `A`'s last three columns.
    pub(crate) c: [[f64; 3]; 3],
    /// `D`, the moment block (symmetric, both triangles).
    pub(crate) d: [[f64; 3]; 3],
    pub(crate) inner: usize,
}

/// The Gram matrix's dimension.
const N: usize = 6;

impl ForceBlockGram {
    fn trace(&self) -> f64 {
        let d = &self.d;
        self.a + self.a + self.a + d[0][0] + d[1][1] + d[2][2]
    }

    /// Gershgorin's bound of the largest eigenvalue: the largest absolute row sum (each
    /// summed in the order of its columns, as `Sym`'s are, its exact zeros left out).
    fn gershgorin(&self) -> f64 {
        let (c, d) = (&self.c, &self.d);
        let mut most = 0.0f64;
        for row in c {
            let mut sum = self.a.abs();
            for v in row {
                sum += v.abs();
            }
            most = most.max(sum);
        }
        for j in 0..3 {
            let mut sum = c[0][j].abs();
            sum += c[1][j].abs();
            sum += c[2][j].abs();
            for v in &d[j] {
                sum += v.abs();
            }
            most = most.max(sum);
        }
        most
    }

    /// `y = A x`, each entry summed in the order of the columns.
    fn apply(&self, x: &[f64; N]) -> [f64; N] {
        let (c, d) = (&self.c, &self.d);
        let mut y = [0.0; N];
        for k in 0..3 {
            let mut v = self.a * x[k];
            for j in 0..3 {
                v += c[k][j] * x[3 + j];
            }
            y[k] = v;
        }
        for j in 0..3 {
            let mut v = c[0][j] * x[0];
            v += c[1][j] * x[1];
            v += c[2][j] * x[2];
            for l in 0..3 {
                v += d[j][l] * x[3 + l];
            }
            y[3 + j] = v;
        }
        y
    }

    /// [`crate::certify::spectrum`]'s single-factorization test (`Sym::inside` there)
    /// on this matrix: whether its exact eigenvalues, as squared singular values, certainly
    /// satisfy `need` (the rank cut-off factor `cut`), the warm vectors renewed where the
    /// whole inverse step is taken.
    ///
    /// The `L D L^T` factors of `A - tau I` are those of `ldl_columns`, whose updates by
    /// the force block's exact zeros change nothing and are left out: the first three
    /// pivots are `a - tau`, their multipliers `C^T / (a - tau)`, and the last three the
    /// factors of the Schur complement `D - tau I - C^T C / (a - tau)`, each entry updated
    /// in the order `ldl_columns` updates it; the solves likewise. So the rounding bounds of
    /// the general test hold as they are.
    pub(crate) fn inside(&self, warm: &mut WarmStart, need: SingularLimits, cut: f64) -> bool {
        let (a, c, d) = (self.a, &self.c, &self.d);
        let trace = self.trace();
        let delta = rounding(N, self.inner, trace);
        let Some(req) = Requirements::of_test(need, trace, delta, cut, || self.gershgorin()) else {
            return false;
        };
        let tau = req.tau(delta);
        let alpha = a - tau;
        if alpha.is_nan() || alpha <= 0.0 {
            return false;
        }
        let r = 1.0 / alpha;
        // The Schur complement's lower triangle by columns (s[j][i] = S_ij, i >= j), the
        // force columns' updates in order.
        let mut s = [[0.0; 3]; 3];
        for j in 0..3 {
            for i in j..3 {
                s[j][i] = d[i][j];
            }
            s[j][j] = d[j][j] - tau;
        }
        for row in c {
            for j in 0..3 {
                let ljk = row[j] * r;
                for i in j..3 {
                    s[j][i] -= row[i] * ljk;
                }
            }
        }
        let mut inv = [0.0; 3];
        if !ldl_columns(&mut s, &mut inv) {
            return false;
        }
        // Multipliers of the force columns: l[i][k] = L_(3 + i) k.
        let l: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| c[k][i] * r));
        let solve_err = solve_rounding(N, trace);
        let diag_lo = (a.max(d[0][0]).max(d[1][1]).max(d[2][2]) - delta).max(0.0);
        // The half step from the warm bottom vector b: the forward solve y = L^-1 b.
        let mut y = [0.0; N];
        y.copy_from_slice(&warm.bottom[..N]);
        for k in 0..3 {
            let v = y[k];
            for i in 0..3 {
                y[3 + i] -= l[i][k] * v;
            }
        }
        for k in 0..3 {
            let v = y[3 + k];
            for i in k + 1..3 {
                y[3 + i] -= s[k][i] * v;
            }
        }
        let pivots = [r, r, r, inv[0], inv[1], inv[2]];
        let q: f64 = y.iter().zip(&pivots).map(|(v, p)| v * v * p).sum();
        let bb: f64 = warm.bottom[..N].iter().map(|v| v * v).sum();
        let half = half_step_bound(bb, q, N);
        if q > 0.0 && req.met(half + tau + solve_err + delta, diag_lo) {
            return true;
        }
        // The whole inverse step z = (A - tau I)^-1 b (D^-1, then the backward solve,
        // the oldest terms first), and the power step of the warm top vector.
        let mut z = y;
        for v in &mut z[..3] {
            *v *= r;
        }
        for i in 0..3 {
            z[3 + i] *= inv[i];
        }
        for i in (0..3).rev() {
            let mut v = z[3 + i];
            for k in (i + 1..3).rev() {
                v -= s[i][k] * z[3 + k];
            }
            z[3 + i] = v;
        }
        for k in 0..3 {
            let mut v = z[k];
            for i in (0..3).rev() {
                v -= l[i][k] * z[3 + i];
            }
            z[k] = v;
        }
        req.met_by_whole_step(warm, N, z, |x| self.apply(x), solve_err, delta, diag_lo)
    }
}

/// Whether [`ForceBlockGram::inside`] shows `need` for `gram` with the grasp matrix's warm
/// vectors (`false` while they are not yet for a 6 x 6 matrix).
#[inline]
pub(crate) fn certain(gram: &ForceBlockGram, need: SingularLimits) -> bool {
    with_warm(Mapping::Grasp, |warm| {
        warm.n == N && gram.inside(warm, need, cut_off(N, gram.inner))
    })
}
