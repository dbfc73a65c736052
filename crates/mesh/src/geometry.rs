//! Small geometric helpers shared by the crates.

use glam::DVec3;

/// `n` nearly evenly spread unit vectors: a Fibonacci lattice on the sphere.
pub fn fibonacci_sphere(n: usize) -> impl Iterator<Item = DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n).map(move |i| {
        let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let t = golden * i as f64;
        DVec3::new(r * t.cos(), r * t.sin(), z)
    })
}

/// Distance from `x` to the closed segment `[a, b]` (to `a` when the segment is a point).
pub fn segment_distance(a: DVec3, b: DVec3, x: DVec3) -> f64 {
    let d = b - a;
    let l = d.length_squared();
    let s = if l > 0.0 {
        ((x - a).dot(d) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + s * d).distance(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_to_the_inside_the_ends_and_a_point_segment() {
        let (a, b) = (DVec3::ZERO, DVec3::X * 2.0);
        assert_eq!(segment_distance(a, b, DVec3::new(1.0, 3.0, 0.0)), 3.0);
        assert_eq!(segment_distance(a, b, DVec3::new(-4.0, 0.0, 3.0)), 5.0);
        assert_eq!(segment_distance(a, b, DVec3::new(5.0, 4.0, 0.0)), 5.0);
        assert_eq!(segment_distance(a, a, DVec3::new(0.0, 0.0, 2.0)), 2.0);
    }
}
