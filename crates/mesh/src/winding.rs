//! The winding number of one triangle: its signed solid angle over 4π, the
//! term every generalized winding number sums (shell orientation here, the
//! fast winding number of `oracle`).

use std::f64::consts::PI;

use glam::DVec3;

/// The signed solid angle of triangle `abc` seen from `q`, divided by 4π
/// (Van Oosterom & Strackee 1983): positive when `q` sees the triangle
/// counter-clockwise, i.e. from the side its normal points away from.
#[inline]
pub fn triangle_winding(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - q, b - q, c - q);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let div = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    // atan2 keeps the sign and the full (−π, π] range of the half angle.
    2.0 * det.atan2(div) / (4.0 * PI)
}
