//! What the crease finders of implicit surfaces share (an SDF tree's in
//! [`super::sdf_features`], an expression's in [`super::expr_features`]): a tracer of the
//! curve where two smooth sheets meet, the cutting of traced curves to where they are creases,
//! and the assembly of the kept pieces into [`mesh::Features`].
//!
//! Both finders work the same way: the surface is split into smooth *sheets* (an SDF
//! primitive's face planes, an expression's smooth pieces), each with a smooth function that
//! extends beyond the region where it is the surface; two sheets' crossing is traced on those
//! extensions, where Newton's projection converges quadratically and the tangent is
//! continuous, and then cut to where the crossing is a crease of the whole surface, which
//! only the finder knows how to test.

mod assemble;
mod cut;
mod grid;
mod trace;

use glam::DVec3;

pub(super) use assemble::assemble;
pub(super) use cut::{cut_to, Keep};
pub(super) use grid::Grid;
pub(super) use trace::{near_polyline, newton2, trace};

/// A kept part of a candidate curve.
#[derive(Clone, Debug)]
pub(super) struct Piece {
    /// Points on the curve, in order (a closed curve does not repeat its first point).
    pub points: Vec<DVec3>,
    /// Whether the last point joins the first.
    pub closed: bool,
}

/// Two smooth sheets: functions whose zero sets cross along a candidate crease. Values are
/// lengths (a signed distance, or a value divided by its gradient's norm), so tolerances are
/// fractions of the bbox diagonal.
pub(super) trait TwoSheets {
    /// The two functions' values at `x`.
    fn values(&self, x: DVec3) -> [f64; 2];
    /// Their gradients at `x`.
    fn gradients(&self, x: DVec3) -> [DVec3; 2];
    /// Both at once (where that is cheaper than apart).
    fn values_and_gradients(&self, x: DVec3) -> ([f64; 2], [DVec3; 2]) {
        (self.values(x), self.gradients(x))
    }
}
