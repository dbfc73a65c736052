//! Weighted (regular) triangulations: insertion with hidden points, removal with revealing,
//! power centers, degenerate inputs, and agreement with brute force and with rebuilds.

use std::collections::HashSet;

use del3d::predicates::{orient3d, power_test};
use del3d::rng::SplitMix64;
use del3d::{Changes, Del3dError, Dual, Facet, InsertOutcome, TetId, Triangulation, VertexId};
use glam::DVec3;
use proptest::prelude::*;

// Shared with the other test binaries; this one uses only part of it.
#[allow(dead_code)]
mod common;
use common::tet_set;

fn cfg() -> ProptestConfig {
    common::proptest_config(100)
}

fn key(p: DVec3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

/// Places of the hidden vertices, sorted (independent of ids).
fn hidden_keys(dt: &Triangulation) -> Vec<[u64; 3]> {
    let mut v: Vec<_> = dt.hidden_vertices().map(|h| key(dt.point(h))).collect();
    v.sort_unstable();
    v
}

fn alive(dt: &Triangulation, n: usize) -> Vec<VertexId> {
    (0..n as u32)
        .map(VertexId)
        .filter(|&v| dt.is_vertex_alive(v))
        .collect()
}

/// Inserts weighted points in the given order, checking every change report against a
/// mirror of the live tets and hidden vertices that only the reports update.
struct Tracked {
    dt: Triangulation,
    tets: HashSet<TetId>,
    hidden: HashSet<VertexId>,
    ch: Changes,
}

impl Tracked {
    fn new() -> Self {
        Tracked {
            dt: Triangulation::new(),
            tets: HashSet::new(),
            hidden: HashSet::new(),
            ch: Changes::default(),
        }
    }

    fn apply(&mut self) {
        for t in &self.ch.removed {
            self.tets.remove(t);
        }
        for &t in &self.ch.created {
            assert!(self.dt.is_tet_alive(t));
            assert!(self.tets.insert(t), "created twice: {t:?}");
        }
        for &h in &self.ch.hidden {
            assert!(self.dt.is_vertex_hidden(h));
            assert!(self.hidden.insert(h));
        }
        for h in &self.ch.revealed {
            assert!(!self.dt.is_vertex_hidden(*h));
            assert!(self.hidden.remove(h), "revealed but not hidden: {h:?}");
        }
    }

    fn insert(&mut self, p: DVec3, w: f64) -> InsertOutcome {
        let out = self.dt.insert_weighted(p, w, None, &mut self.ch).unwrap();
        self.apply();
        if let InsertOutcome::Hidden(h) = out {
            assert!(self.ch.created.is_empty() && self.ch.removed.is_empty());
            self.hidden.insert(h);
        }
        out
    }

    fn remove(&mut self, v: VertexId) {
        let was_hidden = self.dt.is_vertex_hidden(v);
        self.dt.remove(v, &mut self.ch).unwrap();
        self.apply();
        if was_hidden {
            assert!(self.hidden.remove(&v));
        }
    }

    fn check(&self) {
        self.dt.validate().unwrap();
        if self.dt.dimension() == 3 {
            let live: HashSet<TetId> = self.dt.tets().collect();
            assert_eq!(live, self.tets, "change reports do not add up");
        }
        let hidden: HashSet<VertexId> = self.dt.hidden_vertices().collect();
        assert_eq!(hidden, self.hidden);
    }
}

/// Global regularity by brute force: no alive point (hidden ones included) conflicts with any
/// finite tet (exact, unperturbed: zero is allowed), and hidden points are inside the hull.
fn assert_regular_brute_force(dt: &Triangulation, n: usize) {
    let pts = alive(dt, n);
    for t in dt.tets() {
        let tv = dt.tet_vertices(t);
        if dt.is_infinite_tet(t) {
            let i = tv.iter().position(|v| v.is_infinite()).unwrap();
            let f = dt
                .facet_vertices(Facet {
                    tet: t,
                    lf: i as u8,
                })
                .map(|v| dt.point(v));
            for h in dt.hidden_vertices() {
                // The facet is listed with the infinite vertex on its positive side.
                assert!(orient3d(f[0], f[1], f[2], dt.point(h)) <= 0.0);
            }
            continue;
        }
        let p = tv.map(|v| dt.point(v));
        let w = tv.map(|v| dt.weight(v));
        for &u in &pts {
            if !tv.contains(&u) {
                assert!(
                    power_test(p, w, dt.point(u), dt.weight(u)) <= 0.0,
                    "{u:?} conflicts with {t:?}"
                );
            }
        }
    }
}

fn random_weighted(n: usize, seed: u64, heavy: f64) -> Vec<(DVec3, f64)> {
    let mut r = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let p = DVec3::new(r.next_f64(), r.next_f64(), r.next_f64()) * 2.0 - 1.0;
            // Mostly small balls, some big ones that hide their neighbours, some negative.
            let k = r.below(10);
            let w = if (k as f64) < 10.0 * heavy {
                0.02 + 0.1 * r.next_f64()
            } else if k == 9 {
                -0.01 * r.next_f64()
            } else {
                0.003 * r.next_f64()
            };
            (p, w)
        })
        .collect()
}

