//! Inputs shared by the del3d integration tests.

use glam::DVec3;

/// Every integer point with x² + y² + z² = r² exactly: a cospherical set whose
/// in-sphere tests are all exactly degenerate, so only the symbolic perturbation
/// decides them.
pub fn integer_sphere(r: i64) -> Vec<DVec3> {
    let mut v = Vec::new();
    for x in -r..=r {
        for y in -r..=r {
            let z2 = r * r - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt() as i64;
            if z * z == z2 {
                v.push(DVec3::new(x as f64, y as f64, z as f64));
                if z != 0 {
                    v.push(DVec3::new(x as f64, y as f64, -z as f64));
                }
            }
        }
    }
    v
}
