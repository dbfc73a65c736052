//! Evaluation speed of compiled expressions against native closures.
//!
//! Prints one JSON line: evaluations per second of `sphere` and `tanglecube` as a native
//! closure, as the built-in `ImplicitSurface` (one `Arc<dyn Fn>` call) and as a parsed
//! expression, plus segment-crossing queries per second on the expression and built-in.
//!
//! Run: `cargo run -p oracle --profile fast --example expr_speed`

use std::hint::black_box;
use std::time::Instant;

use glam::DVec3;
use oracle::implicit::{builtin, expr::Expr, ImplicitSurface};
use oracle::Surface;

fn points(n: usize) -> Vec<DVec3> {
    // A deterministic low-discrepancy-ish sequence in [-1.2, 1.2]^3.
    (0..n)
        .map(|i| {
            let f = i as f64;
            DVec3::new(
                (f * 0.754_877_666).fract(),
                (f * 0.569_840_291).fract(),
                (f * 0.362_547_378).fract(),
            ) * 2.4
                - DVec3::splat(1.2)
        })
        .collect()
}

fn rate(pts: &[DVec3], rounds: usize, f: impl Fn(DVec3) -> f64) -> f64 {
    let start = Instant::now();
    let mut acc = 0.0;
    for _ in 0..rounds {
        for &p in pts {
            acc += f(black_box(p));
        }
    }
    black_box(acc);
    (pts.len() * rounds) as f64 / start.elapsed().as_secs_f64()
}

fn queries(s: &ImplicitSurface, pts: &[DVec3]) -> f64 {
    let mut out = Vec::new();
    let start = Instant::now();
    let mut hits = 0;
    for w in pts.windows(2) {
        s.segment_crossings(w[0], w[1], &mut out);
        hits += out.len();
    }
    black_box(hits);
    (pts.len() - 1) as f64 / start.elapsed().as_secs_f64()
}

fn main() {
    let pts = points(100_000);
    let rounds = 20;
    let sphere_native = |p: DVec3| p.x * p.x + p.y * p.y + p.z * p.z - 1.0;
    let tangle_native = |p: DVec3| {
        let (x2, y2, z2) = (p.x * p.x, p.y * p.y, p.z * p.z);
        x2 * x2 - 5.0 * x2 + y2 * y2 - 5.0 * y2 + z2 * z2 - 5.0 * z2 + 11.8
    };
    let sphere_expr = Expr::parse("x^2 + y^2 + z^2 - 1").expect("valid expression");
    let tangle_src = "x^4 - 5*x^2 + y^4 - 5*y^2 + z^4 - 5*z^2 + 11.8";
    let tangle_expr = Expr::parse(tangle_src).expect("valid expression");
    let sphere_builtin = builtin::sphere();
    let tangle_builtin = builtin::tanglecube();

    let s_native = rate(&pts, rounds, sphere_native);
    let s_builtin = rate(&pts, rounds, |p| sphere_builtin.value(p));
    let s_expr = rate(&pts, rounds, |p| sphere_expr.eval(p));
    let t_native = rate(&pts, rounds, tangle_native);
    let t_builtin = rate(&pts, rounds, |p| tangle_builtin.value(p));
    let t_expr = rate(&pts, rounds, |p| tangle_expr.eval(p));

    let seg_pts: Vec<DVec3> = points(20_001).iter().map(|p| *p * 2.0).collect();
    let tangle_surface =
        ImplicitSurface::from_expression(tangle_src, tangle_builtin.bbox()).expect("valid");
    let q_builtin = queries(&tangle_builtin, &seg_pts);
    let q_expr = queries(&tangle_surface, &seg_pts);

    // Short segments (length 0.05) centred on torus surface points: typical Voronoi edges.
    let torus = builtin::torus();
    let short: Vec<DVec3> = points(20_001)
        .iter()
        .enumerate()
        .flat_map(|(i, p)| {
            let (u, v) = (p.x * 3.0, p.y * 3.0);
            let c = DVec3::new(
                (1.0 + 0.35 * v.cos()) * u.cos(),
                (1.0 + 0.35 * v.cos()) * u.sin(),
                0.35 * v.sin(),
            );
            let d =
                DVec3::new(p.z, (i as f64 * 0.1).sin(), (i as f64 * 0.3).cos()).normalize() * 0.025;
            [c - d, c + d]
        })
        .collect();
    let mut out = Vec::new();
    let start = Instant::now();
    for pair in short.chunks(2) {
        torus.segment_crossings(pair[0], pair[1], &mut out);
        black_box(out.len());
    }
    let q_torus_short = (short.len() / 2) as f64 / start.elapsed().as_secs_f64();

    println!(
        "{{\"sphere_native_evals_per_s\":{s_native:.3e},\"sphere_builtin_evals_per_s\":{s_builtin:.3e},\
\"sphere_expr_evals_per_s\":{s_expr:.3e},\"sphere_expr_slowdown\":{:.2},\
\"tanglecube_native_evals_per_s\":{t_native:.3e},\"tanglecube_builtin_evals_per_s\":{t_builtin:.3e},\
\"tanglecube_expr_evals_per_s\":{t_expr:.3e},\"tanglecube_expr_slowdown\":{:.2},\
\"tanglecube_segment_queries_per_s_builtin\":{q_builtin:.3e},\"tanglecube_segment_queries_per_s_expr\":{q_expr:.3e},\"torus_short_segment_queries_per_s\":{q_torus_short:.3e}}}",
        s_native / s_expr,
        t_native / t_expr
    );
}
