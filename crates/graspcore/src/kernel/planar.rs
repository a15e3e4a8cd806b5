//! The exact fast kernel for planar point contacts with friction: force ratio, task isotropy
//! and stiffness isotropy without forming or decomposing `G` or `B`.
//!
//! Start at [`jacobian_indices`]. Degenerate configurations (all contacts on one horizontal or
//! vertical line, or `rho = 0`, always the case for two fingers) return `None`, and callers
//! fall back to the SVD reference. The closed forms and their accuracy: docs/performance.md,
//! section 5.

use crate::model::problem::MAX_FINGERS;

/// `(force_ratio, task_isotropy)` of planar point contacts, from the closed form of `G^T G`.
#[inline]
pub fn grasp_indices(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (sx, sy): (f64, f64) = (x.iter().sum(), y.iter().sum());
    let (xb, yb) = (sx / n, sy / n);
    let mut spread = 0.0;
    let mut c = 0.0;
    for (&xi, &yi) in x.iter().zip(y) {
        let (u, v) = (yi - yb, xi - xb);
        spread += u * u + v * v;
        c += xi * xi + yi * yi;
    }
    let half = 0.5 * (n - c);
    let mu_plus = 0.5 * (n + c) + (half * half + sx * sx + sy * sy).sqrt();
    let mu_minus = n * spread / mu_plus;
    crate::model::indices::force_and_task(mu_minus.sqrt(), mu_plus.sqrt())
}

/// Eigen-pairs of `T T^T` for `T = [[a, b], [0, d]]`, `a, d > 0`, with `w_k = (u_k . c)^2`:
/// returns `[(sigma_1^2, w_1), (sigma_2^2, w_2)]`.
#[inline]
fn triangle_pairs(a: f64, b: f64, d: f64, c: (f64, f64)) -> [(f64, f64); 2] {
    let tr = a * a + b * b + d * d;
    // (p - q)^2 + 4 r^2 in product form: no cancellation.
    let disc = (((a - d) * (a - d) + b * b) * ((a + d) * (a + d) + b * b)).sqrt();
    let big = 0.5 * (tr + disc);
    let small = (a * d) * (a * d) / big;
    // S = T T^T = [[p, r], [r, q]]; an eigenvector of `big` from the row of S - big I whose
    // entries do not cancel, and its perpendicular for `small`.
    let (p, q, r) = (a * a + b * b, d * d, b * d);
    let v = if p >= q {
        (0.5 * ((p - q) + disc), r)
    } else {
        (r, 0.5 * ((q - p) + disc))
    };
    // S = p I (p = q, r = 0): every vector is an eigenvector.
    let v = if v.0 == 0.0 && v.1 == 0.0 {
        (1.0, 0.0)
    } else {
        v
    };
    let inv = 1.0 / (v.0 * v.0 + v.1 * v.1);
    let along = v.0 * c.0 + v.1 * c.1;
    let across = v.0 * c.1 - v.1 * c.0;
    [(big, along * along * inv), (small, across * across * inv)]
}

/// Root of an increasing function on `[lo, hi]` by Newton's method, bisecting whenever a step
/// leaves the bracket. `f` returns `(value, derivative, scale)`; the iteration stops when
/// `|value| <= 4 eps scale` (a backward-stable answer) or the bracket is a few ulps wide.
#[inline]
fn newton_root(mut lo: f64, mut hi: f64, x0: f64, f: impl Fn(f64) -> (f64, f64, f64)) -> f64 {
    if hi <= lo {
        return lo;
    }
    let mut x = if x0 > lo && x0 < hi {
        x0
    } else {
        0.5 * (lo + hi)
    };
    for _ in 0..100 {
        let (v, dv, scale) = f(x);
        if v.abs() <= 4.0 * f64::EPSILON * scale {
            return x;
        }
        if v > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let mut next = x - v / dv;
        let newton = next > lo && next < hi;
        if !newton {
            next = 0.5 * (lo + hi);
        }
        if (newton && (next - x).abs() <= f64::EPSILON * x.abs())
            || hi - lo <= 2.0 * f64::EPSILON * hi.abs().max(lo.abs())
        {
            return next;
        }
        x = next;
    }
    x
}

/// `(sum_k w_k / e_k, sum_k w_k / e_k^2)` for positive `e_k`, as two fractions over the one
/// product `e_0 e_1 e_2 e_3`: every product and sum has positive terms, so nothing cancels,
/// and one division replaces eight.
#[inline]
fn secular_sums(e: [f64; 4], w: [f64; 4]) -> (f64, f64) {
    let (p01, p23) = (e[0] * e[1], e[2] * e[3]);
    let others = [e[1] * p23, e[0] * p23, p01 * e[3], p01 * e[2]];
    let r = 1.0 / (p01 * p23);
    let mut num = 0.0;
    let mut num2 = 0.0;
    for k in 0..4 {
        num += w[k] * others[k];
        num2 += w[k] * others[k] * others[k];
    }
    (num * r, num2 * r * r)
}