fn build(pts: &[(DVec3, f64)]) -> Tracked {
    let mut t = Tracked::new();
    for &(p, w) in pts {
        t.insert(p, w);
    }
    t
}

#[test]
fn random_weighted_points_are_regular_and_hide_points() {
    let pts = random_weighted(400, 1, 0.2);
    let t = build(&pts);
    t.check();
    assert_regular_brute_force(&t.dt, pts.len());
    assert!(
        t.dt.num_hidden_vertices() > 10,
        "{}",
        t.dt.num_hidden_vertices()
    );
    assert_eq!(t.dt.num_vertices() + t.dt.num_hidden_vertices(), pts.len());
    // Power centers have equal power to their four vertices; circumcenter() is the same.
    for tet in t.dt.tets().filter(|&x| !t.dt.is_infinite_tet(x)) {
        let c = t.dt.power_center(tet);
        assert_eq!(c, t.dt.circumcenter(tet));
        let pw =
            t.dt.tet_vertices(tet)
                .map(|v| (c - t.dt.point(v)).length_squared() - t.dt.weight(v));
        for k in 1..4 {
            assert!((pw[k] - pw[0]).abs() < 1e-6 * (1.0 + pw[0].abs() + c.length_squared()));
        }
    }
}

#[test]
fn hidden_points_duplicates_and_reveal() {
    let mut t = Tracked::new();
    let corners = [
        (0.0, 0.0, 0.0),
        (4.0, 0.0, 0.0),
        (0.0, 4.0, 0.0),
        (0.0, 0.0, 4.0),
        (4.0, 4.0, 4.0),
    ];
    for c in corners {
        t.insert(DVec3::new(c.0, c.1, c.2), 0.0);
    }
    assert!(!t.dt.is_weighted());
    let small = DVec3::new(1.0, 1.0, 1.1);
    let InsertOutcome::Inserted(s) = t.insert(small, 0.0) else {
        panic!()
    };
    // A big ball next to it hides it.
    let InsertOutcome::Inserted(big) = t.insert(DVec3::new(1.2, 1.0, 1.0), 3.0) else {
        panic!()
    };
    assert!(t.dt.is_weighted());
    assert_eq!(t.ch.hidden, vec![s]);
    assert!(t.dt.is_vertex_hidden(s) && t.dt.is_vertex_alive(s));
    assert_eq!(t.dt.vertex_tet(s), TetId::NONE);
    let mut star = Vec::new();
    t.dt.incident_tets(s, &mut star);
    assert!(star.is_empty());
    t.check();
    // A new small point inside the big ball is hidden at once; a point at the place of a
    // hidden (or live) vertex is a duplicate whatever its weight.
    let InsertOutcome::Hidden(h) = t.insert(DVec3::new(1.5, 1.0, 0.8), 0.01) else {
        panic!()
    };
    assert_eq!(t.dt.weight(h), 0.01);
    assert_eq!(t.insert(small, 100.0), InsertOutcome::Duplicate(s));
    assert_eq!(
        t.insert(DVec3::new(1.2, 1.0, 1.0), 0.0),
        InsertOutcome::Duplicate(big)
    );
    t.check();
    // Removing the big ball reveals both (the later one hides nothing: both small balls are
    // far enough apart).
    t.remove(big);
    t.check();
    let mut rev = t.ch.revealed.clone();
    rev.sort();
    assert_eq!(rev, vec![s, h]);
    assert_eq!(t.dt.num_hidden_vertices(), 0);
    // Removing a hidden vertex just forgets it.
    t.insert(DVec3::new(1.0, 1.1, 1.0), 5.0);
    let hidden: Vec<VertexId> = t.dt.hidden_vertices().collect();
    assert!(!hidden.is_empty());
    t.remove(hidden[0]);
    assert!(t.ch.created.is_empty() && t.ch.removed.is_empty());
    assert!(!t.dt.is_vertex_alive(hidden[0]));
    t.check();
    assert!(matches!(
        t.dt.insert_weighted(DVec3::ZERO, f64::NAN, None, &mut t.ch),
        Err(Del3dError::NonFiniteWeight { .. })
    ));
}

