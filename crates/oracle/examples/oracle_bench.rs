//! Oracle throughput: segment-crossing queries/s and lfs queries/s on the implicit
//! `torus` and on `rocker-arm.obj` (a MeshSurface), single- and multi-threaded.
//! Prints ONE JSON line.
//!
//! ```text
//! cargo run -p oracle --profile fast --example oracle_bench [-- path/to/rocker-arm.obj]
//! ```
//!
//! Segments imitate Voronoi edges of a mesh being refined: centred near the surface
//! (a surface sample moved by up to 2% of the box diagonal), random direction, length
//! 0.5–4% of the box diagonal. lfs queries are at surface samples.

use std::path::PathBuf;
use std::time::Instant;

use glam::DVec3;
use oracle::{FeatureSize, LfsParams, MeshSurface, PoleFeatureSize, Surface, TriMesh};
use rayon::prelude::*;

fn read_obj(path: &std::path::Path) -> TriMesh {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse().unwrap_or(0.0)).collect();
                positions.push(DVec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let idx: Vec<u32> = it
                    .filter_map(|s| s.split('/').next()?.parse::<i64>().ok())
                    .map(|i| {
                        if i < 0 {
                            (positions.len() as i64 + i) as u32
                        } else {
                            (i - 1) as u32
                        }
                    })
                    .collect();
                for k in 1..idx.len().saturating_sub(1) {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    TriMesh::new(positions, triangles)
}

/// SplitMix64, for reproducible inputs without extra dependencies.
/// The workspace's one generator, with the two draws the benchmark needs.
struct Rng(del3d::rng::SplitMix64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn dir(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                2.0 * self.f() - 1.0,
                2.0 * self.f() - 1.0,
                2.0 * self.f() - 1.0,
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

fn bench(
    name: &str,
    surface: &dyn Surface,
    lfs: &dyn FeatureSize,
    build_s: f64,
) -> serde_json::Value {
    let bb = surface.bbox();
    let diag = bb.diagonal();
    let mut rng = Rng(del3d::rng::SplitMix64::new(42));
    // Points near the surface: project random box points.
    let n_points = 2000;
    let near: Vec<DVec3> = (0..n_points)
        .map(|_| {
            let p = bb.min + (bb.max - bb.min) * DVec3::new(rng.f(), rng.f(), rng.f());
            surface.closest_point(p).0
        })
        .collect();
    let n_seg = 200_000;
    let segments: Vec<(DVec3, DVec3)> = (0..n_seg)
        .map(|i| {
            let c = near[i % n_points] + 0.02 * diag * rng.f() * rng.dir();
            let half = 0.5 * diag * (0.005 + 0.035 * rng.f()) * rng.dir();
            (c - half, c + half)
        })
        .collect();
    let queries: Vec<DVec3> = (0..n_seg).map(|i| near[i % n_points]).collect();

    // Single-threaded.
    let t = Instant::now();
    let mut out = Vec::new();
    let mut crossings = 0usize;
    for &(a, b) in &segments {
        surface.segment_crossings(a, b, &mut out);
        crossings += out.len();
    }
    let seg_1t = n_seg as f64 / t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut acc = 0.0;
    for &q in &queries {
        acc += lfs.lfs(q);
    }
    let lfs_1t = n_seg as f64 / t.elapsed().as_secs_f64();

    // Multi-threaded (rayon global pool).
    let t = Instant::now();
    let crossings_mt: usize = segments
        .par_iter()
        .map_init(Vec::new, |out, &(a, b)| {
            surface.segment_crossings(a, b, out);
            out.len()
        })
        .sum();
    let seg_mt = n_seg as f64 / t.elapsed().as_secs_f64();
    let t = Instant::now();
    let acc_mt: f64 = queries.par_iter().map(|&q| lfs.lfs(q)).sum();
    let lfs_mt = n_seg as f64 / t.elapsed().as_secs_f64();
    assert_eq!(crossings, crossings_mt);
    assert!((acc - acc_mt).abs() <= 1e-6 * acc.abs());

    serde_json::json!({
        "surface": name,
        "segments": n_seg,
        "crossings": crossings,
        "segment_qps_1t": seg_1t.round(),
        "segment_qps_mt": seg_mt.round(),
        "lfs_qps_1t": lfs_1t.round(),
        "lfs_qps_mt": lfs_mt.round(),
        "lfs_build_s": (build_s * 1000.0).round() / 1000.0,
        "mean_lfs": acc / n_seg as f64,
    })
}

fn main() {
    let rocker_path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes/rocker-arm.obj")
        });
    let params = LfsParams::default();

    let torus = oracle::implicit::builtin::torus();
    let t = Instant::now();
    let torus_lfs = PoleFeatureSize::build(&torus, &params).expect("torus lfs");
    let torus_build = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let rocker = MeshSurface::new(read_obj(&rocker_path)).expect("rocker-arm mesh");
    let rocker_surface_build = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let rocker_lfs = PoleFeatureSize::for_mesh(&rocker, &params).expect("rocker-arm lfs");
    let rocker_build = t.elapsed().as_secs_f64();

    let line = serde_json::json!({
        "bench": "oracle",
        "threads": rayon::current_num_threads(),
        "torus": bench("torus", &torus, &torus_lfs, torus_build),
        "rocker_arm": bench("rocker-arm.obj", &rocker, &rocker_lfs, rocker_build),
        "rocker_arm_mesh_surface_build_s": (rocker_surface_build * 1000.0).round() / 1000.0,
    });
    println!("{line}");
}
