//! Radius caps for corners that end no curve: cone points, such as the tip of
//! `sqrt(x^2 + y^2) - (1 - z)`.
//!
//! The output around such a corner is a fan of triangles whose angles at the corner add up
//! to the cone's angle Σ (2π sin α for a circular cone of half-angle α), and whose outer
//! vertices lie on a ring just outside the ball. The distance criterion wants that ring's
//! polygon close to the surface: a ring of radius ρ = d sin α (d from the tip) with k points
//! is off by about ρ (1 − cos(π/k)). The largest ball the size bound allows puts the ring
//! where many points are needed: the spindle `max(sqrt(x^2+y^2) - 0.3*(1-abs(z)),
//! abs(z) - 1)` (α = 16.7°, Σ = 104°) got fans of 8 and 6 triangles, the thinnest 7°. The cap
//! puts the ring where k = max(3, ⌊Σ / [`FAN_ANGLE`]⌋) points keep the polygon within the
//! distance bound, so a fan of k triangles has room: Σ/k ≥ 40° each at the corner where
//! Σ ≥ 120° (a thinner tip leaves less room, but still gets three triangles, not eight).
//!
//! α is read off the surface: on a sphere around the tip the smaller of the inside and the
//! outside is a cap of angular radius α (the share of the sphere it covers is
//! (1 − cos α) / 2), probed by [`Surface::is_inside`] at [`DIRECTIONS`] points.

use glam::DVec3;
use mesh::Features;
use oracle::Surface;

/// Points of the sphere around a tip where inside or outside is asked.
const DIRECTIONS: usize = 400;
/// The ring's distance from the tip per ball radius (the fan's legs measured 1.2–1.7 radii
/// on the spindle).
const RING_PER_RADIUS: f64 = 1.5;
/// The ring polygon's deviation allowed, per distance bound, with room for the refinement's
/// points not being evenly spread around the ring (the spindle's tips got fans of three
/// triangles with 0.4, 0.5 and 0.6 here, the thinnest 22–23°; uncapped, 8 and 6).
const RING_DEVIATION: f64 = 0.5;
/// Caps no smaller than this many minimum radii (two minimum sizes): with balls of 1.6
/// minimum sizes (3.3 minimum radii) the spindle's protected run came out without its tips
/// as vertices, and the run fell back to no protection.
const SMALLEST: f64 = 4.0;
/// The mean angle at the tip planned per fan triangle, in degrees: the refinement does not
/// spread the ring's points evenly, and with 30° planned its thinnest fan triangles came out
/// at 25–27° on a 26.6° cone and a drop; with 40°, 26–37° (the drop's five all above 37°).
const FAN_ANGLE: f64 = 40.0;

/// The radius caps (point, radius) at `features`' corners that end no curve, so that their
/// fans can be a few wide triangles within the `distance` bound (see the module docs);
/// `max_radius` is the largest ball radius, `min_radius` the smallest. None without a
/// distance bound (then nothing asks for many points on the ring).
pub(crate) fn cone_tip_caps<S: Surface + ?Sized>(
    surface: &S,
    features: &Features,
    max_radius: f64,
    min_radius: f64,
    distance: Option<f64>,
) -> Vec<(DVec3, f64)> {
    let Some(delta) = distance.filter(|d| *d > 0.0) else {
        return Vec::new();
    };
    let directions: Vec<DVec3> = mesh::geometry::fibonacci_sphere(DIRECTIONS).collect();
    features
        .corners
        .iter()
        .copied()
        .filter(|&c| !features.curves.iter().any(|k| k.ends_at(c)))
        .filter_map(|c| {
            // The half-angle on the sphere where the ring of the largest ball would be, then
            // again where the capped ball's ring is (the cone may not reach as far).
            let mut r = max_radius;
            for _ in 0..2 {
                let alpha = half_angle(surface, c, RING_PER_RADIUS * r, &directions)?;
                r = r.min(tip_radius(alpha, delta));
            }
            let r = r.max(SMALLEST * min_radius);
            (r < max_radius).then_some((c, r))
        })
        .collect()
}

/// The half-angle of the cone at `tip` seen on the sphere of radius `rho`: from the share of
/// `directions` on the smaller side (inside or outside). None where no direction is on one
/// side (a needle thinner than the probes).
fn half_angle<S: Surface + ?Sized>(
    surface: &S,
    tip: DVec3,
    rho: f64,
    directions: &[DVec3],
) -> Option<f64> {
    let inside = directions
        .iter()
        .filter(|&&u| surface.is_inside(tip + rho * u))
        .count();
    let smaller = inside.min(directions.len() - inside);
    (smaller > 0).then(|| (1.0 - 2.0 * smaller as f64 / directions.len() as f64).acos())
}

/// The largest ball radius at a tip of half-angle `alpha` whose fan ring, with k points,
/// stays within the distance bound `delta` (see the module docs).
fn tip_radius(alpha: f64, delta: f64) -> f64 {
    let angle_sum = std::f64::consts::TAU * alpha.sin();
    let k = ((angle_sum / FAN_ANGLE.to_radians()).floor()).max(3.0);
    let off_per_ring_radius = 1.0 - (std::f64::consts::PI / k).cos();
    RING_DEVIATION * delta / (RING_PER_RADIUS * alpha.sin() * off_per_ring_radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn thin_tips_get_small_balls_and_wide_ones_large() {
        // The spindle's 16.7° tip: three fan points, the ring within half the bound.
        let delta = 0.0028;
        let thin = tip_radius(16.7f64.to_radians(), delta);
        assert!(
            (thin - 0.5 * delta / (1.5 * 0.2874 * 0.5)).abs() < 1e-5,
            "{thin}"
        );
        // A wider tip has room for more fan triangles (six of 42° at 45°), on a larger ring.
        let wide = tip_radius(45f64.to_radians(), delta);
        let k = (std::f64::consts::TAU * 45f64.to_radians().sin() / FAN_ANGLE.to_radians()).floor();
        assert_eq!(k, 6.0);
        let expected = 0.5 * delta / (1.5 * 45f64.to_radians().sin() * (1.0 - (PI / 6.0).cos()));
        assert!(
            (wide - expected).abs() < 1e-9 * expected,
            "{wide} {expected}"
        );
        assert!(wide > thin, "{wide} {thin}");
    }
}
