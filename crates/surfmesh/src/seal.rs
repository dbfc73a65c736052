//! Sealing: a closed, embedded 2-manifold from a Delaunay triangulation whose restricted
//! facets are not one.
//!
//! Where two parts of a surface come closer than the minimum size (near-touching shells, an
//! open end lying on another part, a tangential contact of a winding-number solid), the
//! restricted Delaunay facets at the minimum size can have edges with four facets or vertices
//! with two fans, and no refinement within the bound changes that. The output is then taken
//! from the tetrahedra instead: each one is labelled inside or outside the surface at its
//! Voronoi vertex (its circumcenter, or power center with protecting balls), and the output is
//! the boundary of the inside tets.
//!
//! - Across a facet whose dual Voronoi edge crosses the surface once, the labels differ:
//!   wherever the restricted facets are a manifold, the boundary is those same facets.
//! - The boundary of a union of tets is closed, oriented (outward, from the inside tet) and free
//!   of self-intersections (tets do not overlap), whatever the labels.
//! - It can still have an edge with four facets or a vertex where two fans touch: those are
//!   removed by relabelling the tets around them (the smaller outside parts of each pinch
//!   turn inside, joining what the sampling cannot separate), and, should that not settle
//!   within a budget, by filling the pinches (tets only turn inside, which must end).
//! - Along a contact the surface reports ([`Surface::contact_segments`]: solid parts touching
//!   along a curve), a tube of tets is labelled inside before that, so the parts are joined
//!   along the whole contact rather than at some of its pinches (each partial bridge would
//!   be a handle).
//!
//! What is lost is only what the sampling could not see: at the relabelled places, parts of the
//! surface closer than the local sample spacing are joined or separated, and the distance and
//! angle bounds need not hold there. [`Sealed`] counts them for the report.

use del3d::{Facet, TetId, Triangulation, VertexId};
use glam::DVec3;
use mesh::TriMesh;
use oracle::Surface;
use rayon::prelude::*;

/// A sealed output and what sealing changed.
#[derive(Clone, Debug)]
pub(crate) struct Sealed {
    /// The boundary of the inside tets: closed, manifold, outward.
    pub mesh: TriMesh,
    /// Vertices of the pinches (non-manifold edges or vertices) of the labelled boundary before
    /// they were resolved.
    pub pinched_vertices: usize,
    /// Tets whose label was changed to resolve them.
    pub tets_relabeled: usize,
    /// Whether the filling pass was needed (the two-way relabelling did not settle).
    pub filled: bool,
    /// Output triangles that are not restricted facets, plus restricted facets that are not
    /// output triangles.
    pub triangles_changed: usize,
    /// Per output triangle: whether it is not a restricted facet.
    pub changed: Vec<bool>,
    /// Largest distance from the centroid of an output triangle that is not a restricted
    /// facet to the surface (0 when there is none).
    pub max_distance_changed: f64,
}

/// A run's triangulation, kept when its restricted facets are not a closed manifold.
pub(crate) struct Unsealed {
    /// The final (regular) Delaunay triangulation.
    pub dt: Triangulation,
    /// Its restricted facets, each as sorted vertex ids, in sorted order (looked up by binary
    /// search).
    pub restricted: Vec<[VertexId; 3]>,
}

/// Two-way relabellings allowed per initially pinched vertex before only filling is allowed.
const FLIPS_PER_PINCH: usize = 64;
/// A sealed triangle whose smallest angle has a sine below this (0.00006°) is a cap: three
/// samples on one line up to rounding, flipped away ([`mesh::repair::flip_caps`]).
const CAP_SIN: f64 = 1e-6;

/// Rounds of dropping unsupported parts and resolving the pinches that leaves.
const SUPPORT_ROUNDS: usize = 4;

