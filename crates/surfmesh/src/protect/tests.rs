use glam::DVec3;
use mesh::{detect_features, FeatureCurve, FeatureOptions, Features, TriMesh};

use super::*;

fn cube(size: f64) -> TriMesh {
    TriMesh::cuboid(DVec3::ZERO, DVec3::splat(size))
}

fn assert_valid(p: &Protection) {
    let v = p.check();
    for x in v.iter().take(3) {
        if let BallViolation::Gap { chain, link } = x {
            let c = &p.chains[*chain];
            let ids: Vec<_> = c
                .balls
                .iter()
                .map(|&b| (b, p.balls[b as usize].center, p.balls[b as usize].radius))
                .collect();
            eprintln!(
                "chain {chain} link {link}: {:?} arcs {:?}",
                &ids, c.ball_arc
            );
        }
    }
    assert!(
        v.is_empty(),
        "{} violations, first {:?}",
        v.len(),
        &v[..v.len().min(5)]
    );
}

#[test]
fn cube_balls_meet_every_condition_and_respect_the_size() {
    let features = detect_features(&cube(1.0), &FeatureOptions::default());
    for max_r in [0.5, 0.1, 0.013] {
        let p = place_balls(&features, (max_r, 1e-6), None, &[]);
        assert_valid(&p);
        assert_eq!(p.chains.len(), 12);
        assert!(p.max_radius() <= max_r * (1.0 + 1e-12));
        // Corners first, each a ball of its own.
        assert!(p.balls[..8].iter().all(|b| b.kind == BallKind::Corner));
        // Every chain runs corner to corner, with at least one ball between.
        for c in &p.chains {
            assert!(!c.closed && c.balls.len() >= 3);
            assert!(c.balls[0] < 8 && *c.balls.last().unwrap() < 8);
        }
    }
    // Finer size, more balls: consecutive centers about 2/1.1 radii apart.
    let fine = place_balls(&features, (0.013, 1e-6), None, &[]);
    let per_edge = 1.0 / (2.0 * 0.013 / 1.1);
    let n = fine.balls.len() as f64;
    assert!(
        n > 12.0 * 0.9 * per_edge && n < 12.0 * 1.3 * per_edge,
        "{n}"
    );
}

#[test]
fn a_sharp_wedge_shrinks_the_balls_toward_its_tip() {
    // Two curves leaving one corner at 10 degrees: their balls must stay apart.
    let a = 10f64.to_radians();
    let tip = DVec3::ZERO;
    let curve = |d: DVec3| FeatureCurve {
        points: vec![tip, d],
        closed: false,
    };
    let features = Features {
        curves: vec![curve(DVec3::X), curve(DVec3::new(a.cos(), a.sin(), 0.0))],
        corners: vec![tip, DVec3::X, DVec3::new(a.cos(), a.sin(), 0.0)],
    };
    let p = place_balls(&features, (0.05, 1e-9), None, &[]);
    assert_valid(&p);
    let near_tip = p.balls[p.chains[0].balls[1] as usize];
    assert!(near_tip.radius < 0.05 * 0.5, "{near_tip:?}");
}

/// One closed curve: the regular `n`-gon of `radius` around the z axis.
fn circle(n: usize, radius: f64) -> Features {
    let points = (0..n)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            DVec3::new(radius * t.cos(), radius * t.sin(), 0.0)
        })
        .collect();
    Features {
        curves: vec![FeatureCurve {
            points,
            closed: true,
        }],
        corners: vec![],
    }
}

#[test]
fn a_closed_loop_is_a_closed_chain() {
    let p = place_balls(&circle(64, 1.0), (0.1, 1e-9), None, &[]);
    assert_valid(&p);
    let chain = &p.chains[0];
    assert!(chain.closed);
    // Circumference 2π at spacing ≈ 0.1/0.6.
    let expected = std::f64::consts::TAU / (0.1 / 0.6);
    assert!(
        (chain.balls.len() as f64 - expected).abs() < 3.0,
        "{}",
        chain.balls.len()
    );
}