#[test]
fn zero_weights_are_the_unweighted_triangulation() {
    // insert_weighted(.., 0.0) on an unweighted triangulation is insert(), tet ids included.
    let mut r = SplitMix64::new(5);
    let pts: Vec<DVec3> = (0..300)
        .map(|_| {
            DVec3::new(
                r.below(5) as f64,
                r.below(5) as f64,
                r.below(5) as f64 + 0.5 * r.below(2) as f64,
            )
        })
        .collect();
    let (mut a, mut b) = (Triangulation::new(), Triangulation::new());
    let mut ch = Changes::default();
    for &p in &pts {
        let x = a.insert(p, None, &mut ch).unwrap();
        let y = b.insert_weighted(p, 0.0, None, &mut ch).unwrap();
        assert_eq!(x, y);
    }
    assert!(!b.is_weighted());
    let ta: Vec<_> = a.tets().map(|t| a.tet_vertices(t)).collect();
    let tb: Vec<_> = b.tets().map(|t| b.tet_vertices(t)).collect();
    assert_eq!(ta, tb);
    // A weighted triangulation whose weights are all zero (the only weighted vertex was
    // removed) is the same Delaunay triangulation, degenerate decisions included.
    let mut c = Triangulation::new();
    let mut d = Triangulation::new();
    let far = DVec3::new(50.0, 50.0, 50.0);
    d.insert(far, None, &mut ch).unwrap();
    let InsertOutcome::Inserted(fw) = c.insert_weighted(far, 2.0, None, &mut ch).unwrap() else {
        panic!()
    };
    for &p in &pts {
        c.insert(p, None, &mut ch).unwrap();
        d.insert(p, None, &mut ch).unwrap();
    }
    c.remove(fw, &mut ch).unwrap();
    d.remove(VertexId(0), &mut ch).unwrap();
    assert!(c.is_weighted());
    c.validate().unwrap();
    assert_eq!(c.num_hidden_vertices(), 0);
    assert_eq!(tet_set(&c), tet_set(&d));
    for t in c.tets().filter(|&t| !c.is_infinite_tet(t)).take(50) {
        let v = c.tet_vertices(t).map(|v| c.point(v));
        assert_eq!(
            c.circumcenter(t),
            del3d::predicates::circumcenter(v[0], v[1], v[2], v[3])
        );
    }
}

#[test]
fn grid_with_equal_weights_is_the_delaunay_triangulation() {
    let mut pts = Vec::new();
    for x in 0..3 {
        for y in 0..3 {
            for z in 0..3 {
                pts.push(DVec3::new(x as f64, y as f64, z as f64));
            }
        }
    }
    let mut r = SplitMix64::new(2);
    for i in (1..pts.len()).rev() {
        pts.swap(i, r.below(i + 1));
    }
    let mut t = Tracked::new();
    let mut plain = Triangulation::new();
    let mut ch = Changes::default();
    for &p in &pts {
        t.insert(p, 0.25);
        plain.insert(p, None, &mut ch).unwrap();
    }
    t.check();
    assert_eq!(t.dt.num_hidden_vertices(), 0);
    // Equal weights cancel exactly, and the perturbation is the unweighted one.
    assert_eq!(tet_set(&t.dt), tet_set(&plain));
    // Unequal weights on the grid: still valid, and removing everything one by one works.
    let mut u = Tracked::new();
    for (i, &p) in pts.iter().enumerate() {
        u.insert(p, [0.0, 0.25, 1.0][i % 3]);
    }
    u.check();
    assert_regular_brute_force(&u.dt, pts.len());
    for v in alive(&u.dt, pts.len()) {
        u.remove(v);
        u.check();
    }
    assert_eq!(u.dt.num_vertices(), 0);
}

