//! Helpers shared by the surfmesh integration tests.

use glam::DVec3;
use oracle::{Aabb, Crossing, Surface};

/// A surface that answers only the required [`Surface`] methods, by delegation, and
/// keeps the trait's defaults for the optional ones: no clearance shortcut, no
/// topology oracle.
pub struct DefaultsOnly<'a, S: Surface>(pub &'a S);

impl<S: Surface> Surface for DefaultsOnly<'_, S> {
    fn bbox(&self) -> Aabb {
        self.0.bbox()
    }
    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>) {
        self.0.segment_crossings(a, b, out)
    }
    fn ray_crossings(&self, o: DVec3, d: DVec3, out: &mut Vec<Crossing>) {
        self.0.ray_crossings(o, d, out)
    }
    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3) {
        self.0.closest_point(p)
    }
    fn is_inside(&self, p: DVec3) -> bool {
        self.0.is_inside(p)
    }
    fn seed_points(&self) -> Vec<DVec3> {
        self.0.seed_points()
    }
}