#[test]
fn a_violation_is_found_when_a_ball_is_shrunk_or_grown() {
    let features = detect_features(&cube(1.0), &FeatureOptions::default());
    let mut p = place_balls(&features, (0.1, 1e-6), None, &[]);
    let mid = p.chains[0].balls[2] as usize;
    p.balls[mid].radius *= 0.2;
    assert!(p
        .check()
        .iter()
        .any(|v| matches!(v, BallViolation::Gap { chain: 0, .. })));
    p.balls[mid].radius *= 20.0;
    assert!(p.check().iter().any(|v| matches!(
        v,
        BallViolation::Hides { .. } | BallViolation::Overlap { .. }
    )));
}

#[test]
fn fandisk_features_are_protected() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/meshes/fandisk.obj"
    );
    let mesh = meshio::read_mesh(std::path::Path::new(path))
        .expect("fandisk reads")
        .merge_duplicate_positions();
    let features = detect_features(&mesh, &FeatureOptions::default());
    let diag = mesh.bbox().diagonal();
    let p = place_balls(&features, (0.015 * diag, 1e-3 * diag), None, &[]);
    assert_valid(&p);
    assert_eq!(p.chains.len(), features.curves.len());
}

#[test]
fn wedges_down_to_a_few_degrees_are_protected() {
    for deg in [60.0f64, 20.0, 8.0] {
        let a = deg.to_radians();
        let tip = DVec3::ZERO;
        let far = DVec3::new(a.cos(), a.sin(), 0.0);
        let curve = |d: DVec3| FeatureCurve {
            points: vec![tip, d],
            closed: false,
        };
        let features = Features {
            curves: vec![curve(DVec3::X), curve(far)],
            corners: vec![tip, DVec3::X, far],
        };
        let p = place_balls(&features, (0.05, 1e-6), None, &[]);
        let v = p.check();
        assert!(v.is_empty(), "{deg}°: {:?}", &v[..v.len().min(4)]);
    }
}

#[test]
fn balls_on_a_bent_curve_keep_the_curve_within_the_chord_tolerance() {
    // A closed circle of radius 1 (sampled finely): without a tolerance, centers are about
    // 2/1.1 radii apart; with one, the sagitta of every chord between consecutive centers
    // stays below it.
    let points: Vec<DVec3> = (0..720)
        .map(|i| {
            let t = i as f64 * std::f64::consts::TAU / 720.0;
            DVec3::new(t.cos(), t.sin(), 0.0)
        })
        .collect();
    let features = Features {
        curves: vec![FeatureCurve {
            points: points.clone(),
            closed: true,
        }],
        corners: vec![],
    };
    let tolerance = 1e-3;
    let free = place_balls(&features, (0.2, 1e-6), None, &[]);
    let bound = place_balls(&features, (0.2, 1e-6), Some(tolerance), &[]);
    assert_valid(&free);
    assert_valid(&bound);
    let sagitta = |p: &Protection| {
        let c = &p.chains[0];
        let n = c.balls.len();
        (0..n)
            .map(|k| {
                let a = p.balls[c.balls[k] as usize].center;
                let b = p.balls[c.balls[(k + 1) % n] as usize].center;
                // The circle's farthest point from a chord is its midpoint's projection.
                1.0 - (0.5 * (a + b)).length()
            })
            .fold(0.0, f64::max)
    };
    assert!(sagitta(&free) > tolerance, "{}", sagitta(&free));
    assert!(sagitta(&bound) <= tolerance * 1.01, "{}", sagitta(&bound));
    assert!(bound.balls.len() > free.balls.len());
}

