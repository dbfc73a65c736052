//! The generalized winding number of a triangle soup, exact and fast.
//!
//! For a closed, consistently oriented mesh, `w(q)` is 1 inside and 0 outside;
//! for any soup (holes, overlaps, flipped or duplicate faces) it is a harmonic
//! function away from the triangles that still says "inside" where the soup
//! encloses space, so `{ q : w(q) ≥ ½ }` is a solid even when the mesh is not
//! (Jacobson, Kavan & Sorkine-Hornung 2013).
//!
//! The exact value sums the signed solid angles of all triangles. The fast one
//! (Barill, Dickson, Schmidt, Levin & Jacobson 2018) descends a BVH and replaces
//! a node's triangles by a second-order Taylor expansion of their dipole field
//! about the node's area-weighted centre once the query is farther than
//! `beta` times the node's radius; nearer nodes are opened, leaves summed
//! exactly. The error decays like `(1/beta)^3` per node.
//!
//! ```
//! use glam::DVec3;
//! use oracle::winding::{FastWinding, WindingParams};
//!
//! // A tetrahedron, outward oriented.
//! let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
//! let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
//! let w = FastWinding::new(&p, &t, WindingParams::default());
//! assert!((w.winding_number(DVec3::splat(0.1)) - 1.0).abs() < 1e-9);
//! assert!(w.winding_number(DVec3::splat(5.0)).abs() < 1e-3);
//! ```

use std::f64::consts::PI;

use glam::DVec3;
use obvhs::bvh2::Bvh2;

/// Settings of the fast evaluation.
#[derive(Clone, Copy, Debug)]
pub struct WindingParams {
    /// A node is replaced by its expansion when the query is farther than
    /// `beta` times the node's radius from its centre. Larger is slower and more
    /// accurate; Barill et al. use 2, which keeps errors near 1e-3 of a full turn.
    pub beta: f64,
}

impl Default for WindingParams {
    fn default() -> Self {
        WindingParams { beta: 2.0 }
    }
}

impl WindingParams {
    /// Use this far-field threshold.
    pub fn with_beta(mut self, beta: f64) -> Self {
        self.beta = beta;
        self
    }
}

/// The far-field data of one BVH node: the dipole moments of its triangles
/// about `center`, up to second order.
#[derive(Clone, Copy, Debug, Default)]
struct Moments {
    /// Area-weighted centre of the node's triangles.
    center: DVec3,
    /// Radius of a ball around `center` holding every triangle of the node.
    radius: f64,
    /// Total area of the node's triangles (weights the parent's centre).
    area: f64,
    /// Σ area vectors `N_t` (order 0).
    n: DVec3,
    /// Σ `N_t ⊗ (c_t − center)`, row `i` = component `i` of `N` (order 1).
    m: [DVec3; 3],
    /// Σ `n̂_t,i ∫_t (x − center)(x − center)ᵀ dA` for each `i`, as the six
    /// entries xx, yy, zz, xy, xz, yz of the symmetric matrix (order 2).
    h: [[f64; 6]; 3],
}

/// Generalized winding numbers of one triangle soup (see the module docs).
#[derive(Clone)]
pub struct FastWinding {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    bvh: Bvh2,
    moments: Vec<Moments>,
    beta: f64,
}

pub use mesh::winding::triangle_winding;

/// The exact generalized winding number of the soup at `q`: the sum over all
/// triangles, O(n) per query. Reference for [`FastWinding`].
pub fn exact_winding_number(positions: &[DVec3], triangles: &[[u32; 3]], q: DVec3) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            triangle_winding(q, a, b, c)
        })
        .sum()
}

/// Index of the symmetric 3×3 entry `(j, k)` in the six-entry layout of [`Moments::h`].
#[inline]
fn sym(j: usize, k: usize) -> usize {
    match (j.min(k), j.max(k)) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) => 3,
        (0, 2) => 4,
        _ => 5,
    }
}

impl Moments {
    /// The moments of one triangle about `center`.
    fn add_triangle(&mut self, a: DVec3, b: DVec3, c: DVec3) {
        let normal = 0.5 * (b - a).cross(c - a);
        let area = normal.length();
        let centroid = (a + b + c) / 3.0;
        let d = centroid - self.center;
        self.n += normal;
        for i in 0..3 {
            self.m[i] += normal[i] * d;
        }
        if area > 0.0 {
            // ∫_t y yᵀ dA = A/12 (Σ_v y_v y_vᵀ + 9 ȳ ȳᵀ) with y = x − center.
            let ys = [a - self.center, b - self.center, c - self.center];
            let unit = normal / area;
            for j in 0..3 {
                for k in j..3 {
                    let s = ys.iter().map(|y| y[j] * y[k]).sum::<f64>() + 9.0 * d[j] * d[k];
                    let second = area / 12.0 * s;
                    for i in 0..3 {
                        self.h[i][sym(j, k)] += unit[i] * second;
                    }
                }
            }
        }
    }

