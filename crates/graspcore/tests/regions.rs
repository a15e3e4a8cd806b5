//! Every region kind of the registry against its own samples: the bounding box holds them,
//! the farthest point from the origin and the half-extent are at least the samples' (and
//! reached by a dense sampling), the normals are unit vectors; and the cylinder patch's
//! centre is the centroid of its surface.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspcore::{Params, Point, Region, Value, KINDS};

fn dist(a: &Point, b: &Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn cylinder(span: f64, facing: Option<Point>) -> Region {
    let mut p = Params::new()
        .with("centre", Value::Point([0.02, -0.01, 0.04]))
        .with("axis", Value::Point([0.2, -0.5, 1.0]))
        .with("radius", Value::Number(0.03))
        .with("height", Value::Number(0.05))
        .with("span", Value::Number(span));
    if let Some(f) = facing {
        p.set("facing", Value::Point(f));
    }
    Region::from_params("cylinder_patch", &p).unwrap()
}

fn examples() -> Vec<Region> {
    let mut out = vec![
        cylinder(360.0, None),
        cylinder(90.0, Some([1.0, 1.0, 0.0])),
        cylinder(250.0, Some([-1.0, 0.0, 0.3])),
        cylinder(5.0, None),
    ];
    let seg = Params::new()
        .with("start", Value::Point([0.1, 0.0, 0.0]))
        .with("end", Value::Point([0.0, 0.1, 0.05]));
    out.push(Region::from_params("segment", &seg).unwrap());
    let disc = Params::new()
        .with("shape", Value::Choice("disc".into()))
        .with("centre", Value::Point([0.03, 0.02, 0.01]))
        .with("u", Value::Point([0.0, 0.02, 0.0]))
        .with("v", Value::Point([0.0, 0.0, 0.01]));
    out.push(Region::from_params("patch", &disc).unwrap());
    out
}

#[test]
fn every_kind_is_in_the_registry_with_documented_parameters() {
    let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
    assert_eq!(
        names,
        ["segment", "polyline", "patch", "points", "cylinder_patch"]
    );
    for k in KINDS {
        assert!(!k.doc.is_empty() && !k.params.is_empty(), "{}", k.name);
        for p in k.params {
            assert!(!p.doc.is_empty(), "{}.{}", k.name, p.name);
        }
    }
}

#[test]
fn boxes_farthest_points_and_half_extents_hold_the_samples() {
    for (i, r) in examples().iter().enumerate() {
        let dense = r.sample(120).unwrap();
        let (lo, hi) = r.bounding_box();
        let c = r.centre();
        let (mut far, mut ext) = (0.0f64, 0.0f64);
        for p in &dense {
            for k in 0..3 {
                assert!(
                    lo[k] - 1e-15 <= p[k] && p[k] <= hi[k] + 1e-15,
                    "region {i}: box"
                );
            }
            far = far.max(dist(p, &[0.0; 3]));
            ext = ext.max(dist(p, &c));
        }
        assert!(r.farthest() >= far - 1e-15, "region {i}: farthest");
        assert!(
            r.farthest() - far < 1e-6,
            "region {i}: farthest {} vs {far}",
            r.farthest()
        );
        assert!(r.half_extent() >= ext - 1e-15, "region {i}: half-extent");
        assert!(r.half_extent() - ext < 1e-6, "region {i}: half-extent");
        if let Some(ns) = r.normals(7, false).unwrap() {
            for v in ns {
                assert!(
                    (dist(&v, &[0.0; 3]) - 1.0).abs() < 1e-14,
                    "region {i}: normal"
                );
            }
        }
    }
}

#[test]
fn a_cylinder_patchs_centre_is_the_centroid_of_its_surface() {
    for r in &examples()[..4] {
        // Rings of evenly spaced points: their mean tends to the surface's centroid.
        let p = r.sample(400).unwrap();
        let mut m = [0.0; 3];
        for q in &p {
            for k in 0..3 {
                m[k] += q[k] / p.len() as f64;
            }
        }
        assert!(dist(&m, &r.centre()) < 2e-4, "{m:?} vs {:?}", r.centre());
    }
}
