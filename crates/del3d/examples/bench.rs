//! Construction benchmark. Prints one JSON line:
//! `{"n":..,"points":"cube","seconds":..,"tets":..,"bytes_per_point":..}`
//!
//! `cargo run --release -p del3d --example bench -- --n 1000000 --points cube|sphere --seed 1`
//!
//! `seconds` times only `Triangulation::from_points`; `tets` counts finite tets;
//! `bytes_per_point` is the triangulation's heap capacity (`memory_bytes`) divided by n.
//! `--threads k` uses `from_points_with_threads` (default: `from_points`, which picks the
//! number of threads itself); `cpu_seconds` is the CPU time of the main thread only.
//! `--incremental` times one `insert` per point instead (in the generated, random order);
//! `--weight W` times one `insert_weighted` per point, with weights uniform in `[0, W h²]`
//! for the mean spacing `h = n^(-1/3)` (W around 1 hides a few percent of the points), and
//! adds the number of hidden points to the line.

use del3d::{Changes, Triangulation};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn main() {
    let mut n = 1_000_000usize;
    let mut kind = "cube".to_string();
    let mut seed = 1u64;
    let mut check = false;
    let mut threads: Option<usize> = None;
    let mut incremental = false;
    let mut weight: Option<f64> = None;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let val = args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--n" => n = val.parse().expect("--n <count>"),
            "--points" => kind = val,
            "--seed" => seed = val.parse().expect("--seed <u64>"),
            "--threads" => threads = Some(val.parse().expect("--threads <count>")),
            "--check" => {
                check = true;
                i += 1;
                continue;
            }
            "--incremental" => {
                incremental = true;
                i += 1;
                continue;
            }
            "--weight" => weight = Some(val.parse().expect("--weight <factor>")),
            other => {
                eprintln!("unknown argument {other}");
                std::process::exit(2);
            }
        }
        i += 2;
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let pts: Vec<DVec3> = match kind.as_str() {
        "cube" => (0..n)
            .map(|_| DVec3::new(rng.gen(), rng.gen(), rng.gen()))
            .collect(),
        "sphere" => (0..n)
            .map(|_| loop {
                // Box–Muller Gaussians, normalised.
                let mut g = [0.0f64; 3];
                for v in &mut g {
                    let u1: f64 = rng.gen::<f64>().max(1e-300);
                    let u2: f64 = rng.gen();
                    *v = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                }
                let d = DVec3::from_array(g);
                if d.length() > 1e-12 {
                    break d.normalize();
                }
            })
            .collect(),
        other => {
            eprintln!("unknown point set {other} (cube|sphere)");
            std::process::exit(2);
        }
    };
    let c0 = thread_cpu_ns();
    let t0 = std::time::Instant::now();
    let dt = if incremental || weight.is_some() {
        incremental_build(&pts, weight, &mut rng)
    } else {
        match threads {
            None => Triangulation::from_points(&pts),
            Some(t) => Triangulation::from_points_with_threads(&pts, t),
        }
        .expect("finite points")
        .0
    };
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_seconds = (thread_cpu_ns() - c0) as f64 * 1e-9;
    let rss_mb = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|k| k.parse::<f64>().ok())
            })
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0);
    let mut valid = String::new();
    if check {
        valid = format!(",\"valid\":{}", dt.validate().is_ok());
    }
    if weight.is_some() {
        valid += &format!(",\"hidden\":{}", dt.num_hidden_vertices());
    }
    println!(
        "{{\"n\":{},\"points\":\"{}\",\"seconds\":{:.4},\"tets\":{},\"bytes_per_point\":{:.1},\"cpu_seconds\":{:.4},\"max_rss_mb\":{:.0}{}}}",
        n,
        kind,
        seconds,
        dt.num_finite_tets(),
        dt.memory_bytes() as f64 / n.max(1) as f64,
        cpu_seconds,
        rss_mb,
        valid
    );
}

/// One `insert` (or `insert_weighted`, weights from `rng`) per point, in the given order.
fn incremental_build(pts: &[DVec3], weight: Option<f64>, rng: &mut Pcg64) -> Triangulation {
    let h2 = (pts.len().max(1) as f64).powf(-2.0 / 3.0);
    let weights: Vec<f64> = pts
        .iter()
        .map(|_| weight.map_or(0.0, |w| w * h2 * rng.gen::<f64>()))
        .collect();
    let mut dt = Triangulation::new();
    let mut ch = Changes::default();
    for (&p, &w) in pts.iter().zip(&weights) {
        if weight.is_some() {
            dt.insert_weighted(p, w, None, &mut ch).expect("finite");
        } else {
            dt.insert(p, None, &mut ch).expect("finite");
        }
    }
    dt
}

/// CPU time of the calling thread in ns (Linux `/proc/thread-self/schedstat`; 0 elsewhere).
/// On a shared machine this is steadier than wall time.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(0)
}
