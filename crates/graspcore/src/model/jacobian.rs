//! Grasp Jacobians `G` (seed eq. 3, docs/model.md section 2) and the stiffness mapping `B`
//! (seed eqs. 13-14, docs/model.md section 3), built as dense matrices.
//!
//! These are the reference forms: clear, allocation-happy, used by [`crate::model::indices`] for
//! problems the specialised kernels do not cover and by the tests as the thing the fast
//! kernels must agree with. The search never builds them per candidate on its fast path.

use crate::model::contact::ContactModel;
use crate::model::geometry::{cross, Dim, Point};
use nalgebra::DMatrix;

/// The grasp Jacobian of point contacts with friction, `(m nf) x 3` planar or
/// `(m nf) x 6` spatial, with `G_i = [[1, 0, -y], [0, 1, x]]` or `[I_3, -[p]_x]`.
pub fn grasp_matrix(positions: &[Point], dim: Dim) -> DMatrix<f64> {
    match dim {
        Dim::Planar => {
            let mut g = DMatrix::zeros(2 * positions.len(), 3);
            for (i, p) in positions.iter().enumerate() {
                let r = 2 * i;
                g[(r, 0)] = 1.0;
                g[(r, 2)] = -p[1];
                g[(r + 1, 1)] = 1.0;
                g[(r + 1, 2)] = p[0];
            }
            g
        }
        Dim::Spatial => {
            let mut g = DMatrix::zeros(3 * positions.len(), 6);
            for (i, p) in positions.iter().enumerate() {
                let r = 3 * i;
                for k in 0..3 {
                    g[(r + k, k)] = 1.0;
                }
                // -[p]_x = [[0, z, -y], [-z, 0, x], [y, -x, 0]]
                g[(r, 4)] = p[2];
                g[(r, 5)] = -p[1];
                g[(r + 1, 3)] = -p[2];
                g[(r + 1, 5)] = p[0];
                g[(r + 2, 3)] = p[1];
                g[(r + 2, 4)] = -p[0];
            }
            g
        }
    }
}

/// Number of rows of `B`: the elements of `K_o` that diagonal fingertip stiffness can make
/// non-zero (5 planar, 15 spatial).
pub fn stiffness_rows(dim: Dim) -> usize {
    match dim {
        Dim::Planar => 5,
        Dim::Spatial => 15,
    }
}

/// The stiffness mapping `B` with `K_oo = B K_ff` (docs/model.md, section 3).
///
/// Planar rows are `(Kxx, Kyy, Kpp, Kxp, Kyp)`; finger `i` contributes the columns
/// `kx_i -> (1, 0, y^2, -y, 0)` and `ky_i -> (0, 1, x^2, 0, x)`. Spatial rows are the 15
/// upper-triangle elements of the 6x6 `K_o = G^T K_f G` that are not identically zero, in
/// row-major order of the upper triangle; column `3 i + a` is the unit stiffness `k_a` of
/// finger `i`, i.e. the upper triangle of `G_i^T e_a e_a^T G_i`.
pub fn stiffness_matrix(positions: &[Point], dim: Dim) -> DMatrix<f64> {
    let nf = positions.len();
    match dim {
        Dim::Planar => {
            let mut b = DMatrix::zeros(5, 2 * nf);
            for (i, p) in positions.iter().enumerate() {
                let (x, y) = (p[0], p[1]);
                let c = 2 * i;
                b[(0, c)] = 1.0;
                b[(2, c)] = y * y;
                b[(3, c)] = -y;
                b[(1, c + 1)] = 1.0;
                b[(2, c + 1)] = x * x;
                b[(4, c + 1)] = x;
            }
            b
        }
        Dim::Spatial => {
            let pairs = spatial_stiffness_pairs();
            let mut b = DMatrix::zeros(15, 3 * nf);
            for (i, p) in positions.iter().enumerate() {
                let g = grasp_matrix(std::slice::from_ref(p), Dim::Spatial);
                for a in 0..3 {
                    for (row, &(r, c)) in pairs.iter().enumerate() {
                        b[(row, 3 * i + a)] = g[(a, r)] * g[(a, c)];
                    }
                }
            }
            b
        }
    }
}

/// The `(row, col)` pairs of the upper triangle of the spatial `K_o` kept in `B`, in order.
/// Left out are the six elements that diagonal fingertip stiffness keeps at zero:
/// `xy, xz, yz, x-rx, y-ry, z-rz`.
pub fn spatial_stiffness_pairs() -> Vec<(usize, usize)> {
    let zero = [(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)];
    let mut pairs = Vec::with_capacity(15);
    for r in 0..6 {
        for c in r..6 {
            if !zero.contains(&(r, c)) {
                pairs.push((r, c));
            }
        }
    }
    pairs
}

