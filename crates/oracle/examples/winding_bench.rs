//! Winding-number throughput: exact sum against the fast hierarchy on a soup of
//! about 100k triangles (two overlapping UV spheres, one with a hole), at
//! query points near the soup and far from it. Prints ONE JSON line.
//!
//! ```text
//! cargo run --release -p oracle --example winding_bench [-- --beta 2]
//! ```

use std::f64::consts::PI;
use std::time::Instant;

use glam::DVec3;
use oracle::winding::{FastWinding, WindingParams};

fn uv_sphere(c: DVec3, r: f64, nu: u32, nv: u32, p: &mut Vec<DVec3>, t: &mut Vec<[u32; 3]>) {
    let base = p.len() as u32;
    p.push(c + DVec3::Z * r);
    p.push(c - DVec3::Z * r);
    for i in 1..nv {
        let th = PI * i as f64 / nv as f64;
        for j in 0..nu {
            let ph = 2.0 * PI * j as f64 / nu as f64;
            p.push(c + r * DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    let ring = |i: u32, j: u32| base + 2 + (i - 1) * nu + (j % nu);
    for j in 0..nu {
        t.push([base, ring(1, j), ring(1, j + 1)]);
        t.push([base + 1, ring(nv - 1, j + 1), ring(nv - 1, j)]);
    }
    for i in 1..nv - 1 {
        for j in 0..nu {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let beta = args
        .iter()
        .position(|a| a == "--beta")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(2.0);
    let (mut p, mut t) = (Vec::new(), Vec::new());
    uv_sphere(DVec3::ZERO, 1.0, 290, 145, &mut p, &mut t);
    t.retain(|f| f.iter().all(|&i| p[i as usize].z < 0.8)); // a hole at the top
    uv_sphere(DVec3::new(0.8, 0.1, 0.0), 0.7, 160, 80, &mut p, &mut t);

    let start = Instant::now();
    let fast = FastWinding::new(&p, &t, WindingParams::default().with_beta(beta));
    let build_s = start.elapsed().as_secs_f64();

    // Deterministic queries: half within 0.1 of the unit sphere, half in a box of side 6.
    let mut rng = del3d::rng::SplitMix64::new(7);
    let mut next = || rng.next_f64();
    let mut queries = Vec::new();
    for k in 0..20_000 {
        let d = DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        queries.push(if k % 2 == 0 {
            d.normalize_or(DVec3::X) * (0.9 + 0.2 * next())
        } else {
            6.0 * d
        });
    }
    let start = Instant::now();
    let fast_values: Vec<f64> = queries.iter().map(|&q| fast.winding_number(q)).collect();
    let fast_s = start.elapsed().as_secs_f64();

    let exact_n = 200;
    let start = Instant::now();
    let mut worst: f64 = 0.0;
    for (q, w) in queries.iter().zip(&fast_values).take(exact_n) {
        worst = worst.max((fast.exact(*q) - w).abs());
    }
    let exact_s = start.elapsed().as_secs_f64();

    println!(
        "{}",
        serde_json::json!({
            "triangles": t.len(), "beta": beta, "build_seconds": build_s,
            "fast_queries_per_second": queries.len() as f64 / fast_s,
            "exact_queries_per_second": exact_n as f64 / exact_s,
            "speedup": (queries.len() as f64 / fast_s) / (exact_n as f64 / exact_s),
            "max_abs_error_vs_exact": worst, "compared": exact_n,
        })
    );
}