/// A void the labels leave inside the solid is dropped below the volume of a cube of this
/// many minimum sizes: samples at the minimum size resolve no smaller hollow (suzanne's
/// sealing left one of 10 triangles, 5.8e-8 in volume, just above the cube of the minimum
/// size, 5.5e-8).
const VOID_SIDE: f64 = 2.0;

/// Radius, in minimum sizes, of the tube of tets joined along a contact: wider than the tets
/// there (the facets along a contact are refined to the minimum size), so the tube has no gap.
const CONTACT_TUBE: f64 = 3.0;

/// The finite tets of `dt` whose centroid is within `radius` of one of `segments`.
fn tets_near_segments(dt: &Triangulation, segments: &[[DVec3; 2]], radius: f64) -> Vec<TetId> {
    // Cubes of two radii: a query's box of half side `radius` spans 2 × 2 × 2 of them mostly.
    let grid = mesh::SegmentGrid::new(segments.to_vec(), 2.0 * radius);
    let tets: Vec<TetId> = dt.tets().filter(|&t| !dt.is_infinite_tet(t)).collect();
    tets.into_par_iter()
        .filter(|&t| {
            let c = dt
                .tet_vertices(t)
                .map(|v| dt.point(v))
                .iter()
                .sum::<DVec3>()
                / 4.0;
            grid.any_within(c, radius)
        })
        .collect()
}

/// The pinches still to check, and what resolving them has done so far.
struct Pinches {
    queue: Vec<VertexId>,
    queued: Vec<bool>,
    pinched: Vec<bool>,
    pinched_vertices: usize,
    /// Tets flipped by two-way relabelling.
    budget: usize,
    filled: bool,
    scratch: Scratch,
}

impl Pinches {
    fn new(labels: &Labels<'_>) -> Self {
        Pinches {
            queue: Vec::new(),
            queued: vec![false; labels.vertex_slots],
            pinched: vec![false; labels.vertex_slots],
            pinched_vertices: 0,
            budget: 0,
            filled: false,
            scratch: Scratch::default(),
        }
    }

    fn push_all(&mut self, vertices: impl IntoIterator<Item = VertexId>) {
        for v in vertices {
            if !self.queued[v.index()] {
                self.queued[v.index()] = true;
                self.queue.push(v);
            }
        }
    }

    /// Relabel until no queued vertex is pinched: each pinch is joined where it can be, and
    /// once the flips exceed the budget only filling (tets turning inside), which must end.
    fn resolve(&mut self, labels: &mut Labels<'_>) {
        let dt = labels.dt;
        while let Some(v) = self.queue.pop() {
            self.queued[v.index()] = false;
            let Some(pinch) = labels.pinch_at(v, &mut self.scratch) else {
                continue;
            };
            if !self.pinched[v.index()] {
                self.pinched[v.index()] = true;
                self.pinched_vertices += 1;
            }
            let fill = self.budget >= FLIPS_PER_PINCH * self.pinched_vertices.max(16);
            self.filled |= fill;
            let flips = if fill { pinch.fill } else { pinch.preferred() };
            if flips.is_empty() {
                // Nothing of this pinch may flip (its other parts are infinite tets): it
                // stays, and the caller's check of the result rejects it.
                continue;
            }
            self.budget += flips.len();
            for &t in &flips {
                labels.inside[t.index()] = !labels.inside[t.index()];
            }
            self.push_all(
                flips
                    .iter()
                    .flat_map(|&t| dt.tet_vertices(t))
                    .filter(|w| !w.is_infinite()),
            );
            // The vertex itself may need another pass (its other edges, its fans).
            self.push_all([v]);
        }
    }
}

