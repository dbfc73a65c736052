//! The [`Surface`] trait and the small value types its queries return.

use glam::DVec3;

pub use crate::topology::TopologyQueries;
pub use mesh::Aabb;

/// How a query line meets the surface at a crossing.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum CrossingKind {
    /// The line passes from one side of the surface to the other.
    Transversal,
    /// The line touches the surface without passing through (a tangential contact).
    Tangential,
}

/// One point where a segment or ray meets the surface.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Crossing {
    /// Parameter along the query: for a segment `a + t (b - a)` with `t` in `[0, 1]`;
    /// for a ray `origin + t * direction` with `t >= 0`.
    pub t: f64,
    /// The point on the surface.
    pub point: DVec3,
    /// Unit outward normal of the surface at `point`.
    pub normal: DVec3,
    /// Transversal crossing or tangential contact.
    pub kind: CrossingKind,
}

/// A closed surface that can answer the geometric questions restricted Delaunay meshing asks.
///
/// Implementations must be `Send + Sync` so queries can run under rayon.
pub trait Surface: Send + Sync {
    /// A box containing the whole surface.
    fn bbox(&self) -> Aabb;

    /// All crossings of the closed segment `[a, b]` with the surface, sorted by `t`.
    /// A segment that crosses twice reports both crossings. Clears `out` first.
    fn segment_crossings(&self, a: DVec3, b: DVec3, out: &mut Vec<Crossing>);

    /// All crossings of the ray `origin + t * direction`, `t >= 0`, sorted by `t`.
    /// Clears `out` first.
    fn ray_crossings(&self, origin: DVec3, direction: DVec3, out: &mut Vec<Crossing>);

    /// Whether the segment `[a, b]` meets the surface at all.
    fn segment_intersects(&self, a: DVec3, b: DVec3) -> bool {
        let mut out = Vec::new();
        self.segment_crossings(a, b, &mut out);
        !out.is_empty()
    }

    /// Many segments at once (`out[i]` receives the crossings of `segments[i]`).
    /// The default runs them one by one; implementations may batch.
    fn segment_crossings_batch(&self, segments: &[(DVec3, DVec3)], out: &mut Vec<Vec<Crossing>>) {
        out.resize_with(segments.len(), Vec::new);
        for (i, &(a, b)) in segments.iter().enumerate() {
            self.segment_crossings(a, b, &mut out[i]);
        }
    }

    /// A radius `r ≥ 0` such that the open ball of radius `r` around `p` does not meet
    /// the surface, when that is cheap to know (an implicit surface: one evaluation and
    /// a Lipschitz bound); `0` when nothing is known, which is always correct.
    ///
    /// A segment covered by two such balls around its ends (`r_a + r_b > |b − a|`)
    /// cannot cross the surface: a mesher tests that before paying for
    /// [`Surface::segment_crossings`]. The default returns 0.
    fn clearance(&self, p: DVec3) -> f64 {
        let _ = p;
        0.0
    }

    /// The closest surface point to `p` and the unit outward normal there.
    fn closest_point(&self, p: DVec3) -> (DVec3, DVec3);

    /// [`Surface::closest_point`] where it lies within `radius` of `p`, `None` otherwise.
    /// A surface that can rule out far points early overrides it (a mesh prunes its BVH
    /// at the radius); the answer is the same.
    fn closest_point_within(&self, p: DVec3, radius: f64) -> Option<(DVec3, DVec3)> {
        let (q, n) = self.closest_point(p);
        ((p - q).length() <= radius).then_some((q, n))
    }

    /// Whether `p` lies strictly inside the volume the surface bounds.
    fn is_inside(&self, p: DVec3) -> bool;

    /// Whether [`Surface::is_inside`] describes a solid whose boundary this surface is: true
    /// for implicit surfaces and winding-number solids, false for a mesh surface that is open,
    /// non-manifold or self-intersecting (its inside test is then a ray parity with no
    /// meaning). A mesher may build its output from the inside test (sealing) only when true.
    /// The default is true.
    fn bounds_a_solid(&self) -> bool {
        true
    }

    /// Points on the surface, at least one on every connected component.
    fn seed_points(&self) -> Vec<DVec3>;

    /// This surface as a [`TopologyOracle`], when it implements one (DelSmSurf2 needs it).
    fn as_topology_oracle(&self) -> Option<&dyn TopologyOracle> {
        None
    }

    /// Segments along which parts of the solid touch, so that its boundary is no manifold
    /// there (two cubes sharing an edge); empty for a manifold surface (the default).
    /// Sealing joins the parts along them as a whole, rather than at some places and not at
    /// others, which would leave handles.
    fn contact_segments(&self) -> Vec<[DVec3; 2]> {
        Vec::new()
    }

    /// Whether the surface's boundary (where it ends: the open edges of an open mesh) comes
    /// within `reach` of `p`. Meshing with boundary allowed accepts an output vertex at the
    /// end of its restricted facets only there: elsewhere that is a hole to repair. `true`
    /// by default (a surface that cannot say accepts every output boundary).
    fn near_boundary(&self, _p: DVec3, _reach: f64) -> bool {
        true
    }

    /// The topology the output must have, when the surface knows it (a closed, manifold
    /// input mesh); `None` by default (an implicit surface, a winding-number solid).
    fn known_topology(&self) -> Option<KnownTopology> {
        None
    }
}

/// The topology of a surface: what a mesh of it must have.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct KnownTopology {
    /// Total genus (the sum over the components).
    pub genus: i64,
    /// Connected components.
    pub components: usize,
}

/// An estimate of the local feature size lfs(x): the distance from x to the medial axis.
///
/// Estimates are Lipschitz-regularised and floored by a minimum size so that sharp
/// features (where lfs tends to 0) cannot drive refinement forever.
pub trait FeatureSize: Send + Sync {
    /// The feature size at `p` (a point on or near the surface).
    fn lfs(&self, p: DVec3) -> f64;
}

/// Topological queries used by DelSmSurf2 (Cheng–Dey–Ramos–Ray): critical points of
/// height functions, of plane sections and of silhouettes.
///
/// The queries live on a prepared [`TopologyQueries`] object so that an implementation
/// can build acceleration structures once per meshing run (a mesh surface indexes its
/// triangles and edges); implicit surfaces answer directly. Object-safe.
pub trait TopologyOracle: Surface {
    /// A query object for this surface; build it once and reuse it.
    fn topology_queries(&self) -> Box<dyn TopologyQueries + '_>;
}
