//! Seed points on every component: a grid over the bbox, Lipschitz (and, where the field
//! declares one, range) culling, refinement of undecided cells, clustering of surface cells,
//! one exact point per cluster.

use glam::DVec3;
use rayon::prelude::*;

use super::roots::refine_root;
use super::{inside, ImplicitSurface};
use crate::surface::Aabb;
use crate::trimesh::UnionFind;

/// A grid edge with a sign change: its two ends and their values.
type Edge = (DVec3, f64, DVec3, f64);

fn corner_offset(c: usize) -> DVec3 {
    DVec3::new((c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64)
}

/// A sign-change edge of the cube with corner values `v` (corner c at lo + bits(c)·size).
fn sign_change_edge(lo: DVec3, size: DVec3, v: &[f64; 8]) -> Option<Edge> {
    for c in 0..8 {
        for bit in [1usize, 2, 4] {
            if c & bit == 0 {
                let e = c | bit;
                if inside(v[c]) != inside(v[e]) && v[c].is_finite() && v[e].is_finite() {
                    return Some((
                        lo + corner_offset(c) * size,
                        v[c],
                        lo + corner_offset(e) * size,
                        v[e],
                    ));
                }
            }
        }
    }
    None
}

/// Whether a box (corner values `v`, half diagonal `hd`) provably holds no surface.
fn culled(s: &ImplicitSurface, lo: DVec3, size: DVec3, v: &[f64]) -> bool {
    let min_abs = v.iter().fold(f64::INFINITY, |m, x| m.min(x.abs()));
    let hd = 0.5 * size.length();
    let b = Aabb::new(lo, lo + size);
    let bound = s.lipschitz_bound(&b);
    // Every point of the box is within hd of a corner.
    !(min_abs <= bound * hd * (1.0 + 1e-12)) || s.one_side_over(&b)
}

/// Refines an undecided cell `levels` times (octree), returning a sign-change edge if found.
fn subdivide(
    s: &ImplicitSurface,
    lo: DVec3,
    size: DVec3,
    v: &[f64; 8],
    levels: u32,
) -> Option<Edge> {
    if levels == 0 {
        return None;
    }
    let half = 0.5 * size;
    let mut grid = [0.0f64; 27];
    // The 19 new points of the 3×3×3 grid in one batch.
    let (mut fresh, mut slots) = (Vec::with_capacity(19), Vec::with_capacity(19));
    for (c, g) in grid.iter_mut().enumerate() {
        let (a, b, e) = (c % 3, (c / 3) % 3, c / 9);
        if a != 1 && b != 1 && e != 1 {
            *g = v[(a / 2) | ((b / 2) << 1) | ((e / 2) << 2)];
        } else {
            fresh.push(lo + DVec3::new(a as f64, b as f64, e as f64) * half);
            slots.push(c);
        }
    }
    let mut values = vec![0.0; fresh.len()];
    s.values(&fresh, &mut values);
    for (&c, &f) in slots.iter().zip(&values) {
        grid[c] = f;
    }
    let mut undecided = Vec::new();
    for child in 0..8 {
        let off = corner_offset(child);
        let clo = lo + off * half;
        let mut cv = [0.0f64; 8];
        for (c, slot) in cv.iter_mut().enumerate() {
            let a = (child & 1) + (c & 1);
            let b = ((child >> 1) & 1) + ((c >> 1) & 1);
            let e = ((child >> 2) & 1) + ((c >> 2) & 1);
            *slot = grid[a + 3 * b + 9 * e];
        }
        if let Some(edge) = sign_change_edge(clo, half, &cv) {
            return Some(edge);
        }
        if levels > 1 && !culled(s, clo, half, &cv) {
            undecided.push((clo, cv));
        }
    }
    undecided
        .into_iter()
        .find_map(|(clo, cv)| subdivide(s, clo, half, &cv, levels - 1))
}

pub(crate) fn seed_points(s: &ImplicitSurface, resolution: usize, levels: u32) -> Vec<DVec3> {
    let b = s.query_box();
    let ext = b.max - b.min;
    let longest = ext.max_element();
    if !(longest > 0.0) || !longest.is_finite() || !b.min.is_finite() {
        return Vec::new();
    }
    let res = resolution.clamp(1, 1024);
    let h = longest / res as f64;
    let n = [0, 1, 2].map(|k| ((ext[k] / h).ceil() as usize).clamp(1, 1024));
    let cell = DVec3::new(
        ext.x / n[0] as f64,
        ext.y / n[1] as f64,
        ext.z / n[2] as f64,
    );
    let m = [n[0] + 1, n[1] + 1, n[2] + 1];
    let node =
        |i: usize, j: usize, k: usize| b.min + DVec3::new(i as f64, j as f64, k as f64) * cell;
    let nodes: Vec<DVec3> = (0..m[0] * m[1] * m[2])
        .map(|idx| node(idx % m[0], (idx / m[0]) % m[1], idx / (m[0] * m[1])))
        .collect();
    let mut values = vec![0.0; nodes.len()];
    s.values(&nodes, &mut values);
    drop(nodes);
    let val = |i: usize, j: usize, k: usize| values[i + m[0] * (j + m[1] * k)];
    let corners = |i: usize, j: usize, k: usize| {
        let mut v = [0.0; 8];
        for (c, slot) in v.iter_mut().enumerate() {
            *slot = val(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        v
    };

    let num_cells = n[0] * n[1] * n[2];
    let split = |c: usize| (c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1]));
    let mut edges: Vec<Option<Edge>> = (0..num_cells)
        .into_par_iter()
        .with_min_len(256)
        .map(|c| {
            let (i, j, k) = split(c);
            sign_change_edge(node(i, j, k), cell, &corners(i, j, k))
        })
        .collect();
    // Undecided cells are refined only away from sign-change cells: next to one, a
    // sub-cell component would share its cluster (and seed) anyway, and these cells are
    // the bulk of the undecided ones.
    let near_sign_change = |i: usize, j: usize, k: usize| {
        for dk in k.saturating_sub(1)..(k + 2).min(n[2]) {
            for dj in j.saturating_sub(1)..(j + 2).min(n[1]) {
                for di in i.saturating_sub(1)..(i + 2).min(n[0]) {
                    if edges[di + n[0] * (dj + n[1] * dk)].is_some() {
                        return true;
                    }
                }
            }
        }
        false
    };
    let hidden: Vec<(usize, Edge)> = (0..num_cells)
        .into_par_iter()
        .with_min_len(256)
        .filter_map(|c| {
            let (i, j, k) = split(c);
            if levels == 0 || near_sign_change(i, j, k) {
                return None;
            }
            let v = corners(i, j, k);
            let lo = node(i, j, k);
            if culled(s, lo, cell, &v) {
                return None;
            }
            subdivide(s, lo, cell, &v, levels).map(|e| (c, e))
        })
        .collect();
    let mut is_hidden = vec![false; num_cells];
    for (c, e) in hidden {
        edges[c] = Some(e);
        is_hidden[c] = true;
    }

    // Cluster surface cells through shared faces the surface crosses: faces whose corners
    // differ in sign. A face that merely may hold surface (not culled) joins only hidden
    // cells, which have no sign change at their corners at all; between grid cells it would
    // join two components a cell or so apart (specks of a cloud), and one of them would get
    // no seed. A component that crosses a face between its corners only gets two seeds,
    // which costs a few initial points.
    let mut uf = UnionFind::new(num_cells);
    let cid = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let c = cid(i, j, k);
                if edges[c].is_none() {
                    continue;
                }
                let v = corners(i, j, k);
                for axis in 0..3 {
                    let (ni, nj, nk) = match axis {
                        0 => (i + 1, j, k),
                        1 => (i, j + 1, k),
                        _ => (i, j, k + 1),
                    };
                    if ni >= n[0] || nj >= n[1] || nk >= n[2] {
                        continue;
                    }
                    let nc = cid(ni, nj, nk);
                    if edges[nc].is_none() {
                        continue;
                    }
                    // The shared face: corners with bit `axis` set.
                    let bit = 1 << axis;
                    let fv: Vec<f64> = (0..8).filter(|c| c & bit != 0).map(|c| v[c]).collect();
                    let mixed = fv.iter().any(|&x| inside(x)) && fv.iter().any(|&x| !inside(x));
                    let mut fsize = cell;
                    fsize[axis] = 0.0;
                    let flo = node(i, j, k) + {
                        let mut o = DVec3::ZERO;
                        o[axis] = cell[axis];
                        o
                    };
                    let both_hidden = is_hidden[c] && is_hidden[nc];
                    if mixed || (both_hidden && !culled(s, flo, fsize, &fv)) {
                        uf.union(c as u32, nc as u32);
                    }
                }
            }
        }
    }
    let tol = s.root_tol();
    let mut taken = vec![false; num_cells];
    let mut seeds = Vec::new();
    for (c, e) in edges.iter().enumerate() {
        let Some((pa, fa, pb, fb)) = *e else { continue };
        let r = uf.find(c as u32) as usize;
        if taken[r] {
            continue;
        }
        taken[r] = true;
        let d = pb - pa;
        let len = d.length();
        let g = |t: f64| s.value(pa + t * d);
        let t = refine_root(&g, 0.0, fa, 1.0, fb, (tol / len).max(f64::EPSILON));
        seeds.push(pa + t * d);
    }
    seeds
}
