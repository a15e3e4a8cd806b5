//! Relative (Ostrowski) bounds on the singular values of `G` and `B` over a cell
//! ([`factors`]), where the per-finger blocks are row blocks of the Gram matrix's factor
//! ([`applies`]). Why relative bounds, why none for column blocks, and the rounding
//! allowance: docs/performance.md, section 4.

use crate::certify::spectrum::Mapping;
use crate::kernel::blocks::Blocks;

/// Largest `q` (Gram dimension) handled: 15, the rows of the spatial `B`.
const MAX_Q: usize = 15;

/// `n eps`: twice the textbook `gamma_n = n u / (1 - n u)` for the sizes here.
#[inline]
fn gamma(n: usize) -> f64 {
    n as f64 * f64::EPSILON
}

/// The largest relative allowance for rounding before the bound is refused.
const MAX_ALLOWANCE: f64 = 1e-3;

/// Lower Cholesky factor of the `q x q` matrix `m` (row-major, full), or `None` when a pivot
/// is not positive.
fn cholesky(m: &[f64], q: usize) -> Option<[f64; MAX_Q * MAX_Q]> {
    let mut c = [0.0; MAX_Q * MAX_Q];
    for j in 0..q {
        let mut s = m[j * q + j];
        for k in 0..j {
            s -= c[j * MAX_Q + k] * c[j * MAX_Q + k];
        }
        if s.is_nan() || s <= 0.0 || s == f64::INFINITY {
            return None;
        }
        let d = s.sqrt();
        c[j * MAX_Q + j] = d;
        for i in j + 1..q {
            let mut t = m[i * q + j];
            for k in 0..j {
                t -= c[i * MAX_Q + k] * c[j * MAX_Q + k];
            }
            c[i * MAX_Q + j] = t / d;
        }
    }
    Some(c)
}

/// Solves `C w_a = v_a` in place for the first `m` columns `w[a]` (forward substitution,
/// `C` lower triangular, `inv` the reciprocals of its diagonal), the columns side by side:
/// their dependent chains overlap. Multiplying by a rounded reciprocal adds one rounding
/// per step: the backward error is `gamma_{q+1} |C|`.
#[inline]
fn forward(
    c: &[f64; MAX_Q * MAX_Q],
    inv: &[f64; MAX_Q],
    q: usize,
    w: &mut [[f64; MAX_Q]; MAX_Q],
    m: usize,
) {
    for i in 0..q {
        let row = &c[i * MAX_Q..][..i];
        for col in w[..m].iter_mut() {
            let (done, rest) = col.split_at_mut(i);
            let t: f64 = row.iter().zip(&*done).map(|(c, v)| c * v).sum();
            rest[0] = (rest[0] - t) * inv[i];
        }
    }
}

/// Whether [`factors`] can bound the matrix of this kind for `nf` fingers (row blocks).
pub(crate) fn applies(blocks: &Blocks, kind: Mapping, nf: usize) -> bool {
    let q0 = blocks.q0(kind);
    blocks.m * nf >= q0 && q0 <= MAX_Q
}

/// Factors `(a, b)` such that every candidate of the cell (finger `f`'s samples
/// `lo[f]..hi[f]`, middle sample `mid[f]`) has `sigma_i` in `[a, b] sigma_i(mid)` for every
/// `i`, the singular values being the `min(rows, cols)` of the matrix of this kind.
/// `sigma_min_lo` is a certified lower bound of the middle candidate's smallest singular
/// value. `None` when no bound applies (rank deficiency at the middle, rounding too large).
pub(crate) fn factors(
    blocks: &Blocks,
    kind: Mapping,
    lo: &[usize],
    hi: &[usize],
    mid: &[usize],
    sigma_min_lo: f64,
) -> Option<(f64, f64)> {
    let nf = mid.len();
    let lambda_lo = sigma_min_lo * sigma_min_lo * (1.0 - 4.0 * f64::EPSILON);
    if lambda_lo.is_nan() || lambda_lo <= 0.0 || blocks.m > MAX_Q || nf == 0 {
        return None;
    }
    // Column blocks (see the module docs): no bound, Weyl's alone applies.
    if !applies(blocks, kind, nf) {
        return None;
    }
    row_blocks(blocks, kind, lo, hi, mid, lambda_lo)
}

/// The rounding terms `(xi, tau)`: the relative backward error of the Gram matrix and its
/// factor, and of the triangular solves (see the module docs); `None` when they are too
/// large for a useful bound.
fn rounding(trace: f64, lambda_lo: f64, p: usize, q: usize) -> Option<(f64, f64)> {
    let kappa = trace / lambda_lo;
    let xi = (gamma(p) + gamma(q + 1)) * kappa * (1.0 + gamma(p));
    // (NaN compares false: refused too.)
    if xi.is_nan() || xi >= MAX_ALLOWANCE {
        return None;
    }
    let xi = xi / (1.0 - xi);
    let tau = gamma(q + 1) * (kappa * (1.0 + xi) / (1.0 - xi)).sqrt();
    if 2.0 * gamma(q + 1) * kappa >= MAX_ALLOWANCE {
        return None;
    }
    Some((xi, tau))
}

