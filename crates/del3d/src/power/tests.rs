use super::*;
use crate::rng::SplitMix64;

/// Exact reference: the 4×4 determinant of the rows `[p_i − q, |p_i − q|² − (w_i − wq)]`
/// (Laplace expansion in i128), which is the 5×5 lifted determinant of the docs.
fn reference(p: [[i64; 3]; 4], w: [i64; 4], q: [i64; 3], wq: i64) -> i128 {
    let rows: Vec<[i128; 4]> = (0..4)
        .map(|i| {
            let d = [0, 1, 2].map(|k| (p[i][k] - q[k]) as i128);
            let l = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - (w[i] - wq) as i128;
            [d[0], d[1], d[2], l]
        })
        .collect();
    det4(&rows)
}

fn det3(m: [[i128; 3]; 3]) -> i128 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn det4(r: &[[i128; 4]]) -> i128 {
    let mut s = 0;
    for c in 0..4 {
        let mut m = [[0i128; 3]; 3];
        for i in 1..4 {
            let mut k = 0;
            for j in 0..4 {
                if j != c {
                    m[i - 1][k] = r[i][j];
                    k += 1;
                }
            }
        }
        let t = r[0][c] * det3(m);
        s += if c % 2 == 0 { t } else { -t };
    }
    s
}