/// The boundary of the tets of `unsealed.dt` inside `surface`, made manifold (see the module
/// documentation), without parts of less volume than a cube of side `min_size`; `None` when it
/// has no triangles (no tet inside).
pub(crate) fn seal<S: Surface + ?Sized>(
    unsealed: &Unsealed,
    surface: &S,
    min_size: f64,
) -> Option<Sealed> {
    let dt = &unsealed.dt;
    let mut labels = Labels::new(dt, surface);
    let initial = labels.inside.clone();
    // Along a contact (solid parts touching along a curve) the labels join the parts at some
    // places and not at others, and pinches resolved one by one keep that: every partial
    // bridge is a handle (two cubes sharing an edge: genus 8). Joining a whole tube of tets
    // around the contact first makes it one bridge.
    let contacts = surface.contact_segments();
    if !contacts.is_empty() {
        for t in tets_near_segments(dt, &contacts, CONTACT_TUBE * min_size) {
            labels.inside[t.index()] = true;
        }
    }
    let restricted = &unsealed.restricted;
    let mut pinches = Pinches::new(&labels);
    let start = labels.boundary_vertices();
    pinches.push_all(start);
    // Resolve the pinches, then drop the parts no restricted facet bounds and the parts
    // smaller than the minimum size (a lone tet whose Voronoi vertex fell inside, a bubble
    // that resolving the pinches cut loose): they are the labelling's, below what the
    // sampling resolves. Dropping one only removes boundary, but check the pinches again.
    for _ in 0..SUPPORT_ROUNDS {
        pinches.resolve(&mut labels);
        let dropped = labels.drop_unsupported_parts(restricted, min_size);
        if dropped.is_empty() {
            break;
        }
        pinches.push_all(
            dropped
                .iter()
                .flat_map(|&t| dt.tet_vertices(t))
                .filter(|v| !v.is_infinite()),
        );
    }
    pinches.resolve(&mut labels);
    let (pinched_vertices, filled) = (pinches.pinched_vertices, pinches.filled);
    let tets_relabeled = labels
        .inside
        .iter()
        .zip(&initial)
        .filter(|(a, b)| a != b)
        .count();
    let (mut mesh, ids) = labels.boundary_mesh();
    if mesh.triangles.is_empty() {
        return None;
    }
    // A tet's facet through three samples almost on one line (on a flat face, a rounding error
    // off it: the symbolic perturbation allows such tets) is a cap in the boundary; flipping it
    // into its neighbour across its long edge keeps the surface without the degenerate
    // triangle (two cubes sharing an edge had two, of 0° and 1.5e-6°).
    let unflipped = mesh.triangles.clone();
    mesh::repair::flip_caps(&mut mesh, CAP_SIN);
    // Output triangles that are not restricted facets (each output triangle is a distinct
    // facet, so the others are restricted facets kept), or that a flip made.
    let new: Vec<usize> = ids
        .into_iter()
        .enumerate()
        .filter(|&(i, t)| {
            let mut t = t;
            t.sort_unstable();
            restricted.binary_search(&t).is_err() || mesh.triangles[i] != unflipped[i]
        })
        .map(|(i, _)| i)
        .collect();
    let kept = mesh.triangles.len() - new.len();
    let mut changed = vec![false; mesh.triangles.len()];
    for &i in &new {
        changed[i] = true;
    }
    let max_distance_changed = new
        .par_iter()
        .map(|&i| {
            let c = mesh.triangles[i]
                .map(|k| mesh.positions[k as usize])
                .iter()
                .sum::<DVec3>()
                / 3.0;
            (surface.closest_point(c).0 - c).length()
        })
        .reduce(|| 0.0, f64::max);
    Some(Sealed {
        triangles_changed: new.len() + (restricted.len() - kept),
        changed,
        max_distance_changed,
        mesh,
        pinched_vertices,
        tets_relabeled,
        filled,
    })
}

/// Inside/outside labels of the tets of a triangulation.
struct Labels<'a> {
    dt: &'a Triangulation,
    /// Per tet slot; infinite and dead tets are outside and never change.
    inside: Vec<bool>,
    /// One more than the largest vertex index.
    vertex_slots: usize,
}