#[test]
fn coplanar_weighted_points_then_one_off_the_plane() {
    let mut r = SplitMix64::new(8);
    let mut pts: Vec<(DVec3, f64)> = (0..60)
        .map(|_| {
            (
                DVec3::new(r.next_f64() * 4.0, r.next_f64() * 4.0, 0.0),
                r.next_f64() * 0.3,
            )
        })
        .collect();
    pts.push((DVec3::new(2.0, 2.0, 0.0), 1.5)); // hides its coplanar neighbours
    let mut t = Tracked::new();
    for &(p, w) in &pts {
        t.insert(p, w);
        assert!(t.dt.dimension() <= 2);
    }
    assert_eq!(t.dt.dimension(), 2);
    t.check();
    t.insert(DVec3::new(1.0, 3.0, 2.0), 0.1);
    assert_eq!(t.dt.dimension(), 3);
    // The hidden ones are reported by the insertion that built the first tetrahedron.
    assert!(!t.ch.hidden.is_empty());
    t.check();
    assert_regular_brute_force(&t.dt, pts.len() + 1);
    // Same points, the off-plane point first: the same triangulation.
    let mut first = vec![(DVec3::new(1.0, 3.0, 2.0), 0.1)];
    first.extend_from_slice(&pts);
    let o = build(&first);
    o.check();
    assert_eq!(tet_set(&o.dt), tet_set(&t.dt));
    assert_eq!(hidden_keys(&o.dt), hidden_keys(&t.dt));
    // Removing the off-plane point goes back to the plane; removing the heavy point then
    // reveals its neighbours when the triangulation is rebuilt.
    let top = VertexId(pts.len() as u32);
    t.remove(top);
    assert_eq!(t.dt.dimension(), 2);
    assert_eq!(t.dt.num_hidden_vertices(), 0);
    t.dt.validate().unwrap();
}

#[test]
fn weighted_duals_are_power_diagram_edges() {
    let pts = random_weighted(120, 4, 0.2);
    let t = build(&pts);
    let dt = &t.dt;
    for tet in dt.tets() {
        for lf in 0..4u8 {
            let f = Facet { tet, lf };
            match dt.facet_dual(f) {
                Dual::Segment(a, b) => {
                    assert_eq!(a, dt.power_center(tet));
                    assert_eq!(b, dt.power_center(dt.mirror_facet(f).tet));
                }
                Dual::Ray { origin, direction } => {
                    assert!(origin.is_finite() && (direction.length() - 1.0).abs() < 1e-9);
                }
            }
        }
    }
}

/// Builds the triangulation of the alive points of `dt` from scratch, inserting them in
/// increasing id order: the same relative order, hence the same perturbation.
fn rebuild(dt: &Triangulation, n: usize) -> Triangulation {
    let mut fresh = Triangulation::new();
    let mut ch = Changes::default();
    for v in alive(dt, n) {
        fresh
            .insert_weighted(dt.point(v), dt.weight(v), None, &mut ch)
            .unwrap();
    }
    fresh
}