#[test]
fn curves_too_close_for_the_minimum_radius_are_dropped_and_the_rest_protected() {
    // Two parallel segments 1e-4 apart cannot get disjoint balls of radius >= 1e-3; a third
    // segment far away can. Placement leaves the close pair unprotected instead of keeping
    // broken conditions.
    let segment = |y: f64, z: f64| FeatureCurve {
        points: (0..=10)
            .map(|i| DVec3::new(i as f64 / 10.0, y, z))
            .collect(),
        closed: false,
    };
    let curves = vec![segment(0.0, 0.0), segment(1e-4, 0.0), segment(0.0, 1.0)];
    let corners = curves
        .iter()
        .flat_map(|c| [c.points[0], *c.points.last().unwrap()])
        .collect();
    let features = Features { curves, corners };
    let p = place_balls(&features, (0.05, 1e-3), None, &[]);
    assert_eq!(p.curves_dropped, 2, "{:?}", p.check());
    assert_eq!(p.unmet, 0);
    assert_eq!(p.chains.len(), 1);
    assert_valid(&p);
    // Every ball is on the far segment.
    assert!(p.balls.iter().all(|b| (b.center.z - 1.0).abs() < 1e-12));
}

#[test]
fn balls_at_missing_links_and_defects_are_halved_for_the_next_run() {
    let mesh = cube(1.0);
    let features = detect_features(&mesh, &FeatureOptions::default());
    let p = place_balls(&features, (0.2, 1e-6), None, &[]);
    // The 12 triangles of the box join corners only: every link between balls is missing.
    let caps = balls_to_shrink(&p, &mesh, 1e-6);
    assert_eq!(caps.len(), p.balls.len());
    for (c, r) in &caps {
        let ball = p.balls.iter().find(|b| b.center == *c).unwrap();
        assert_eq!(*r, 0.5 * ball.radius);
    }
    // Balls that would shrink below the minimum radius give no cap: nothing left to try.
    assert!(balls_to_shrink(&p, &mesh, 1.0).is_empty());
    // Placed again under the caps: smaller balls, more of them, every condition met.
    let again = place_balls(&features, (0.2, 1e-6), None, &caps);
    assert_valid(&again);
    assert!(again.max_radius() < 0.9 * p.max_radius());
    assert!(again.balls.len() > p.balls.len());
}

#[test]
fn how_a_straight_edge_is_tessellated_does_not_change_its_balls() {
    // The gear of a CAD export and the same gear subdivided once gave 688 and 988 balls: a
    // ball placed just outside the end corner's ball but meeting it (not its neighbour, so
    // a violation), whose fix halved the radii around it. Every edge of a box, whole or cut
    // at uneven points, must get the same protection at every size.
    let plain = detect_features(&cube(1.0), &FeatureOptions::default());
    let cut = Features {
        curves: plain
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let (a, b) = (c.points[0], *c.points.last().unwrap());
                let mut points = vec![a];
                for s in [0.5, 0.13 + 0.05 * (k % 3) as f64, 0.71] {
                    points.push(a.lerp(b, s));
                }
                points.sort_by(|p, q| p.distance(a).total_cmp(&q.distance(a)));
                points.push(b);
                FeatureCurve {
                    points,
                    closed: false,
                }
            })
            .collect(),
        corners: plain.corners.clone(),
    };
    for k in 0..40 {
        let max_r = 0.02 + 0.006 * k as f64;
        let whole = place_balls(&plain, (max_r, 1e-6), None, &[]);
        let pieces = place_balls(&cut, (max_r, 1e-6), None, &[]);
        assert_valid(&whole);
        assert_valid(&pieces);
        let (n, m) = (whole.balls.len() as f64, pieces.balls.len() as f64);
        assert!(
            (m - n).abs() <= 0.05 * n + 12.0,
            "size {max_r}: {n} balls on whole edges, {m} on cut ones"
        );
    }
}

#[test]
fn a_small_loop_starts_with_a_ball_the_size_of_its_neighbours() {
    // A hole's rim: a 48-gon of radius 0.2, with a maximum radius of 0.156 and a chord
    // tolerance of 0.007, so the balls along it are about 0.078. The start ball once got the
    // full 0.156, hid its neighbours, and the rounds of caps shrank the balls near it to 0.01.
    let p = place_balls(&circle(48, 0.2), (0.156, 0.007), Some(0.007), &[]);
    assert_valid(&p);
    let radii: Vec<f64> = p.balls.iter().map(|b| b.radius).collect();
    let smallest = radii.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(smallest > 0.05, "{radii:?}");
    assert!(p.balls.len() <= 16, "{} balls: {radii:?}", p.balls.len());
}