    /// Adds `child`'s moments, shifted from its centre to `self.center`.
    fn add_child(&mut self, child: &Moments) {
        let delta = child.center - self.center;
        self.n += child.n;
        for i in 0..3 {
            self.m[i] += child.m[i] + child.n[i] * delta;
            for j in 0..3 {
                for k in j..3 {
                    // (x − p) = (x − p_c) + δ expands the second moment into the
                    // child's second moment, two first-moment terms and N δδᵀ.
                    self.h[i][sym(j, k)] += child.h[i][sym(j, k)]
                        + child.m[i][j] * delta[k]
                        + delta[j] * child.m[i][k]
                        + child.n[i] * delta[j] * delta[k];
                }
            }
        }
    }

    /// The expansion's winding number at `q` (order 0 + 1 + 2).
    #[inline]
    fn evaluate(&self, q: DVec3) -> f64 {
        let r = self.center - q;
        let r2 = r.length_squared();
        let inv = 1.0 / r2.sqrt();
        let inv3 = inv * inv * inv;
        let inv5 = inv3 * inv * inv;
        let inv7 = inv5 * inv * inv;
        // Order 0: the dipole N at the centre.
        let mut w = r.dot(self.n) * inv3;
        // Order 1: Σ_ij M_ij ∂_j f_i with ∂_j f_i = δ_ij/|r|³ − 3 r_i r_j/|r|⁵.
        let trace = self.m[0].x + self.m[1].y + self.m[2].z;
        let rmr = r.x * self.m[0].dot(r) + r.y * self.m[1].dot(r) + r.z * self.m[2].dot(r);
        w += trace * inv3 - 3.0 * rmr * inv5;
        // Order 2: ½ Σ_ijk H_ijk ∂_j∂_k f_i with
        // ∂_j∂_k f_i = −3(δ_ij r_k + δ_ik r_j + δ_jk r_i)/|r|⁵ + 15 r_i r_j r_k/|r|⁷.
        let mut hiik_rk = 0.0; // Σ_ik H_iik r_k
        let mut ri_hijj = 0.0; // Σ_i r_i tr(H_i)
        let mut hrrr = 0.0; // Σ_ijk H_ijk r_i r_j r_k
        for i in 0..3 {
            let h = &self.h[i];
            let hi_r = DVec3::new(
                h[0] * r.x + h[3] * r.y + h[4] * r.z,
                h[3] * r.x + h[1] * r.y + h[5] * r.z,
                h[4] * r.x + h[5] * r.y + h[2] * r.z,
            );
            hiik_rk += hi_r[i];
            ri_hijj += r[i] * (h[0] + h[1] + h[2]);
            hrrr += r[i] * r.dot(hi_r);
        }
        w += 0.5 * (-3.0 * (2.0 * hiik_rk + ri_hijj) * inv5 + 15.0 * hrrr * inv7);
        w / (4.0 * PI)
    }
}

impl FastWinding {
    /// Builds the hierarchy over `triangles` (indices into `positions`) on a
    /// BVH of its own (built as a mesh surface builds its own).
    pub fn new(positions: &[DVec3], triangles: &[[u32; 3]], params: WindingParams) -> Self {
        let mesh = mesh::TriMesh::new(positions.to_vec(), triangles.to_vec());
        let bvh = crate::mesh_surface::bvh::build_bvh(&mesh);
        Self::with_bvh(positions, triangles, bvh, params)
    }

    /// Builds the hierarchy on an existing BVH whose primitives are `triangles`
    /// (primitive `k` is triangle `k`), e.g. the one a mesh surface already has.
    pub fn with_bvh(
        positions: &[DVec3],
        triangles: &[[u32; 3]],
        bvh: Bvh2,
        params: WindingParams,
    ) -> Self {
        let mut w = FastWinding {
            positions: positions.to_vec(),
            triangles: triangles.to_vec(),
            moments: vec![Moments::default(); bvh.nodes.len()],
            bvh,
            beta: params.beta,
        };
        if !w.bvh.nodes.is_empty() && !w.triangles.is_empty() {
            w.compute_moments(0);
        }
        w
    }