fn v(p: [i64; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

fn sgn(x: f64) -> i32 {
    (x > 0.0) as i32 - (x < 0.0) as i32
}

fn random_case(
    r: &mut SplitMix64,
    span: i64,
    wspan: i64,
) -> ([[i64; 3]; 4], [i64; 4], [i64; 3], i64) {
    let mut c = || r.below(2 * span as usize + 1) as i64 - span;
    let p = [0; 4].map(|_| [c(), c(), c()]);
    let q = [c(), c(), c()];
    let mut wgt = || r.below(2 * wspan as usize + 1) as i64 - wspan / 2;
    let w = [wgt(), wgt(), wgt(), wgt()];
    let wq = wgt();
    (p, w, q, wq)
}

#[test]
fn power_test_matches_the_exact_reference() {
    let mut r = SplitMix64::new(7);
    let mut zeros = 0;
    let mut exact_path = 0;
    for it in 0..40000 {
        // Small spans make many exact zeros (orthogonal configurations).
        let (span, wspan) = if it % 2 == 0 { (2, 6) } else { (20, 400) };
        let (p, w, q, wq) = random_case(&mut r, span, wspan);
        let want = reference(p, w, q, wq).signum() as i32;
        zeros += (want == 0) as usize;
        let pf = p.map(v);
        let wf = w.map(|x| x as f64);
        assert_eq!(
            power_exact_sign(pf, wf, v(q), wq as f64),
            want,
            "{p:?} {w:?} {q:?} {wq}"
        );
        assert_eq!(sgn(power_test(pf, wf, v(q), wq as f64)), want);
        // Scaling by powers of two (coordinates by 2^k, weights by 2^2k) keeps the sign and
        // moves the integers off the unit grid; a translation and a common weight shift
        // (both invariants of the determinant) defeat the filter.
        for k in [-300i32, -40, 17, 200] {
            let s = 2f64.powi(k);
            let ps = pf.map(|x| x * s);
            let ws = wf.map(|x| x * s * s);
            assert_eq!(
                sgn(power_test(ps, ws, v(q) * s, wq as f64 * s * s)),
                want,
                "k={k}"
            );
        }
        let t = DVec3::new(2f64.powi(30), -(2f64.powi(29)), 3.0 * 2f64.powi(28));
        let (ps, ws) = (pf.map(|x| x + t), wf.map(|x| x + 1e12));
        let (det, eb) = power_filter(ps, ws, v(q) + t, wq as f64 + 1e12);
        exact_path += (det.abs() <= eb) as usize;
        assert_eq!(sgn(power_test(ps, ws, v(q) + t, wq as f64 + 1e12)), want);
    }
    assert!(zeros > 300, "{zeros}");
    assert!(exact_path > 300, "{exact_path}");
}

#[test]
fn filter_never_decides_wrongly_near_degenerate_inputs() {
    // Exactly orthogonal integer configurations, then rounded by a non-dyadic scale and a
    // translation: the exact determinant is tiny (often zero) and the floating-point one is
    // rounding noise, so only a correct error bound sends these to the exact evaluation.
    let mut r = SplitMix64::new(13);
    let mut checked = 0;
    while checked < 3000 {
        let (p, w, q, wq) = random_case(&mut r, 2, 6);
        if reference(p, w, q, wq) != 0 {
            continue;
        }
        let s = 0.1 + r.next_f64();
        let t = DVec3::new(r.next_f64(), r.next_f64(), r.next_f64()) * 100.0;
        let pf = p.map(|x| v(x) * s + t);
        let wf = w.map(|x| x as f64 * s * s);
        let (qf, wqf) = (v(q) * s + t, wq as f64 * s * s);
        assert_eq!(
            sgn(power_test(pf, wf, qf, wqf)),
            power_exact_sign(pf, wf, qf, wqf)
        );
        checked += 1;
    }
}

#[test]
fn zero_weights_are_the_in_sphere_test() {
    let mut r = SplitMix64::new(11);
    for _ in 0..5000 {
        let p = [0; 4].map(|_| DVec3::new(r.next_f64(), r.next_f64(), r.next_f64()));
        let q = DVec3::new(r.next_f64(), r.next_f64(), r.next_f64());
        let a = power_test(p, [0.0; 4], q, 0.0);
        assert_eq!(a.to_bits(), insphere(p[0], p[1], p[2], p[3], q).to_bits());
        // Equal nonzero weights cancel exactly: the sign (not the value) is the in-sphere one.
        let b = power_test(p, [0.25; 4], q, 0.25);
        assert_eq!(sgn(b), sgn(a));
    }
}

#[test]
fn swapping_two_vertices_flips_the_sign() {
    let mut r = SplitMix64::new(3);
    for _ in 0..3000 {
        let (p, w, q, wq) = random_case(&mut r, 3, 10);
        let (pf, wf, qf) = (p.map(v), w.map(|x| x as f64), v(q));
        let s = sgn(power_test(pf, wf, qf, wq as f64));
        for (i, j) in [(0, 1), (1, 2), (2, 3), (0, 3)] {
            let (mut pp, mut ww) = (pf, wf);
            pp.swap(i, j);
            ww.swap(i, j);
            assert_eq!(sgn(power_test(pp, ww, qf, wq as f64)), -s);
        }
    }
}

#[test]
fn perturbed_test_is_consistent_on_co_power_configurations() {
    // Equal weights on grid points: every test on the cube corners is exactly zero and the
    // perturbation must answer as the unweighted one, for every vertex order.
    let (p, idx) = crate::predicates::tests::cube_corner_tet();
    let q = DVec3::new(1.0, 1.0, 1.0);
    assert_eq!(power_test(p, [0.5; 4], q, 0.5), 0.0);
    for qi in [4u32, 2, 0] {
        let ii = idx.map(|i| if i >= qi { i + 1 } else { i });
        let want = insphere_sos(p, ii, q, qi);
        assert_eq!(power_test_sos(p, [0.5; 4], ii, q, 0.5, qi), want);
        for perm in all_perms() {
            if !crate::storage::is_even(perm) {
                continue;
            }
            // An even permutation keeps the orientation and must keep the answer.
            let (pp, jj) = (perm.map(|k| p[k]), perm.map(|k| ii[k]));
            assert_eq!(power_test_sos(pp, [0.5; 4], jj, q, 0.5, qi), want);
        }
    }
    // The newest point never conflicts in a degenerate test; an unequal weight decides alone.
    assert!(!power_test_sos(p, [0.5; 4], idx, q, 0.5, 9));
    assert!(power_test_sos(p, [0.5; 4], idx, q, 0.5 + 1e-9, 9));
    assert!(!power_test_sos(p, [0.5; 4], idx, q, 0.5 - 1e-9, 0));
}

#[test]
fn coplanar_power_test_uses_the_orthocircle() {
    let mut r = SplitMix64::new(5);
    let mut decided = 0;
    for _ in 0..4000 {
        let mut c = || r.below(21) as f64 - 10.0;
        let p = [0; 3].map(|_| DVec3::new(c(), c(), 0.0));
        if crate::predicates::collinear(p[0], p[1], p[2]) {
            continue;
        }
        let q = DVec3::new(c(), c(), 0.0);
        let w = [c() * 3.0, c() * 3.0, c() * 3.0];
        let wq = c() * 3.0;
        let o = power_center_facet(p[0], w[0], p[1], w[1], p[2], w[2]);
        let r2 = (p[0] - o).length_squared() - w[0]; // squared radius of the orthocircle
        let power = (q - o).length_squared() - r2;
        let up = coplanar_power_sos(p, w, [0, 1, 2], q, wq, 3, DVec3::new(0.3, 0.2, 4.0));
        let down = coplanar_power_sos(p, w, [0, 1, 2], q, wq, 3, DVec3::new(-7.0, 1.0, -2.0));
        assert_eq!(up, down);
        if (power - wq).abs() > 1e-6 * (1.0 + power.abs()) {
            assert_eq!(up, power < wq, "{p:?} {w:?} {q} {wq}");
            decided += 1;
        }
    }
    assert!(decided > 2000);
}

#[test]
fn power_centers_have_equal_powers() {
    let mut r = SplitMix64::new(9);
    for _ in 0..1000 {
        let p = [0; 4].map(|_| DVec3::new(r.next_f64(), r.next_f64(), r.next_f64()) * 10.0);
        let w = [0; 4].map(|_| r.next_f64() * 4.0 - 1.0);
        let o = power_center(p[0], w[0], p[1], w[1], p[2], w[2], p[3], w[3]);
        let pw = [0, 1, 2, 3].map(|i| (o - p[i]).length_squared() - w[i]);
        let scale = 1.0 + pw[0].abs() + o.length_squared();
        for i in 1..4 {
            assert!((pw[i] - pw[0]).abs() < 1e-7 * scale, "{pw:?}");
        }
        let f = power_center_facet(p[0], w[0], p[1], w[1], p[2], w[2]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        assert!((f - p[0]).dot(n).abs() < 1e-8 * n.length() * (1.0 + (f - p[0]).length()));
        let fw = [0, 1, 2].map(|i| (f - p[i]).length_squared() - w[i]);
        assert!((fw[1] - fw[0]).abs() < 1e-7 * (1.0 + fw[0].abs() + f.length_squared()));
        assert!((fw[2] - fw[0]).abs() < 1e-7 * (1.0 + fw[0].abs() + f.length_squared()));
        // The tetrahedron's power center lies on the facet's power line (normal through f).
        let off = o - f;
        assert!(off.cross(n).length() < 1e-6 * n.length() * (1.0 + off.length()));
        let e = power_center_edge(p[0], w[0], p[1], w[1]);
        let ew = [
            (e - p[0]).length_squared() - w[0],
            (e - p[1]).length_squared() - w[1],
        ];
        assert!((ew[0] - ew[1]).abs() < 1e-8 * (1.0 + ew[0].abs() + e.length_squared()));
        // Zero weights: the circumcenter, bit for bit.
        let z = power_center(p[0], 0.0, p[1], 0.0, p[2], 0.0, p[3], 0.0);
        assert_eq!(z, circumcenter(p[0], p[1], p[2], p[3]));
    }
}

fn all_perms() -> Vec<[usize; 4]> {
    let mut v = Vec::new();
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                for d in 0..4 {
                    let p = [a, b, c, d];
                    if (0..4).all(|k| p.contains(&k)) {
                        v.push(p);
                    }
                }
            }
        }
    }
    v
}