/// Residual norm squared of fitting `t^2` by `alpha + beta t` over the samples `t`, given
/// the centred values `u = t - mean t` and `su2 = sum u^2 > 0`.
#[inline]
fn quadratic_residual(t: &[f64], u: &[f64], su2: f64, s3: f64) -> f64 {
    if t.len() == 3 {
        // Orthogonal complement of span{1, t} in R^3 is (t3 - t2, t1 - t3, t2 - t1).
        let (a, b, c) = (t[0], t[1], t[2]);
        let vand = (a - b) * (b - c) * (c - a);
        let w = (c - b) * (c - b) + (a - c) * (a - c) + (b - a) * (b - a);
        return vand * vand / w;
    }
    let n = t.len() as f64;
    let m2 = su2 / n;
    let beta = s3 / su2;
    u.iter()
        .map(|&ui| {
            let r = ui * ui - m2 - beta * ui;
            r * r
        })
        .sum()
}

/// Centred moments `(mean, u = t - mean, sum u^2, sum u^3)` of one coordinate.
#[inline]
fn centred(t: &[f64], u: &mut [f64]) -> (f64, f64, f64) {
    // A multiplication by the (constant-folded) reciprocal: one ulp at most from `sum / n`.
    let inv_n = 1.0 / t.len() as f64;
    let mean = t.iter().sum::<f64>() * inv_n;
    let (mut s2, mut s3) = (0.0, 0.0);
    for (ui, &ti) in u.iter_mut().zip(t) {
        *ui = ti - mean;
        s2 += *ui * *ui;
        s3 += *ui * *ui * *ui;
    }
    (mean, s2, s3)
}

/// The secular equations of one grasp's stiffness mapping, set up and bracketed: what
/// [`stiffness_isotropy`] solves. [`Secular::bounds`] brackets the answer from the set-up
/// alone, so a search that only needs to know whether a candidate can move the running
/// minimum or maximum skips [`Secular::solve`] most of the time.
#[derive(Debug, Clone, Copy)]
pub struct Secular {
    d: [f64; 4],
    w: [f64; 4],
    live: [bool; 4],
    rho2: f64,
    /// Bracket and start of the smallest eigenvalue.
    min_lo: f64,
    min_hi: f64,
    min_x0: f64,
    free_min: f64,
    /// Largest eigenvalue: `lambda = star + t`, bracket and start of `t`.
    star: Option<usize>,
    q: f64,
    trace: f64,
    max_lo: f64,
    max_hi: f64,
    free_max: f64,
}

/// Sets up the secular equations of the planar stiffness mapping, or `None` for the
/// degenerate configurations listed in the module docs (and for more than [`MAX_FINGERS`]).
#[inline]
pub fn stiffness_secular(x: &[f64], y: &[f64]) -> Option<Secular> {
    let nf = x.len();
    if !(3..=MAX_FINGERS).contains(&nf) {
        return None;
    }
    let mut ubuf = [0.0; MAX_FINGERS];
    let mut vbuf = [0.0; MAX_FINGERS];
    let (u, v) = (&mut ubuf[..nf], &mut vbuf[..nf]);
    let (yb, su2, s3u) = centred(y, u);
    let (xb, sv2, s3v) = centred(x, v);
    if su2 <= 0.0 || sv2 <= 0.0 {
        return None;
    }
    let rho2 = quadratic_residual(y, u, su2, s3u) + quadratic_residual(x, v, sv2, s3v);
    if rho2.is_nan() || rho2 <= 0.0 {
        return None;
    }
    let rn = (nf as f64).sqrt();
    let (su, sv) = (su2.sqrt(), sv2.sqrt());
    let sum_y2: f64 = y.iter().map(|t| t * t).sum();
    let sum_x2: f64 = x.iter().map(|t| t * t).sum();
    let inv_rn = 1.0 / rn;
    let c1 = (sum_y2 * inv_rn, -(s3u + 2.0 * yb * su2) / su);
    let c2 = (sum_x2 * inv_rn, (s3v + 2.0 * xb * sv2) / sv);
    let p1 = triangle_pairs(rn, -yb * rn, su, c1);
    let p2 = triangle_pairs(rn, xb * rn, sv, c2);
    let d = [p1[0].0, p1[1].0, p2[0].0, p2[1].0];
    let w = [p1[0].1, p1[1].1, p2[0].1, p2[1].1];
    let live = w.map(|wk| wk > 0.0);

    // Smallest eigenvalue: lambda h(lambda) = rho^2, h = 1 + sum w / (d - lambda), on
    // [0, d_min). h increases, so A = rho^2 / h(0) >= root and rho^2 / h(A) <= root.
    let mut pole = f64::INFINITY;
    let mut free_min = f64::INFINITY;
    for k in 0..4 {
        if live[k] {
            pole = pole.min(d[k]);
        } else {
            free_min = free_min.min(d[k]);
        }
    }
    let gaps = |l: f64| std::array::from_fn(|k| if live[k] { d[k] - l } else { 1.0 });
    let upper = rho2 / (1.0 + secular_sums(gaps(0.0), w).0);
    let (min_lo, min_hi, min_x0) = if upper < pole {
        // Near the pole d - upper cancels and h(upper) loses digits: no lower bound there.
        let lo = if pole - upper > 1e-3 * pole {
            rho2 / (1.0 + secular_sums(gaps(upper), w).0)
        } else {
            0.0
        };
        (lo, upper, upper)
    } else {
        let hi = rho2.min(pole);
        (0.0, hi, 0.5 * hi)
    };

    // Largest eigenvalue: lambda = q + sum d w / (lambda - d) on (d_max, trace]; with
    // lambda = d* + t: t = q - d* + g(t), g decreasing. The larger eigenvalue of the 2x2
    // arrowhead [[d*, z], [z, q]] bounds the root from below (interlacing), and then
    // q - d* + g(lower) bounds it from above.
    let q = w.iter().sum::<f64>() + rho2;
    let trace = q + d.iter().sum::<f64>();
    let mut free_max = 0.0_f64;
    let mut star: Option<usize> = None;
    for k in 0..4 {
        if live[k] {
            if star.is_none_or(|s| d[k] > d[s]) {
                star = Some(k);
            }
        } else {
            free_max = free_max.max(d[k]);
        }
    }
    let (max_lo, max_hi) = match star {
        Some(ks) => {
            let ds = d[ks];
            // The larger root of t^2 - (q - d*) t - z^2 = 0, z^2 = d* w*, in the form that
            // does not cancel: via the product of the roots when q < d*.
            let z2 = d[ks] * w[ks];
            let root = ((ds - q) * (ds - q) + 4.0 * z2).sqrt();
            let lo = if q >= ds {
                0.5 * ((q - ds) + root)
            } else {
                2.0 * z2 / (root + (ds - q))
            };
            let e = std::array::from_fn(|k| if live[k] { lo + (ds - d[k]) } else { 1.0 });
            let dw = std::array::from_fn(|k| d[k] * w[k]);
            (lo, (q - ds + secular_sums(e, dw).0).min(trace - ds))
        }
        None => (0.0, 0.0),
    };
    Some(Secular {
        d,
        w,
        live,
        rho2,
        min_lo,
        min_hi,
        min_x0,
        free_min,
        star,
        q,
        trace,
        max_lo,
        max_hi,
        free_max,
    })
}