/// Buffers reused across the pinch tests.
#[derive(Default)]
struct Scratch {
    star: Vec<TetId>,
    around: Vec<TetId>,
    /// Each link vertex of the star with the position of the first star tet holding it, by
    /// vertex.
    link: Vec<(VertexId, usize)>,
    /// The star's tets with their positions in it, by tet.
    positions: Vec<(TetId, usize)>,
}

/// A pinch at a vertex and two ways to resolve it.
struct Pinch {
    /// Turn the smaller inside parts outside.
    carve: Vec<TetId>,
    /// Turn the smaller outside parts (finite tets only) inside.
    join: Vec<TetId>,
    /// Turn every finite outside tet of the pinch inside.
    fill: Vec<TetId>,
}

impl Pinch {
    /// Join where that flips anything, else carve, else fill. Joining turns the smaller
    /// outside parts of a pinch inside: a gap narrower than the sampling is filled where the
    /// parts touch, as a union would, and a sliver of solid stays whole. Taking the cheaper of
    /// joining and carving instead left partial bridges across such gaps: handles (genus 2 for
    /// two spheres 1e-4 apart, 0 with joining; suzanne's and the cow's solids keep their genus
    /// either way, with 337 triangles changed instead of 405 on suzanne).
    fn preferred(self) -> Vec<TetId> {
        if !self.join.is_empty() {
            self.join
        } else if !self.carve.is_empty() {
            self.carve
        } else {
            self.fill
        }
    }
}

impl<'a> Labels<'a> {
    /// Label every finite tet by the side of the surface its Voronoi vertex is on (its
    /// centroid when the circumcenter is not a number: an exactly flat tet).
    fn new<S: Surface + ?Sized>(dt: &'a Triangulation, surface: &S) -> Self {
        let finite: Vec<TetId> = dt.tets().filter(|&t| !dt.is_infinite_tet(t)).collect();
        let sides: Vec<bool> = finite
            .par_iter()
            .map(|&t| {
                let c = dt.circumcenter(t);
                let p = if c.is_finite() {
                    c
                } else {
                    dt.tet_vertices(t)
                        .map(|v| dt.point(v))
                        .iter()
                        .sum::<DVec3>()
                        / 4.0
                };
                surface.is_inside(p)
            })
            .collect();
        let slots = dt.tets().map(|t| t.index() + 1).max().unwrap_or(0);
        let mut inside = vec![false; slots];
        for (t, s) in finite.iter().zip(sides) {
            inside[t.index()] = s;
        }
        let vertex_slots = dt
            .tets()
            .flat_map(|t| dt.tet_vertices(t))
            .filter(|v| !v.is_infinite())
            .map(|v| v.index() + 1)
            .max()
            .unwrap_or(0);
        Labels {
            dt,
            inside,
            vertex_slots,
        }
    }

    fn is_inside(&self, t: TetId) -> bool {
        self.inside[t.index()]
    }

    /// Flip every part (tets of one label, connected across facets) that no restricted facet
    /// bounds, or whose volume is less than a cube of side `min_size` (a sliver of void
    /// between two parts joined by the relabelling), or, for a void inside the solid, of
    /// [`VOID_SIDE`] times it (a bubble of a few tets), except the outside part with the
    /// infinite tets; the flipped tets.
    fn drop_unsupported_parts(
        &mut self,
        restricted: &[[VertexId; 3]],
        min_size: f64,
    ) -> Vec<TetId> {
        let dt = self.dt;
        let is_restricted = |f: Facet| {
            let mut v = dt.facet_vertices(f);
            v.sort_unstable();
            restricted.binary_search(&v).is_ok()
        };
        let mut seen = vec![false; self.inside.len()];
        let mut flipped = Vec::new();
        let mut stack = Vec::new();
        for start in dt.tets() {
            if seen[start.index()] {
                continue;
            }
            let side = self.is_inside(start);
            let (mut part, mut supported, mut infinite) = (Vec::new(), false, false);
            let mut volume = 0.0;
            seen[start.index()] = true;
            stack.push(start);
            while let Some(t) = stack.pop() {
                part.push(t);
                infinite |= dt.is_infinite_tet(t);
                if !dt.is_infinite_tet(t) {
                    let [a, b, c, d] = dt.tet_vertices(t).map(|v| dt.point(v));
                    volume += (b - a).cross(c - a).dot(d - a).abs() / 6.0;
                }
                for lf in 0..4u8 {
                    let n = dt.neighbor(t, lf as usize);
                    if self.is_inside(n) != side {
                        let f = Facet { tet: t, lf };
                        supported = supported || is_restricted(f);
                    } else if !seen[n.index()] {
                        seen[n.index()] = true;
                        stack.push(n);
                    }
                }
            }
            let side_len = if side { min_size } else { VOID_SIDE * min_size };
            let small = volume < side_len.powi(3);
            if (!supported || small) && !infinite {
                for &t in &part {
                    self.inside[t.index()] = !side;
                }
                flipped.extend(part);
            }
        }
        flipped
    }