fn row_blocks(
    blocks: &Blocks,
    kind: Mapping,
    lo: &[usize],
    hi: &[usize],
    mid: &[usize],
    lambda_lo: f64,
) -> Option<(f64, f64)> {
    let (m, q) = (blocks.m, blocks.q0(kind));
    let nf = mid.len();
    // M = sum_f X_f^T X_f at the middle candidate, from the Gram tables; its computed
    // diagonal (sums of squares) is within gamma_p of the exact trace.
    let mut gram = [0.0; MAX_Q * MAX_Q];
    blocks.gram(kind, mid, &mut gram, q);
    let p = m * nf;
    let trace = (0..q).map(|i| gram[i * q + i]).sum::<f64>() * (1.0 + gamma(p));
    let (xi, tau) = rounding(trace, lambda_lo, p, q)?;
    let chol = cholesky(&gram, q)?;
    let inv: [f64; MAX_Q] = std::array::from_fn(|i| {
        if i < q {
            1.0 / chol[i * MAX_Q + i]
        } else {
            0.0
        }
    });
    // W = C^-1 X_f^T, column a = C^-1 (row a of N_f).
    let solve = |f: usize, j: usize, w: &mut [[f64; MAX_Q]; MAX_Q]| {
        for (a, col) in w.iter_mut().enumerate().take(m) {
            blocks.n_row(kind, f, j, a, col);
        }
        forward(&chol, &inv, q, w, m);
        w[..m]
            .iter()
            .map(|col| col[..q].iter().map(|v| v * v).sum::<f64>())
            .sum::<f64>()
    };
    let err = 4.0 * (3.0 * tau + gamma(2 * m + 4));
    let mut eta = 0.0;
    let mut wm = [[0.0; MAX_Q]; MAX_Q];
    let mut wj = [[0.0; MAX_Q]; MAX_Q];
    for f in 0..nf {
        let nm = solve(f, mid[f], &mut wm);
        let mut worst = 0.0_f64;
        for j in lo[f]..hi[f] {
            if j == mid[f] {
                continue;
            }
            let nj = solve(f, j, &mut wj);
            // ||W_j W_j^T - W_m W_m^T||_F, entry by entry.
            let mut s2 = 0.0;
            for i in 0..q {
                for k in 0..=i {
                    let mut e = 0.0;
                    for a in 0..m {
                        e += wj[a][i] * wj[a][k] - wm[a][i] * wm[a][k];
                    }
                    s2 += if i == k { e * e } else { 2.0 * e * e };
                }
            }
            let term = s2.sqrt() * (1.0 + gamma(q * q + 2)) + err * (nj + nm);
            worst = worst.max(term);
        }
        eta += worst;
    }
    Some(eigen_factors(eta, xi, nf))
}

