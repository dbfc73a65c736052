//! # del3d — robust 3D Delaunay triangulation
//!
//! An incremental (Bowyer–Watson) 3D Delaunay triangulation with exact predicates
//! ([`robust`]'s `orient3d` / `insphere`) and symbolic perturbation, so that every input —
//! regular grids, cospherical and coplanar points, near-duplicates — gets one valid
//! triangulation. Supports vertex removal and reports, for every insertion or removal, the
//! tetrahedra it removed and created.
//!
//! Points may carry weights (squared radii): [`Triangulation::insert_weighted`] maintains the
//! regular (weighted Delaunay, power) triangulation, with the exact power test, the same
//! perturbation, hidden vertices and power centers.
//!
//! ```
//! use del3d::{Changes, Triangulation, Dual, Facet};
//! use glam::DVec3;
//! let pts = [
//!     DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0),
//!     DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, 1.0),
//!     DVec3::new(1.0, 1.0, 1.0),
//! ];
//! let (mut dt, ids) = Triangulation::from_points(&pts).unwrap();
//! assert_eq!(ids.len(), 5);
//! assert_eq!(dt.dimension(), 3);
//! let mut changes = Changes::default();
//! dt.insert(DVec3::new(0.3, 0.3, 0.3), None, &mut changes).unwrap();
//! assert!(!changes.created.is_empty());
//! dt.validate().unwrap();
//! let t = dt.tets().find(|&t| !dt.is_infinite_tet(t)).unwrap();
//! match dt.facet_dual(Facet { tet: t, lf: 0 }) {
//!     Dual::Segment(a, b) => assert!(a.is_finite() && b.is_finite()),
//!     Dual::Ray { origin, direction } => assert!(origin.is_finite() && direction.is_finite()),
//! }
//! ```
//!
//! # Conventions
//!
//! * **Infinite vertex.** [`VertexId::INFINITE`] is `VertexId(u32::MAX)`. It closes the convex
//!   hull: every hull facet `abc` has an *infinite tetrahedron* `(a, b, c, ∞)` on its outer
//!   side, so every facet has exactly two tetrahedra.
//! * **Orientation.** Every finite tetrahedron `(v0, v1, v2, v3)` satisfies
//!   `robust::orient3d(p0, p1, p2, p3) > 0` (Shewchuk's sign: positive when `p3` lies *below*
//!   the plane of `p0, p1, p2` that appears counter-clockwise from *above*). Infinite
//!   tetrahedra are oriented as if `∞` were a point far outside their hull facet.
//! * **Facets.** [`Facet`] `{tet, lf}` is the face of `tet` opposite its local vertex `lf`.
//!   [`Triangulation::facet_vertices`] lists it as `(a, b, c)` with
//!   `orient3d(a, b, c, opposite) > 0`, i.e. counter-clockwise seen from outside `tet`: the normal
//!   `(b − a) × (c − a)` points away from the opposite vertex.
//! * **Neighbours** are stored as `4 * tet + face` so the mirror facet is known in O(1).
//! * **Lower dimensions.** Until four affinely independent points exist the vertices are kept
//!   pending (`dimension() < 3`), with no tetrahedra; the first non-coplanar point builds the
//!   first tetrahedron and inserts the pending points.
//! * **Vertex ids** are assigned in insertion order and never reused (the perturbation orders
//!   points by id, so a new point always has the largest index).
//! * **Weights.** A triangulation is unweighted (all weights 0, stored nowhere, exactly the
//!   Delaunay code paths) until the first nonzero weight; from then on
//!   [`Triangulation::is_weighted`] holds and every insertion uses the power test. A weighted
//!   point without a power cell is *hidden*: alive, with an id and a weight, but in no
//!   tetrahedron ([`Triangulation::is_vertex_hidden`]); removals reveal hidden points again.
//!   [`Triangulation::circumcenter`] and [`Triangulation::facet_dual`] then describe the
//!   power diagram.
//! * **Duplicates.** A point at exactly the place of an existing vertex (hidden or not) is
//!   reported as [`InsertOutcome::Duplicate`] and changes nothing, whatever its weight.
//! * **Construction.** [`Triangulation::from_points`] inserts BRIO rounds in Hilbert order;
//!   from 200 000 points on a multi-core machine the large rounds are inserted by several
//!   threads with per-tet locks ([`Triangulation::from_points_with_threads`] chooses the
//!   count). The triangulation is the same either way (only tet ids differ).
//!
//! # Range
//!
//! Predicates are exact as long as their floating-point intermediates neither overflow nor
//! underflow in the last-resort expansion arithmetic: keep coordinates within about
//! `1e-60..1e60` in magnitude (the integer paths cover far more, but not every mix). Weights
//! are squared lengths: keep them within the square of that range. The power test's own last
//! resort is exact big-integer arithmetic, valid for any finite input.
//!
//! # References
//!
//! Bowyer (1981), Watson (1981); Edelsbrunner & Shah, *Incremental topological flipping works
//! for regular triangulations* (1996); Devillers & Teillaud, *Perturbations for Delaunay and weighted
//! Delaunay 3D triangulations* (2011); Amenta, Choi & Rote, *Incremental constructions con
//! BRIO* (2003); Devillers, Pion & Teillaud, *Walking in a triangulation* (2002).

#![warn(missing_docs)]
// Index loops over the 4 local vertices / faces mirror the math; iterator forms obscure it.
#![allow(clippy::needless_range_loop)]

// Where things live: `storage` (tet records, the `Triangulation` struct, slot allocation),
// `construct` (`from_points`: BRIO rounds), `parallel` (multi-threaded rounds), `insert` (one
// point), `lower_dim` (fewer than four independent points), `walk` (point location), `cavity`
// (Bowyer–Watson conflict region and its star), `remove` (vertex removal), `queries`
// (read-only navigation and duals), `validate`, `predicates` and `exact` (exact arithmetic),
// `weighted` (regular triangulations: weighted insertion, hidden vertices), `power` (the
// weighted predicates and constructions, re-exported by `predicates`), `bigint` (their exact
// last resort), `hilbert` (spatial sort), `rng` (generators), `cpu` (feature detection,
// prefetch).
mod bigint;
mod cavity;
mod construct;
mod cpu;
mod error;
mod exact;
mod hilbert;
mod ids;
mod insert;
mod lower_dim;
mod parallel;
mod power;
pub mod predicates;
mod queries;
mod remove;
pub mod rng;
mod storage;
mod validate;
mod walk;
mod weighted;

pub use error::Del3dError;
pub use ids::{Facet, TetId, VertexId};
pub use insert::{Changes, InsertOutcome};
pub use queries::Dual;
pub use storage::Triangulation;
pub use validate::ValidationError;