    /// The facets between an inside tet and an outside one, each seen from its inside tet.
    fn boundary_facets(&self) -> impl Iterator<Item = Facet> + '_ {
        self.dt
            .tets()
            .filter(|&t| self.is_inside(t))
            .flat_map(move |t| {
                (0..4u8).filter_map(move |lf| {
                    (!self.is_inside(self.dt.neighbor(t, lf as usize)))
                        .then_some(Facet { tet: t, lf })
                })
            })
    }

    /// Every vertex of a boundary facet, once.
    fn boundary_vertices(&self) -> Vec<VertexId> {
        let mut seen = vec![false; self.vertex_slots];
        let mut out = Vec::new();
        for f in self.boundary_facets() {
            for v in self.dt.facet_vertices(f) {
                if !seen[v.index()] {
                    seen[v.index()] = true;
                    out.push(v);
                }
            }
        }
        out
    }

    /// The boundary facets as a mesh, oriented away from their inside tets, and the vertex ids
    /// of its triangles.
    fn boundary_mesh(&self) -> (TriMesh, Vec<[VertexId; 3]>) {
        let mut index = vec![u32::MAX; self.vertex_slots];
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let mut ids = Vec::new();
        for f in self.boundary_facets() {
            let corners = self.dt.facet_vertices(f);
            ids.push(corners);
            let tri = corners.map(|v| {
                if index[v.index()] == u32::MAX {
                    index[v.index()] = positions.len() as u32;
                    positions.push(self.dt.point(v));
                }
                index[v.index()]
            });
            triangles.push(tri);
        }
        (TriMesh::new(positions, triangles), ids)
    }

    /// The pinch at `v`, if the boundary is not a manifold there: an edge at `v` with more
    /// than two boundary facets, else a vertex whose inside (or outside) tets form more than
    /// one part around it.
    fn pinch_at(&self, v: VertexId, s: &mut Scratch) -> Option<Pinch> {
        self.dt.incident_tets(v, &mut s.star);
        if s.star.iter().all(|&t| self.is_inside(t)) || !s.star.iter().any(|&t| self.is_inside(t)) {
            return None;
        }
        // Sorted lists, not searches of the star: a star can hold thousands of tets (a plate
        // thinner than the minimum size, sampled on both faces), and a search per link vertex
        // or per neighbour made sealing quadratic in it (minutes for a 0.002-thick disc).
        s.link.clear();
        for (i, &t) in s.star.iter().enumerate() {
            s.link.extend(
                self.dt
                    .tet_vertices(t)
                    .into_iter()
                    .filter(|w| *w != v && !w.is_infinite())
                    .map(|w| (w, i)),
            );
        }
        s.link.sort_unstable();
        s.link.dedup_by_key(|&mut (w, _)| w);
        for &(w, i) in &s.link {
            self.dt.tets_around_edge(s.star[i], v, w, &mut s.around);
            if let Some(p) = self.pinch_in_cycle(&s.around) {
                return Some(p);
            }
        }
        s.positions.clear();
        s.positions
            .extend(s.star.iter().enumerate().map(|(i, &t)| (t, i)));
        s.positions.sort_unstable();
        self.pinch_in_star(v, &s.star, &s.positions)
    }

    /// The pinch of the tets around an edge (in rotational order) if inside and outside
    /// alternate more than once: the runs other than the largest of each side are the two
    /// resolutions.
    fn pinch_in_cycle(&self, around: &[TetId]) -> Option<Pinch> {
        let n = around.len();
        let first_change =
            (0..n).find(|&i| self.is_inside(around[i]) != self.is_inside(around[(i + 1) % n]))?;
        // Runs of equal labels, starting after a change so none wraps around.
        let mut runs: Vec<Vec<TetId>> = Vec::new();
        for k in 0..n {
            let t = around[(first_change + 1 + k) % n];
            match runs.last_mut() {
                Some(run) if self.is_inside(run[0]) == self.is_inside(t) => run.push(t),
                _ => runs.push(vec![t]),
            }
        }
        if runs.len() <= 2 {
            return None;
        }
        Some(self.resolutions(runs, around))
    }

    /// The pinch of a vertex whose inside or outside tets (connected across the facets at the
    /// vertex) form more than one part.
    fn pinch_in_star(
        &self,
        v: VertexId,
        star: &[TetId],
        positions: &[(TetId, usize)],
    ) -> Option<Pinch> {
        let position = |t: TetId| {
            positions
                .binary_search_by_key(&t, |&(u, _)| u)
                .ok()
                .map(|k| positions[k].1)
        };
        let mut part = vec![usize::MAX; star.len()];
        let mut parts: Vec<Vec<TetId>> = Vec::new();
        let mut stack = Vec::new();
        for start in 0..star.len() {
            if part[start] != usize::MAX {
                continue;
            }
            let id = parts.len();
            let side = self.is_inside(star[start]);
            part[start] = id;
            stack.push(start);
            let mut members = Vec::new();
            while let Some(i) = stack.pop() {
                let t = star[i];
                members.push(t);
                let tv = self.dt.tet_vertices(t);
                for (lf, w) in tv.iter().enumerate() {
                    if *w == v {
                        continue;
                    }
                    let n = self.dt.neighbor(t, lf);
                    if let Some(j) = position(n) {
                        if part[j] == usize::MAX && self.is_inside(n) == side {
                            part[j] = id;
                            stack.push(j);
                        }
                    }
                }
            }
            parts.push(members);
        }
        if parts.len() <= 2 {
            return None;
        }
        Some(self.resolutions(parts, star))
    }

    /// Carve and join for a pinch made of `groups` (each all inside or all outside) among
    /// `tets`: keep the largest inside group and the largest outside one (an outside group
    /// with an infinite tet counts as largest: those never turn inside).
    fn resolutions(&self, groups: Vec<Vec<TetId>>, tets: &[TetId]) -> Pinch {
        let key = |g: &Vec<TetId>| {
            let infinite = g.iter().any(|&t| self.dt.is_infinite_tet(t));
            (infinite, g.len())
        };
        let (inside, outside): (Vec<_>, Vec<_>) =
            groups.into_iter().partition(|g| self.is_inside(g[0]));
        let rest = |mut side: Vec<Vec<TetId>>| -> Vec<TetId> {
            side.sort_by_key(|g| std::cmp::Reverse(key(g)));
            side.into_iter()
                .skip(1)
                .flatten()
                .filter(|&t| !self.dt.is_infinite_tet(t))
                .collect()
        };
        let fill = tets
            .iter()
            .copied()
            .filter(|&t| !self.is_inside(t) && !self.dt.is_infinite_tet(t))
            .collect();
        Pinch {
            carve: rest(inside),
            join: rest(outside),
            fill,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oracle::implicit::{builtin, ImplicitSurface};

    /// The restricted Delaunay triangulation of points on `surface` (its closest points to
    /// an n³ grid over its box).
    fn sampled<S: Surface>(surface: &S, n: usize) -> Unsealed {
        let b = surface.bbox();
        let mut rd = crate::restricted::RestrictedDelaunay::new(surface);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let t = DVec3::new(i as f64, j as f64, k as f64) / (n - 1) as f64;
                    let p = surface.closest_point(b.min + (b.max - b.min) * t).0;
                    // Grid points can project onto one surface point: a duplicate is no error.
                    rd.insert(p, None).expect("a finite point");
                }
            }
        }
        let (dt, restricted) = rd.into_parts();
        Unsealed { dt, restricted }
    }

    fn assert_closed_manifold(m: &TriMesh, genus: i64, components: usize) {
        let s = m.summary();
        assert!(s.topology.closed && s.manifold(), "{s:?}");
        assert_eq!(s.topology.components, components, "{s:?}");
        assert_eq!(s.topology.genus, Some(genus), "{s:?}");
        assert!(m.validate().is_ok());
    }

    #[test]
    fn a_sampled_sphere_seals_to_a_closed_outward_sphere() {
        let sphere = builtin::sphere();
        let dt = sampled(&sphere, 14);
        let sealed = seal(&dt, &sphere, 0.0).expect("has an inside");
        assert_closed_manifold(&sealed.mesh, 0, 1);
        // Outward: positive enclosed volume.
        let volume: f64 = sealed
            .mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| sealed.mesh.positions[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        assert!(volume > 0.0, "{volume}");
    }

    #[test]
    fn where_the_restricted_facets_are_a_closed_manifold_sealing_keeps_them() {
        // A well-spread sample of the sphere (Fibonacci points): its restricted Delaunay
        // facets are a closed manifold, and the sealed boundary must be exactly those.
        let sphere = builtin::sphere();
        let mut rd = crate::restricted::RestrictedDelaunay::new(&sphere);
        for p in mesh::geometry::fibonacci_sphere(600) {
            rd.insert(p, None).expect("inserts");
        }
        let restricted = crate::output::extract_mesh(&rd);
        let s = restricted.summary();
        assert!(s.topology.closed && s.manifold(), "{s:?}");
        let (dt, facets) = rd.into_parts();
        let unsealed = Unsealed {
            dt,
            restricted: facets,
        };
        let sealed = seal(&unsealed, &sphere, 0.0).expect("has an inside");
        assert_eq!(sealed.triangles_changed, 0, "{sealed:?}");
        assert_eq!(sealed.tets_relabeled, 0);
        assert_eq!(sealed.mesh.triangles.len(), restricted.triangles.len());
        assert_closed_manifold(&sealed.mesh, 0, 1);
    }

    #[test]
    fn two_spheres_closer_than_the_sampling_seal_to_a_closed_manifold() {
        // Two unit spheres 0.01 apart, sampled at spacing ~0.3: the tets across the gap are
        // labelled by their circumcenters, which fall on either side of it.
        let two = ImplicitSurface::new(
            |p: DVec3| {
                let a = (p - DVec3::new(-1.005, 0.0, 0.0)).length() - 1.0;
                let b = (p - DVec3::new(1.005, 0.0, 0.0)).length() - 1.0;
                a.min(b)
            },
            oracle::Aabb::new(DVec3::new(-2.2, -1.2, -1.2), DVec3::new(2.2, 1.2, 1.2)),
        )
        .with_lipschitz(1.0);
        let dt = sampled(&two, 12);
        let sealed = seal(&dt, &two, 0.0).expect("has an inside");
        let s = sealed.mesh.summary();
        assert!(s.topology.closed && s.manifold(), "{s:?} {sealed:?}");
        assert!(sealed.mesh.validate().is_ok());
    }
}