    /// Number of triangles of the soup.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Fills the moments of the subtree at `node`, children first.
    fn compute_moments(&mut self, root: usize) {
        // Post-order without recursion: a BVH of a degenerate soup can be deep.
        let mut order = Vec::with_capacity(self.bvh.nodes.len());
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            order.push(n);
            let node = &self.bvh.nodes[n];
            if !node.is_leaf() {
                stack.push(node.first_index as usize);
                stack.push(node.first_index as usize + 1);
            }
        }
        for &n in order.iter().rev() {
            let node = self.bvh.nodes[n];
            let mut m = Moments::default();
            if node.is_leaf() {
                let range =
                    node.first_index as usize..(node.first_index + node.prim_count) as usize;
                let tris: Vec<[DVec3; 3]> = self.bvh.primitive_indices[range]
                    .iter()
                    .map(|&k| self.triangles[k as usize].map(|i| self.positions[i as usize]))
                    .collect();
                m.center = weighted_center(tris.iter().map(|t| {
                    let area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
                    ((t[0] + t[1] + t[2]) / 3.0, area)
                }))
                .unwrap_or_else(|| node_center(&node));
                for t in &tris {
                    m.add_triangle(t[0], t[1], t[2]);
                    m.area += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
                    for p in t {
                        m.radius = m.radius.max((*p - m.center).length());
                    }
                }
            } else {
                let (l, r) = (node.first_index as usize, node.first_index as usize + 1);
                let (ml, mr) = (self.moments[l], self.moments[r]);
                m.center =
                    weighted_center([(ml.center, ml.area), (mr.center, mr.area)].into_iter())
                        .unwrap_or_else(|| node_center(&node));
                m.area = ml.area + mr.area;
                m.add_child(&ml);
                m.add_child(&mr);
                m.radius = ((ml.center - m.center).length() + ml.radius)
                    .max((mr.center - m.center).length() + mr.radius);
            }
            self.moments[n] = m;
        }
    }

    /// The winding number at `q`: exact near the triangles, from the
    /// expansions of far nodes.
    pub fn winding_number(&self, q: DVec3) -> f64 {
        if self.triangles.is_empty() {
            return 0.0;
        }
        let mut w = 0.0;
        let mut stack: smallvec::SmallVec<[u32; 64]> = smallvec::SmallVec::new();
        stack.push(0);
        while let Some(n) = stack.pop() {
            let m = &self.moments[n as usize];
            if (m.center - q).length_squared() > (self.beta * m.radius).powi(2) {
                w += m.evaluate(q);
                continue;
            }
            let node = &self.bvh.nodes[n as usize];
            if node.is_leaf() {
                let range =
                    node.first_index as usize..(node.first_index + node.prim_count) as usize;
                for &k in &self.bvh.primitive_indices[range] {
                    let [a, b, c] = self.triangles[k as usize].map(|i| self.positions[i as usize]);
                    w += triangle_winding(q, a, b, c);
                }
            } else {
                stack.push(node.first_index);
                stack.push(node.first_index + 1);
            }
        }
        w
    }

    /// The exact winding number at `q` (all triangles summed).
    pub fn exact(&self, q: DVec3) -> f64 {
        exact_winding_number(&self.positions, &self.triangles, q)
    }
}

impl std::fmt::Debug for FastWinding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FastWinding")
            .field("triangles", &self.triangles.len())
            .field("nodes", &self.bvh.nodes.len())
            .field("beta", &self.beta)
            .finish()
    }
}

/// Area-weighted mean of points, `None` when the total area is zero.
fn weighted_center(items: impl Iterator<Item = (DVec3, f64)>) -> Option<DVec3> {
    let (mut sum, mut total) = (DVec3::ZERO, 0.0);
    for (p, a) in items {
        sum += a * p;
        total += a;
    }
    (total > 0.0).then(|| sum / total)
}