/// The singular-value factors from `eta`, the bound on `||C^-1 (M' - M) C^-T||` over the
/// cell, and the Gram matrix's rounding `xi`.
fn eigen_factors(eta: f64, xi: f64, nf: usize) -> (f64, f64) {
    let eta = (eta + xi) * (1.0 + gamma(nf + 2));
    let a = ((1.0 - xi) * (1.0 - eta)).max(0.0) * (1.0 - 4.0 * f64::EPSILON);
    let b = (1.0 + xi) * (1.0 + eta) * (1.0 + 4.0 * f64::EPSILON);
    (
        a.sqrt() * (1.0 - 2.0 * f64::EPSILON),
        b.sqrt() * (1.0 + 2.0 * f64::EPSILON),
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::kernel::sampled::Sampled;
    use crate::model::geometry::{Dim, Region, Segment};
    use crate::model::problem::{ContactModel, Problem};
    use nalgebra::DMatrix;

    /// Singular values of a candidate's matrix of this kind (the SVD reference).
    fn singular(blocks: &Blocks, kind: Mapping, digits: &[usize]) -> Vec<f64> {
        let nf = digits.len();
        let (m, t, rows) = (blocks.m, blocks.t, blocks.rows);
        let a = match kind {
            Mapping::Grasp => DMatrix::from_fn(m * nf, t, |r, c| {
                blocks.g(r / m, digits[r / m])[(r % m) * t + c]
            }),
            Mapping::Stiffness => DMatrix::from_fn(rows, m * nf, |r, c| {
                blocks.b(c / m, digits[c / m])[r * m + c % m]
            }),
        };
        let mut s: Vec<f64> = a.singular_values().iter().copied().collect();
        s.sort_by(f64::total_cmp);
        s
    }

    fn problem(dim: Dim, contact: ContactModel, nf: usize, seed: u64) -> Problem {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let z = if dim == Dim::Spatial { 1.0 } else { 0.0 };
        let regions = (0..nf)
            .map(|i| {
                if dim == Dim::Spatial && i % 2 == 1 {
                    // A curved point set whose normals turn: blocks change in every entry.
                    let (c, turn) = ([0.05 * rnd(), 0.05 * rnd(), 0.05 * rnd()], rnd());
                    let points = (0..9)
                        .map(|j| {
                            let t = j as f64 / 8.0;
                            [
                                c[0] - 0.01 * t * (1.0 - t),
                                c[1] + 0.05 * t,
                                c[2] - 0.03 * t,
                            ]
                        })
                        .collect();
                    let normals = (0..9)
                        .map(|j| {
                            let a = turn * (j as f64 / 8.0 - 0.5);
                            [-a.cos(), a.sin(), 0.0]
                        })
                        .collect();
                    return Region::Points {
                        points,
                        normals: Some(normals),
                        reference: None,
                    };
                }
                let a = [0.05 * rnd(), 0.05 * rnd(), 0.05 * rnd() * z];
                let b = [
                    a[0] + 0.03 * rnd(),
                    a[1] + 0.03 * rnd(),
                    a[2] + 0.03 * rnd() * z,
                ];
                let n = [rnd(), rnd(), rnd() * z];
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                let n = [n[0] / len, n[1] / len, n[2] / len];
                Region::Segment(Segment::new(a, b).with_normal(n))
            })
            .collect();
        Problem::new(dim, regions, vec![9; nf])
            .unwrap()
            .with_contact(contact)
            .unwrap()
    }

    /// Every candidate's singular values lie within the factors of its cell's middle
    /// candidate's, for cells of several sizes, planar and spatial, both block layouts.
    #[test]
    fn factors_hold_every_candidate() {
        let cases = [
            (Dim::Planar, ContactModel::PointFriction, 3),
            (Dim::Planar, ContactModel::PointFriction, 4),
            (Dim::Planar, ContactModel::PointFriction, 2),
            (Dim::Spatial, ContactModel::PointFriction, 3),
            (Dim::Spatial, ContactModel::PointFriction, 4),
            (Dim::Spatial, ContactModel::PointFriction, 5),
            (Dim::Spatial, ContactModel::SoftFinger, 3),
            (Dim::Spatial, ContactModel::Frictionless, 4),
            (Dim::Spatial, ContactModel::SoftFinger, 4),
            (Dim::Spatial, ContactModel::Frictionless, 6),
        ];
        let mut useful = 0;
        for (case, &(dim, contact, nf)) in cases.iter().cycle().take(3 * cases.len()).enumerate() {
            let p = problem(dim, contact, nf, case as u64 + 1);
            let s = Sampled::new(&p).unwrap();
            let blocks = s.blocks().clone();
            for kind in [Mapping::Grasp, Mapping::Stiffness] {
                for (half, at) in [(1usize, 4usize), (2, 4), (4, 4), (1, 1), (2, 6), (1, 7)] {
                    let mid: Vec<usize> = (0..nf).map(|f| (at + 3 * f) % 9).collect();
                    let lo: Vec<usize> = mid.iter().map(|&c| c - half.min(c)).collect();
                    let hi: Vec<usize> = mid.iter().map(|&c| (c + half + 1).min(9)).collect();
                    let volume: usize = lo.iter().zip(&hi).map(|(a, z)| z - a).product();
                    if volume > 20_000 {
                        continue;
                    }
                    let sm = singular(&blocks, kind, &mid);
                    let smax = sm[sm.len() - 1];
                    let slack = 1e-13 * smax;
                    let Some((a, b)) = factors(&blocks, kind, &lo, &hi, &mid, sm[0] - slack) else {
                        continue;
                    };
                    assert!(a <= 1.0 && b >= 1.0);
                    if a > 0.0 {
                        useful += 1;
                    }
                    crate::kernel::sampled::each_digits(&lo, &hi, |d| {
                        let sv = singular(&blocks, kind, d);
                        for (i, (&v, &w)) in sv.iter().zip(&sm).enumerate() {
                            assert!(
                                a * (w - slack) <= v + slack && v <= b * (w + slack) + slack,
                                "{dim:?} {contact:?} {nf}f {kind:?} half {half}: sigma_{i} {v} not in [{}, {}] at {d:?}",
                                a * w,
                                b * w
                            );
                        }
                    });
                }
            }
        }
        assert!(useful > 20, "only {useful} useful bounds");
    }
}
