//! Linearized friction cones and contact wrenches.
//!
//! A contact at `p` with inward unit normal `n` and friction coefficient `mu` pushes with
//! the cone-edge forces `f_j = n + mu (cos(phi_j) t1 + sin(phi_j) t2)`, `phi_j = 2 pi j / k`
//! (spatial, `k` cone edges), with `t1 = normalize(n x e)` for `e` the coordinate axis least
//! aligned with `n` (the first such axis on ties) and `t2 = n x t1`; in the plane the two
//! edges are `n + mu t` and `n - mu t` with `t = (-n_y, n_x)`. Every edge has unit normal
//! component. The wrench of a force is `(f, s (p x f))` spatially and
//! `(fx, fy, s (x fy - y fx))` in the plane, `s` the torque scale (1 / metres).

pub use crate::mechanics::cones::tangents;
use crate::model::geometry::{cross, Point};

/// The `k` cone-edge forces of a spatial contact, in order of `phi_j` (a convex polygon).
pub fn spatial_edges(n: &Point, mu: f64, k: usize) -> Vec<Point> {
    let (t1, t2) = tangents(n);
    (0..k)
        .map(|j| {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
            let (s, c) = phi.sin_cos();
            let mut f = [0.0; 3];
            for a in 0..3 {
                f[a] = n[a] + mu * (c * t1[a] + s * t2[a]);
            }
            f
        })
        .collect()
}

/// The wrench `(f, s (p x f))` of force `f` at `p`.
#[inline]
pub fn spatial_wrench(p: &Point, f: &Point, s: f64) -> [f64; 6] {
    let m = cross(p, f);
    [f[0], f[1], f[2], s * m[0], s * m[1], s * m[2]]
}

/// The two cone-edge wrenches `n +- mu t` of a planar contact.
#[inline]
pub fn planar_wrenches(p: &Point, n: &Point, mu: f64, s: f64) -> [[f64; 3]; 2] {
    let t = [-n[1], n[0]];
    let w = |sign: f64| {
        let fx = n[0] + sign * mu * t[0];
        let fy = n[1] + sign * mu * t[1];
        [fx, fy, s * (p[0] * fy - p[1] * fx)]
    };
    [w(1.0), w(-1.0)]
}

/// The cone-edge wrenches of every contact, grouped by contact, each group a convex polygon
/// in cyclic order (spatial) or the two ends of a segment (planar).
pub fn spatial_groups(
    positions: &[Point],
    normals: &[Point],
    mu: f64,
    k: usize,
    s: f64,
) -> Vec<Vec<[f64; 6]>> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            spatial_edges(n, mu, k)
                .iter()
                .map(|f| spatial_wrench(p, f, s))
                .collect()
        })
        .collect()
}

/// The planar counterpart of [`spatial_groups`].
pub fn planar_groups(
    positions: &[Point],
    normals: &[Point],
    mu: f64,
    s: f64,
) -> Vec<Vec<[f64; 3]>> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| planar_wrenches(p, n, mu, s).to_vec())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangents_are_orthonormal_and_edges_have_unit_normal_part() {
        let n = [0.6, 0.0, 0.8];
        let (t1, t2) = tangents(&n);
        let d = |a: &Point, b: &Point| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        assert!(d(&t1, &n).abs() < 1e-15 && d(&t2, &n).abs() < 1e-15);
        assert!((d(&t1, &t1) - 1.0).abs() < 1e-15 && (d(&t2, &t2) - 1.0).abs() < 1e-15);
        // e = y (least aligned): t1 = n x y = (-0.8, 0, 0.6)
        assert!((t1[0] + 0.8).abs() < 1e-15 && (t1[2] - 0.6).abs() < 1e-15);
        for f in spatial_edges(&n, 0.5, 8) {
            assert!((d(&f, &n) - 1.0).abs() < 1e-15);
        }
    }
}
