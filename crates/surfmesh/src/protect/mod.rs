//! Sharp-feature protection: weighted points ("protecting balls") on corners and along
//! feature curves, inserted before the surface is refined, so that every feature curve comes
//! out as a chain of mesh edges and every corner as a mesh vertex.
//!
//! A ball `B(c, r)` is the weighted point `(c, r²)` of the power (regular) Delaunay
//! triangulation. Surface refinement inserts points of weight 0 at surface Delaunay ball
//! centers whose power distance to the facet's vertices is positive, hence outside every
//! protecting ball: refinement never eats into a ball, and consecutive balls, which overlap,
//! stay joined by a restricted Delaunay edge along their curve (DelPSC, Cheng, Dey & Levine
//! 2007; Dey & Levine 2009; CGAL Mesh_3's protecting balls).

mod cone_tips;
mod grid;
mod placement;
mod run;
mod thickness;

use glam::DVec3;

pub(crate) use cone_tips::cone_tip_caps;
pub(crate) use placement::place_balls;
pub(crate) use run::{balls_to_shrink, describe, insert_balls};
pub(crate) use thickness::thickness_caps;

use self::grid::PointGrid;

/// What a protecting ball sits on.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum BallKind {
    /// A corner.
    Corner,
    /// An interior point of curve `k`.
    Curve(u32),
}

/// One protecting ball.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Ball {
    /// Center, on the feature.
    pub center: DVec3,
    /// Radius (the weight is its square).
    pub radius: f64,
    /// Corner or curve ball.
    pub kind: BallKind,
}

/// The balls of one feature curve, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Chain {
    /// Ball indices in curve order (an open curve starts and ends with its corner balls).
    pub balls: Vec<u32>,
    /// Whether the last ball is followed by the first.
    pub closed: bool,
    /// The curve, densely sampled (closed curves repeat their first sample at the end).
    pub samples: Vec<DVec3>,
    /// Arc length at each sample.
    pub sample_arc: Vec<f64>,
    /// Arc length of each ball's center.
    pub ball_arc: Vec<f64>,
}

impl Chain {
    /// Consecutive ball pairs (with the closing pair of a closed chain).
    pub fn links(&self) -> impl Iterator<Item = (usize, [u32; 2])> + '_ {
        let n = self.balls.len();
        let m = if self.closed { n } else { n.saturating_sub(1) };
        (0..m).map(move |i| (i, [self.balls[i], self.balls[(i + 1) % n]]))
    }

    /// The curve samples strictly between link `i`'s two centers.
    fn arc_samples(&self, i: usize) -> impl Iterator<Item = DVec3> + '_ {
        let n = self.ball_arc.len();
        let t0 = self.ball_arc[i];
        let t1 = if i + 1 < n {
            self.ball_arc[i + 1]
        } else {
            // The closing link of a closed curve runs to the end of the arc.
            *self.sample_arc.last().unwrap_or(&t0)
        };
        self.samples
            .iter()
            .zip(&self.sample_arc)
            .filter(move |(_, &t)| t > t0 && t < t1)
            .map(|(p, _)| *p)
    }
}

/// All protecting balls and the curves they protect.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Protection {
    /// The balls; corner balls first, in the order of [`mesh::Features::corners`].
    pub balls: Vec<Ball>,
    /// One chain per feature curve.
    pub chains: Vec<Chain>,
    /// Ball conditions placement left broken ([`Protection::check`] of the final placement).
    pub unmet: usize,
    /// Feature curves left unprotected: their balls could not meet the conditions at the
    /// minimum radius.
    pub curves_dropped: usize,
}

/// A broken ball condition (see [`placement`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BallViolation {
    /// Consecutive balls do not overlap, or their curve leaves their union.
    Gap { chain: usize, link: usize },
    /// A ball hides another ball's weighted point (its center is closer in power distance to
    /// the first ball than to its own).
    Hides { ball: u32, hidden: u32 },
    /// Two balls that must be disjoint meet.
    Overlap { a: u32, b: u32 },
}

impl Protection {
    /// The largest ball radius.
    pub fn max_radius(&self) -> f64 {
        self.balls.iter().map(|b| b.radius).fold(0.0, f64::max)
    }

    /// Which balls may meet: consecutive ones, and neighbours of one corner ball.
    fn may_meet(&self) -> std::collections::HashSet<[u32; 2]> {
        let mut pairs = std::collections::HashSet::new();
        let mut corner_neighbours: Vec<Vec<u32>> = vec![Vec::new(); self.balls.len()];
        for chain in &self.chains {
            for (_, [a, b]) in chain.links() {
                pairs.insert([a.min(b), a.max(b)]);
                for (c, o) in [(a, b), (b, a)] {
                    if self.balls[c as usize].kind == BallKind::Corner {
                        corner_neighbours[c as usize].push(o);
                    }
                }
            }
        }
        for list in corner_neighbours {
            for &a in &list {
                for &b in &list {
                    pairs.insert([a.min(b), a.max(b)]);
                }
            }
        }
        pairs
    }

    /// Every broken ball condition (empty when the protection is valid).
    pub fn check(&self) -> Vec<BallViolation> {
        let mut out = Vec::new();
        for (ci, chain) in self.chains.iter().enumerate() {
            for (i, [a, b]) in chain.links() {
                let (ba, bb) = (&self.balls[a as usize], &self.balls[b as usize]);
                let d = ba.center.distance(bb.center);
                let covered = chain.arc_samples(i).all(|p| {
                    p.distance(ba.center) < ba.radius || p.distance(bb.center) < bb.radius
                });
                if ba.radius + bb.radius <= d || !covered {
                    out.push(BallViolation::Gap { chain: ci, link: i });
                }
            }
        }
        let reach = 2.0 * self.max_radius();
        let mut grid = PointGrid::new(reach.max(f64::MIN_POSITIVE));
        for (i, b) in self.balls.iter().enumerate() {
            grid.insert(b.center, i as u32, 0.0);
        }
        let may_meet = self.may_meet();
        let mut near = Vec::new();
        for (i, b) in self.balls.iter().enumerate() {
            grid.within(b.center, reach, &mut near);
            for &(q, j, _) in &near {
                let i = i as u32;
                if j == i {
                    continue;
                }
                let d = b.center.distance(q);
                let other = &self.balls[j as usize];
                if placement::hides(d, b.radius, other.radius, 1.0) {
                    out.push(BallViolation::Hides { ball: i, hidden: j });
                }
                if i < j && d < b.radius + other.radius && !may_meet.contains(&[i, j]) {
                    out.push(BallViolation::Overlap { a: i, b: j });
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