/// The rows of one contact's `G_i` under a contact model: 3-vectors planar, 6-vectors
/// spatial (only the first 3 or 6 entries are used). `normal` is the inward unit normal,
/// required by every model but [`ContactModel::PointFriction`].
pub fn contact_rows(
    p: &Point,
    normal: Option<&Point>,
    dim: Dim,
    model: ContactModel,
) -> Vec<[f64; 6]> {
    let point_rows = || -> Vec<[f64; 6]> {
        let g = grasp_matrix(std::slice::from_ref(p), dim);
        (0..g.nrows())
            .map(|r| {
                let mut row = [0.0; 6];
                for c in 0..g.ncols() {
                    row[c] = g[(r, c)];
                }
                row
            })
            .collect()
    };
    match (model, normal) {
        (ContactModel::PointFriction, _) => point_rows(),
        (_, None) => Vec::new(),
        (ContactModel::Frictionless, Some(n)) => match dim {
            Dim::Planar => vec![[n[0], n[1], p[0] * n[1] - p[1] * n[0], 0.0, 0.0, 0.0]],
            Dim::Spatial => {
                let m = cross(p, n);
                vec![[n[0], n[1], n[2], m[0], m[1], m[2]]]
            }
        },
        (ContactModel::SoftFinger, Some(n)) => {
            let mut rows = point_rows();
            rows.push([0.0, 0.0, 0.0, n[0], n[1], n[2]]);
            rows
        }
    }
}

fn twist_dim(dim: Dim) -> usize {
    match dim {
        Dim::Planar => 3,
        Dim::Spatial => 6,
    }
}

/// The grasp Jacobian under a contact model: the stacked [`contact_rows`] of every contact.
/// With [`ContactModel::PointFriction`] this is [`grasp_matrix`].
pub fn grasp_matrix_model(
    positions: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    model: ContactModel,
) -> DMatrix<f64> {
    if model == ContactModel::PointFriction {
        return grasp_matrix(positions, dim);
    }
    let rows = all_contact_rows(positions, normals, dim, model);
    DMatrix::from_fn(rows.len(), twist_dim(dim), |r, c| rows[r][c])
}

/// Every contact's [`contact_rows`], stacked in finger order.
fn all_contact_rows(
    positions: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    model: ContactModel,
) -> Vec<[f64; 6]> {
    positions
        .iter()
        .enumerate()
        .flat_map(|(i, p)| contact_rows(p, normals.map(|n| &n[i]), dim, model))
        .collect()
}

/// The stiffness mapping under a contact model: one column per stiffness channel (a row
/// `g` of some `G_i`), holding the upper triangle of `g g^T`, the channel's unit contribution
/// to `K_o = G^T K_f G`; the rows are the upper-triangle elements the model can make
/// non-zero. With [`ContactModel::PointFriction`] this is [`stiffness_matrix`]. Frictionless
/// contacts can reach every element (6 planar rows, 21 spatial); the soft finger's torsion
/// channel only adds rotation-block elements, so it keeps the point contact's 15 rows.
pub fn stiffness_matrix_model(
    positions: &[Point],
    normals: Option<&[Point]>,
    dim: Dim,
    model: ContactModel,
) -> DMatrix<f64> {
    if model == ContactModel::PointFriction {
        return stiffness_matrix(positions, dim);
    }
    let t = twist_dim(dim);
    let pairs: Vec<(usize, usize)> = match model {
        ContactModel::SoftFinger => spatial_stiffness_pairs(),
        _ => (0..t).flat_map(|r| (r..t).map(move |c| (r, c))).collect(),
    };
    let channels = all_contact_rows(positions, normals, dim, model);
    DMatrix::from_fn(pairs.len(), channels.len(), |row, col| {
        let (r, c) = pairs[row];
        channels[col][r] * channels[col][c]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_gram_is_additive_and_closed_form() {
        let r: f64 = 0.05;
        let pts: Vec<Point> = (0..3)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
                [r * a.cos(), r * a.sin(), 0.0]
            })
            .collect();
        let g = grasp_matrix(&pts, Dim::Planar);
        let gtg = g.transpose() * &g;
        let expect =
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, 3.0, 3.0 * r * r]));
        assert!((gtg - expect).abs().max() < 1e-15);
    }

    #[test]
    fn spatial_b_reproduces_g_t_k_g() {
        let pts: Vec<Point> = vec![[0.1, -0.2, 0.3], [-0.05, 0.07, 0.02], [0.2, 0.1, -0.1]];
        let k = [1.0, 2.0, 3.0, 0.5, 1.5, 2.5, 4.0, 0.7, 1.1];
        let g = grasp_matrix(&pts, Dim::Spatial);
        let kf = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&k));
        let ko = g.transpose() * kf * &g;
        let b = stiffness_matrix(&pts, Dim::Spatial);
        let koo = &b * nalgebra::DVector::from_row_slice(&k);
        for (row, &(r, c)) in spatial_stiffness_pairs().iter().enumerate() {
            assert!((koo[row] - ko[(r, c)]).abs() < 1e-14);
        }
        // The six left-out elements really are zero.
        for (r, c) in [(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)] {
            assert_eq!(ko[(r, c)], 0.0);
        }
    }

    #[test]
    fn planar_b_reproduces_g_t_k_g() {
        let pts: Vec<Point> = vec![[0.1, -0.2, 0.0], [-0.05, 0.07, 0.0], [0.2, 0.1, 0.0]];
        let k = [1.0, 2.0, 3.0, 0.5, 1.5, 2.5];
        let g = grasp_matrix(&pts, Dim::Planar);
        let kf = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&k));
        let ko = g.transpose() * kf * &g;
        let koo = stiffness_matrix(&pts, Dim::Planar) * nalgebra::DVector::from_row_slice(&k);
        let want = [ko[(0, 0)], ko[(1, 1)], ko[(2, 2)], ko[(0, 2)], ko[(1, 2)]];
        for (a, b) in koo.iter().zip(want) {
            assert!((a - b).abs() < 1e-14);
        }
        assert_eq!(ko[(0, 1)], 0.0);
    }
}
