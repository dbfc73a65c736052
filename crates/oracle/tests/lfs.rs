//! PoleFeatureSize against exact feature sizes: unit sphere (lfs 1) and torus
//! R = 1, r = 0.35 (lfs 0.35 on the surface); plus a mesh and the helper sizes.

mod common;

use glam::DVec3;
use oracle::{
    Aabb, ConstantFeatureSize, Crossing, ExactFeatureSize, FeatureSize, LfsParams, MeshSurface,
    PoleFeatureSize, Surface, TriMesh,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use common::{icosphere, random_unit};

/// A minimal analytic surface: closest point and bbox are exact; crossings are not
/// needed by the feature-size estimate and are answered by dense bisection.
struct Analytic {
    bbox: Aabb,
    f: fn(DVec3) -> f64,
    project: fn(DVec3) -> (DVec3, DVec3),
}

impl Surface for Analytic {
    fn bbox(&self) -> Aabb {
        self.bbox
    }
    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        out.clear();
        let n = 1000;
        for i in 0..n {
            let (t0, t1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
            let (f0, f1) = ((self.f)(a + t0 * (b - a)), (self.f)(a + t1 * (b - a)));
            if (f0 < 0.0) != (f1 < 0.0) {
                let t = t0 + (t1 - t0) * f0 / (f0 - f1);
                let point = a + t * (b - a);
                out.push(Crossing {
                    t,
                    point,
                    normal: (self.project)(point).1,
                    kind: oracle::CrossingKind::Transversal,
                });
            }
        }
    }
    fn ray_crossings(&self, origin: DVec3, direction: DVec3, out: &mut Vec<Crossing>) {
        let t1 = 10.0 * self.bbox.diagonal() / direction.length();
        self.segment_crossings(origin, origin + t1 * direction, out);
        for c in out.iter_mut() {
            c.t *= t1;
        }
    }
    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
        (self.project)(p)
    }
    fn is_inside(&self, p: DVec3) -> bool {
        (self.f)(p) < 0.0
    }
    fn seed_points(&self) -> Vec<DVec3> {
        vec![(self.project)(DVec3::new(2.0, 0.1, 0.05)).0]
    }
}

fn sphere() -> Analytic {
    Analytic {
        bbox: Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0)),
        f: |p| p.length() - 1.0,
        project: |p| {
            let n = p.try_normalize().unwrap_or(DVec3::X);
            (n, n)
        },
    }
}

const R: f64 = 1.0;
const RR: f64 = 0.35;

fn torus() -> Analytic {
    Analytic {
        bbox: Aabb::new(
            DVec3::new(-R - RR, -R - RR, -RR),
            DVec3::new(R + RR, R + RR, RR),
        ),
        f: |p| {
            let q = (p.x * p.x + p.y * p.y).sqrt() - R;
            (q * q + p.z * p.z).sqrt() - RR
        },
        project: |p| {
            let radial = DVec3::new(p.x, p.y, 0.0)
                .try_normalize()
                .unwrap_or(DVec3::X);
            let core = R * radial;
            let n = (p - core).try_normalize().unwrap_or(radial);
            (core + RR * n, n)
        },
    }
}

fn random_on_torus(rng: &mut Pcg64) -> DVec3 {
    // Area-uniform: the tube angle is weighted by the local circumference.
    loop {
        let u = rng.gen_range(0.0..std::f64::consts::TAU);
        let v = rng.gen_range(0.0..std::f64::consts::TAU);
        let w = rng.gen_range(0.0..1.0);
        if w <= (R + RR * v.cos()) / (R + RR) {
            let rho = R + RR * v.cos();
            return DVec3::new(rho * u.cos(), rho * u.sin(), RR * v.sin());
        }
    }
}

/// (max relative error, mean ratio estimate/exact) over the points.
fn compare(est: &dyn FeatureSize, exact: &dyn FeatureSize, pts: &[DVec3]) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    for &p in pts {
        let (e, x) = (est.lfs(p), exact.lfs(p));
        worst = worst.max((e - x).abs() / x);
        sum += e / x;
    }
    (worst, sum / pts.len() as f64)
}

#[test]
fn sphere_lfs_within_15_percent() {
    let s = sphere();
    let lfs = PoleFeatureSize::build(&s, &LfsParams::default().with_num_samples(3000)).unwrap();
    assert!(lfs.samples().len() > 2000, "{lfs:?}");
    assert!(!lfs.poles().is_empty());
    let mut rng = Pcg64::seed_from_u64(1);
    let pts: Vec<DVec3> = (0..1000).map(|_| random_unit(&mut rng)).collect();
    let exact = ExactFeatureSize::sphere(DVec3::ZERO);
    let (worst, mean) = compare(&lfs, &exact, &pts);
    eprintln!("sphere: {lfs:?} worst {worst:.4} mean ratio {mean:.4}");
    assert!(worst < 0.15, "worst relative error {worst}");
    assert!((mean - 1.0).abs() < 0.02, "mean ratio {mean}");
}

#[test]
fn torus_lfs_within_15_percent() {
    let s = torus();
    let lfs = PoleFeatureSize::build(&s, &LfsParams::default().with_num_samples(5000)).unwrap();
    let mut rng = Pcg64::seed_from_u64(2);
    let pts: Vec<DVec3> = (0..1000).map(|_| random_on_torus(&mut rng)).collect();
    let exact = ExactFeatureSize::torus(R);
    for &p in &pts {
        assert!((exact.lfs(p) - RR).abs() < 1e-9);
    }
    let (worst, mean) = compare(&lfs, &exact, &pts);
    eprintln!("torus: {lfs:?} worst {worst:.4} mean ratio {mean:.4}");
    assert!(worst < 0.15, "worst relative error {worst}");
    assert!((mean - 1.0).abs() < 0.02, "mean ratio {mean}");
}