impl Secular {
    /// A bracket `[lo, hi]` of [`Secular::solve`]'s value, widened by 1e-9 relative to cover
    /// rounding.
    #[inline]
    pub fn bounds(&self) -> (f64, f64) {
        let (min_lo, min_hi) = (
            self.min_lo.min(self.free_min),
            self.min_hi.min(self.free_min),
        );
        let (max_lo, max_hi) = match self.star {
            Some(k) => (self.d[k] + self.max_lo.max(0.0), self.d[k] + self.max_hi),
            None => (self.q, self.q),
        };
        let (max_lo, max_hi) = (max_lo.max(self.free_max), max_hi.max(self.free_max));
        (
            (min_lo / max_hi).sqrt() * (1.0 - 1e-9),
            (min_hi / max_lo).sqrt() * (1.0 + 1e-9),
        )
    }

    /// `sigma_min(B) / sigma_max(B)`, solving both secular equations to full accuracy.
    #[inline]
    pub fn solve(&self) -> f64 {
        let (d, w, live, rho2) = (self.d, self.w, self.live, self.rho2);
        let phi = |l: f64| {
            let e = std::array::from_fn(|k| if live[k] { d[k] - l } else { 1.0 });
            let (s, ds) = secular_sums(e, w);
            let h = 1.0 + s;
            (l * h - rho2, h + l * ds, l * h + rho2)
        };
        // Newton from the upper bound descends monotonically on this convex function.
        let lmin = newton_root(0.0, self.min_hi, self.min_x0, phi).min(self.free_min);
        let lmax = match self.star {
            Some(ks) => {
                let (ds, q) = (d[ks], self.q);
                let dw: [f64; 4] = std::array::from_fn(|k| d[k] * w[k]);
                let f = |t: f64| {
                    let e = std::array::from_fn(|k| if live[k] { t + (ds - d[k]) } else { 1.0 });
                    let (g, dg) = secular_sums(e, dw);
                    (t + ds - q - g, 1.0 + dg, t.abs() + ds + q + g)
                };
                // Newton from the lower bound ascends monotonically on this concave one.
                ds + newton_root((q - ds).max(0.0), self.trace - ds, self.max_lo, f)
            }
            None => self.q,
        };
        (lmin / lmax.max(self.free_max)).sqrt()
    }
}

/// `sigma_min(B) / sigma_max(B)` of the planar stiffness mapping, or `None` for the
/// degenerate configurations listed in the module docs (and for more than [`MAX_FINGERS`]).
#[inline]
pub fn stiffness_isotropy(x: &[f64], y: &[f64]) -> Option<f64> {
    stiffness_secular(x, y).map(|s| s.solve())
}

/// `(force_ratio, task_isotropy, stiffness_isotropy)` of planar point contacts with friction,
/// or `None` where the stiffness kernel does not apply (see [`stiffness_isotropy`]).
#[inline]
pub fn jacobian_indices(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let si = stiffness_isotropy(x, y)?;
    let (force, task) = grasp_indices(x, y);
    Some((force, task, si))
}