fn node_center(node: &obvhs::bvh2::Bvh2Node) -> DVec3 {
    0.5 * (node.aabb.min.as_dvec3() + node.aabb.max.as_dvec3())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of radius `r` around `c`, outward oriented.
    fn sphere(c: DVec3, r: f64, nu: u32, nv: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut p = vec![c + DVec3::Z * r, c - DVec3::Z * r];
        for i in 1..nv {
            let th = PI * i as f64 / nv as f64;
            for j in 0..nu {
                let ph = 2.0 * PI * j as f64 / nu as f64;
                p.push(c + r * DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
            }
        }
        let ring = |i: u32, j: u32| 2 + (i - 1) * nu + (j % nu);
        let mut t = Vec::new();
        for j in 0..nu {
            t.push([0, ring(1, j), ring(1, j + 1)]);
            t.push([1, ring(nv - 1, j + 1), ring(nv - 1, j)]);
        }
        for i in 1..nv - 1 {
            for j in 0..nu {
                t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        (p, t)
    }

    /// Deterministic points in a box.
    fn points(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<DVec3> {
        let mut rng = del3d::rng::SplitMix64::new(seed);
        let mut next = || lo + (hi - lo) * rng.next_f64();
        (0..n).map(|_| DVec3::new(next(), next(), next())).collect()
    }

    #[test]
    fn closed_sphere_is_one_inside_zero_outside() {
        let (p, t) = sphere(DVec3::ZERO, 1.0, 48, 24);
        let w = FastWinding::new(&p, &t, WindingParams::default());
        for q in points(300, -2.0, 2.0, 1) {
            let d = q.length();
            if (d - 1.0).abs() < 0.05 {
                continue; // the polygon is not the sphere near its surface
            }
            let expect = if d < 1.0 { 1.0 } else { 0.0 };
            assert!((w.exact(q) - expect).abs() < 1e-9, "exact at {q}");
            assert!((w.winding_number(q) - expect).abs() < 1e-2, "fast at {q}");
        }
    }

    #[test]
    fn fast_matches_exact_on_an_open_soup_near_and_far() {
        // Two overlapping spheres with a band of faces removed from one, one of
        // them translated: holes, overlaps, values between 0 and 2.
        let (mut p, mut t) = sphere(DVec3::ZERO, 1.0, 40, 20);
        t.retain(|f| f.iter().all(|&i| p[i as usize].z < 0.6));
        let (p2, t2) = sphere(DVec3::new(0.7, 0.2, 0.1), 0.8, 30, 16);
        let off = p.len() as u32;
        p.extend(p2);
        t.extend(t2.iter().map(|f| f.map(|i| i + off)));
        for beta in [2.0, 4.0] {
            let w = FastWinding::new(&p, &t, WindingParams::default().with_beta(beta));
            let mut worst: f64 = 0.0;
            for q in points(400, -3.0, 3.0, 7)
                .into_iter()
                .chain(points(100, -30.0, 30.0, 8))
            {
                worst = worst.max((w.winding_number(q) - w.exact(q)).abs());
            }
            // The second-order expansion's error shrinks like beta^-3.
            let bound = 5e-3 * (2.0 / beta).powi(3);
            assert!(
                worst < bound,
                "beta {beta}: worst error {worst} over bound {bound}"
            );
        }
    }

    #[test]
    fn moments_are_exact_for_a_single_far_node() {
        // With everything in one leaf, evaluating the root's expansion far away
        // must agree with the exact sum to the expansion's order (r^-4 terms).
        let (p, t) = sphere(DVec3::new(0.3, -0.2, 0.5), 0.5, 12, 6);
        let mut half = t.clone();
        half.truncate(t.len() / 2); // open, so the dipole field is not zero
        let w = FastWinding::new(&p, &half, WindingParams::default());
        let m = &w.moments[0];
        for q in [DVec3::new(20.0, 3.0, -4.0), DVec3::new(-7.0, 15.0, 2.0)] {
            let exact = w.exact(q);
            let err = (m.evaluate(q) - exact).abs();
            assert!(err < 2e-4 * exact.abs().max(1e-6), "err {err} of {exact}");
        }
    }

    #[test]
    fn flipped_duplicate_faces_cancel() {
        let (p, t) = sphere(DVec3::ZERO, 1.0, 24, 12);
        let mut soup = t.clone();
        soup.extend(t.iter().take(40).map(|f| [f[0], f[2], f[1]]));
        soup.extend(t.iter().take(40));
        let w = FastWinding::new(&p, &soup, WindingParams::default());
        assert!((w.winding_number(DVec3::new(0.1, 0.2, -0.1)) - 1.0).abs() < 1e-2);
    }

    #[test]
    fn empty_soup_is_zero() {
        let w = FastWinding::new(&[], &[], WindingParams::default());
        assert_eq!(w.winding_number(DVec3::ONE), 0.0);
    }
}