#[test]
fn floor_cap_and_lipschitz() {
    let s = torus();
    let params = LfsParams::default()
        .with_num_samples(4000)
        .with_min_size(0.5)
        .with_max_size(0.6);
    let lfs = PoleFeatureSize::build(&s, &params).unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..200 {
        let p = random_on_torus(&mut rng);
        let v = lfs.lfs(p);
        assert!((0.5..=0.6).contains(&v), "{v}");
    }
    // λ-Lipschitz regularisation: the estimate changes by at most λ·|p − q| (up to the
    // k-nearest approximation, exact here for close points on the samples).
    let lam = 0.3;
    let lfs = PoleFeatureSize::build(
        &s,
        &LfsParams::default()
            .with_num_samples(4000)
            .with_lipschitz(lam),
    )
    .unwrap();
    // Conservative by design: never above the pole distance at the samples.
    for &p in lfs.samples().iter().step_by(13) {
        assert!(lfs.lfs(p) <= lfs.pole_distance(p) + 1e-12);
    }
    // Pairs of Delaunay-close samples (each with its nearest other sample).
    let samples = lfs.samples().to_vec();
    for (i, &a) in samples.iter().enumerate().step_by(7).take(500) {
        let b = samples
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .min_by(|x, y| (*x.1 - a).length().total_cmp(&(*y.1 - a).length()))
            .map(|(_, &b)| b)
            .unwrap();
        let (la, lb) = (lfs.lfs(a), lfs.lfs(b));
        assert!(
            (la - lb).abs() <= lam * (a - b).length() + 1e-12,
            "{la} {lb} {}",
            (a - b).length()
        );
    }
}

#[test]
fn mesh_lfs_of_an_icosphere() {
    // A finely subdivided sphere: the mesh estimate is close to 1 as well.
    let m = icosphere(5);
    let s = MeshSurface::new(m).unwrap();
    let lfs = PoleFeatureSize::for_mesh(&s, &LfsParams::default().with_num_samples(4000)).unwrap();
    let mut rng = Pcg64::seed_from_u64(4);
    let pts: Vec<DVec3> = (0..300)
        .map(|_| s.closest_point(random_unit(&mut rng)).0)
        .collect();
    let (worst, mean) = compare(&lfs, &ExactFeatureSize::sphere(DVec3::ZERO), &pts);
    eprintln!("icosphere mesh: {lfs:?} worst {worst:.4} mean {mean:.4}");
    assert!(worst < 0.2, "{worst}");
}

#[test]
fn constant_and_exact_sizes() {
    assert_eq!(
        ConstantFeatureSize(0.25).lfs(DVec3::new(3.0, 1.0, 2.0)),
        0.25
    );
    let t = ExactFeatureSize::torus(1.0);
    assert!((t.lfs(DVec3::new(1.35, 0.0, 0.0)) - 0.35).abs() < 1e-12);
    assert!((t.lfs(DVec3::new(0.0, 0.2, 5.0)) - 0.2).abs() < 1e-12);
    let s = ExactFeatureSize::sphere(DVec3::ONE);
    assert!((s.lfs(DVec3::new(1.0, 1.0, 3.0)) - 2.0).abs() < 1e-12);
}

#[test]
fn builtin_implicit_sphere_and_torus() {
    use oracle::implicit::builtin;
    let mut rng = Pcg64::seed_from_u64(5);
    let params = LfsParams::default().with_num_samples(4000);
    let sphere = builtin::sphere();
    let lfs = PoleFeatureSize::build(&sphere, &params).unwrap();
    let pts: Vec<DVec3> = (0..1000).map(|_| random_unit(&mut rng)).collect();
    let (worst, mean) = compare(&lfs, &ConstantFeatureSize(builtin::SPHERE_LFS), &pts);
    eprintln!("implicit sphere: {lfs:?} worst {worst:.4} mean {mean:.4}");
    assert!(worst < 0.15, "{worst}");

    let torus = builtin::torus();
    assert_eq!((builtin::TORUS_MAJOR, builtin::TORUS_MINOR), (R, RR));
    let lfs = PoleFeatureSize::build(&torus, &params).unwrap();
    let pts: Vec<DVec3> = (0..1000).map(|_| random_on_torus(&mut rng)).collect();
    let (worst, mean) = compare(&lfs, &ConstantFeatureSize(builtin::TORUS_LFS), &pts);
    eprintln!("implicit torus: {lfs:?} worst {worst:.4} mean {mean:.4}");
    assert!(worst < 0.15, "{worst}");
}

#[test]
fn mesh_torus_lfs() {
    // A 160 x 60 quad grid on the torus, two triangles per quad.
    let (nu, nv) = (160u32, 60u32);
    let mut positions = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let u = i as f64 / nu as f64 * std::f64::consts::TAU;
            let v = j as f64 / nv as f64 * std::f64::consts::TAU;
            let rho = R + RR * v.cos();
            positions.push(DVec3::new(rho * u.cos(), rho * u.sin(), RR * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut triangles = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let s = MeshSurface::new(TriMesh::new(positions.clone(), triangles)).unwrap();
    assert_eq!(s.report().topology.genus, Some(1));
    let lfs = PoleFeatureSize::for_mesh(&s, &LfsParams::default().with_num_samples(8000)).unwrap();
    let pts: Vec<DVec3> = positions.iter().copied().step_by(7).collect();
    let (worst, mean) = compare(&lfs, &ConstantFeatureSize(RR), &pts);
    eprintln!("mesh torus: {lfs:?} worst {worst:.4} mean {mean:.4}");
    assert!(worst < 0.15, "{worst}");
}