fn remove_and_compare(pts: &[(DVec3, f64)], order: &[usize], generic: bool) {
    let mut t = build(pts);
    t.check();
    let ids = alive(&t.dt, pts.len());
    // Heavy vertices first (they hide others), then the rest in the given order.
    let mut victims: Vec<VertexId> = ids
        .iter()
        .copied()
        .filter(|&v| t.dt.weight(v) > 0.02)
        .take(8)
        .collect();
    victims.extend(order.iter().map(|&k| ids[k % ids.len()]));
    let mut gone = HashSet::new();
    for v in victims {
        if !gone.insert(v) {
            continue;
        }
        t.remove(v);
        t.check();
    }
    let fresh = rebuild(&t.dt, pts.len());
    fresh.validate().unwrap();
    assert_eq!(tet_set(&fresh), tet_set(&t.dt));
    assert_eq!(hidden_keys(&fresh), hidden_keys(&t.dt));
    if generic {
        assert_regular_brute_force(&t.dt, pts.len());
    }
}

#[test]
fn removal_matches_a_rebuild() {
    let pts = random_weighted(250, 3, 0.3);
    let order: Vec<usize> = (0..60).map(|k| k * 37 + 5).collect();
    remove_and_compare(&pts, &order, true);
}

proptest! {
    #![proptest_config(cfg())]

    #[test]
    fn regular_triangulation_is_independent_of_the_order(seed in any::<u64>(), n in 5usize..200, heavy in 0.0f64..0.5) {
        let pts = random_weighted(n, seed, heavy);
        let a = build(&pts);
        a.check();
        let mut shuffled = pts.clone();
        let mut r = SplitMix64::new(seed ^ 0x5555);
        for i in (1..shuffled.len()).rev() {
            shuffled.swap(i, r.below(i + 1));
        }
        let b = build(&shuffled);
        b.check();
        // Generic reals: the regular triangulation is unique, so ids aside it is the same.
        prop_assert_eq!(tet_set(&a.dt), tet_set(&b.dt));
        prop_assert_eq!(hidden_keys(&a.dt), hidden_keys(&b.dt));
        assert_regular_brute_force(&a.dt, n);
    }

    #[test]
    fn degenerate_lattices_with_few_weights(raw in prop::collection::vec((0i32..4, 0i32..4, 0i32..4, 0usize..4), 5..120), order in prop::collection::vec(0usize..1000, 0..40)) {
        // Duplicates, coplanar and co-power configurations everywhere: only the perturbation
        // decides, and removal must still agree exactly with a rebuild in the same id order.
        let ws = [0.0, 0.25, 1.0, 2.25];
        let pts: Vec<(DVec3, f64)> = raw.iter().map(|&(x, y, z, k)| (DVec3::new(x as f64, y as f64, z as f64), ws[k])).collect();
        let t = build(&pts);
        t.check();
        if t.dt.dimension() == 3 {
            remove_and_compare(&pts, &order, false);
        }
    }

    #[test]
    fn removal_with_hidden_points(seed in any::<u64>(), n in 10usize..150, order in prop::collection::vec(0usize..1000, 0..60)) {
        let pts = random_weighted(n, seed, 0.4);
        remove_and_compare(&pts, &order, true);
    }
}

#[test]
fn removing_a_hull_apex_with_a_flat_link_reveals_what_it_hid() {
    // Square base in z = 0, a heavy apex above hiding a small point inside the pyramid.
    let base = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)].map(|(x, y)| DVec3::new(x, y, 0.0));
    for below in [false, true] {
        let mut t = Tracked::new();
        for p in base {
            t.insert(p, 0.0);
        }
        if below {
            t.insert(DVec3::new(2.0, 2.0, -3.0), 0.0);
        }
        let InsertOutcome::Inserted(apex) = t.insert(DVec3::new(2.0, 2.0, 3.0), 20.0) else {
            panic!()
        };
        let InsertOutcome::Hidden(h) = t.insert(DVec3::new(2.1, 1.9, 1.5), 0.0) else {
            panic!()
        };
        t.check();
        // Without the point below, every tet has the apex (back to the plane, then the hidden
        // point builds the first tet again); with it, the link is glued as hull facets.
        t.remove(apex);
        t.check();
        assert_eq!(t.dt.dimension(), 3);
        assert_eq!(t.ch.revealed, vec![h]);
        assert!(!t.dt.is_vertex_hidden(h));
        assert_eq!(t.dt.num_vertices(), if below { 6 } else { 5 });
        assert_regular_brute_force(&t.dt, 8);
    }
}
