//! Where an expression's functions stop being smooth, and whether a box can reach such a
//! place: the local form of [`super::Expr::has_singular_functions`].
//!
//! A cone point of the surface (the apex of `sqrt(x^2 + y^2) - (1 - z)`) needs a function
//! evaluated where it has an infinite slope, a pole or a jump: `sqrt` at 0, a quotient at a
//! zero denominator, `floor` at an integer. Over a box where the interval ranges of every such
//! function's arguments keep away from those places, the field is smooth off its kinks and
//! the box holds no cone point; the cone-point search skips it. Intervals enclose the
//! arguments, so a box is skipped only when it cannot reach such a place.

use std::f64::consts::{FRAC_PI_2, PI};

use super::compile::Op;
use super::interval::{Shape, ValueRange};

/// Where a function is not smooth.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(super) enum Singular {
    /// Nowhere it is defined (`exp`, `sin`).
    Never,
    /// At the finite ends of its domain, the interval shape's (`sqrt` and `ln` at 0, `asin`
    /// and `acos` at ±1): an infinite slope.
    DomainEnds,
    /// At zero (`cbrt`'s infinite slope, `sign`'s jump).
    Zero,
    /// At the integers (`floor`, `ceil`).
    Integers,
    /// At the integers plus one half (`round`).
    HalfIntegers,
    /// At π/2 + kπ (`tan`'s poles).
    TanPoles,
    /// Two arguments: where both are zero (`hypot`).
    BothZero,
    /// Two arguments: where the first is zero and the second not positive (`atan2(y, x)`:
    /// its jump across the negative x axis, and the origin).
    Atan2,
    /// Possibly anywhere (`mod`).
    Anywhere,
}

impl Singular {
    /// Whether a one-argument function of this kind and interval `shape` may be evaluated at
    /// a place where it is not smooth, for an argument in `x`.
    fn reached_by(self, shape: Shape, x: ValueRange) -> bool {
        if self == Singular::Never {
            return false;
        }
        if x.maybe_nan || !(x.lo.is_finite() && x.hi.is_finite()) {
            return true;
        }
        match self {
            Singular::Never => false,
            Singular::DomainEnds => match shape {
                Shape::Increasing(d0, d1) | Shape::Decreasing(d0, d1) => {
                    (d0.is_finite() && x.lo <= d0) || (d1.is_finite() && x.hi >= d1)
                }
                _ => true,
            },
            Singular::Zero => x.lo <= 0.0 && x.hi >= 0.0,
            Singular::Integers => x.lo.ceil() <= x.hi,
            Singular::HalfIntegers => (x.lo - 0.5).ceil() <= x.hi - 0.5,
            Singular::TanPoles => {
                // Poles k = (v − π/2)/π, with room for the rounding of the division.
                let k = |v: f64| (v - FRAC_PI_2) / PI;
                (k(x.lo) - 1e-9).ceil() <= k(x.hi) + 1e-9
            }
            Singular::BothZero | Singular::Atan2 | Singular::Anywhere => true,
        }
    }

    /// Whether a two-argument function of this kind may be evaluated where it is not smooth,
    /// for arguments in `a` and `b`.
    fn reached_by_pair(self, a: ValueRange, b: ValueRange) -> bool {
        if self == Singular::Never {
            return false;
        }
        if a.maybe_nan || b.maybe_nan {
            return true;
        }
        match self {
            Singular::BothZero => a.contains_zero() && b.contains_zero(),
            Singular::Atan2 => a.contains_zero() && b.lo <= 0.0,
            _ => true,
        }
    }
}

/// Whether `op`, applied to the top of `stack` (its arguments' ranges over a box), may be
/// evaluated at a place where it is not smooth.
pub(super) fn op_may_break(op: &Op, stack: &[ValueRange]) -> bool {
    let n = stack.len();
    let pair = || (stack[n - 2], stack[n - 1]);
    match *op {
        Op::F1(_, shape, singular) => singular.reached_by(shape, stack[n - 1]),
        Op::F2(_, singular) => {
            let (a, b) = pair();
            singular.reached_by_pair(a, b)
        }
        // A pole where the denominator is zero.
        Op::Div => {
            let (_, b) = pair();
            b.maybe_nan || b.contains_zero()
        }
        Op::PowI(p) if p < 0 => {
            let x = stack[n - 1];
            x.maybe_nan || x.contains_zero()
        }
        Op::Pow => {
            let (a, b) = pair();
            // A constant exponent that is a whole number ≥ 0 makes a polynomial; any other
            // power is smooth only for a positive base.
            let polynomial = b.lo == b.hi && b.lo >= 0.0 && b.lo.fract() == 0.0;
            !polynomial && (a.maybe_nan || b.maybe_nan || a.lo <= 0.0)
        }
        // A jump wherever the quotient crosses an integer.
        Op::Rem => true,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::super::Expr;
    use crate::surface::Aabb;
    use glam::DVec3;

    /// Whether `src` may be singular over the box from `lo` to `hi`.
    fn reaches(src: &str, lo: [f64; 3], hi: [f64; 3]) -> bool {
        let e = Expr::parse(src).unwrap();
        e.may_be_singular(&Aabb::new(DVec3::from(lo), DVec3::from(hi)))
    }

    #[test]
    fn boxes_away_from_where_functions_break_are_smooth() {
        let cone = "sqrt(x^2 + y^2) - (1 - z)";
        assert!(reaches(cone, [-0.1, -0.1, 0.9], [0.1, 0.1, 1.1]));
        assert!(
            reaches(cone, [0.0, 0.0, 0.9], [0.1, 0.1, 1.1]),
            "the axis on a face"
        );
        assert!(!reaches(cone, [0.01, -0.1, 0.0], [0.1, 0.1, 1.1]));
        // A bumpy sphere: sqrt's argument is near 1 on the surface.
        let bumpy = "sqrt(x^2 + y^2 + z^2) - 1 + 0.02 * sin(40*x) * sin(40*y) * sin(40*z)";
        assert!(!reaches(bumpy, [0.9, -0.05, -0.05], [1.0, 0.05, 0.05]));
        assert!(reaches(bumpy, [-0.05, -0.05, -0.05], [0.05, 0.05, 0.05]));
        // Expressions of smooth functions and kinks never are.
        assert!(!reaches(
            "max(abs(x), abs(y), abs(z)) - 1 + sin(x)",
            [-2.0; 3],
            [2.0; 3]
        ));
        for (src, smooth, singular) in [
            (
                "floor(x) + y",
                ([0.2, 0.0, 0.0], [0.8, 1.0, 1.0]),
                ([0.8, 0.0, 0.0], [1.2, 1.0, 1.0]),
            ),
            (
                "round(x) + y",
                ([0.6, 0.0, 0.0], [1.4, 1.0, 1.0]),
                ([0.4, 0.0, 0.0], [0.6, 1.0, 1.0]),
            ),
            (
                "tan(x) - y",
                ([-1.5, 0.0, 0.0], [1.5, 1.0, 1.0]),
                ([1.5, 0.0, 0.0], [1.6, 1.0, 1.0]),
            ),
            (
                "x / (y - 0.3) - z",
                ([0.0, 0.4, 0.0], [1.0, 1.0, 1.0]),
                ([0.0, 0.2, 0.0], [1.0, 0.4, 1.0]),
            ),
            (
                "pow(x, 1.5) - y",
                ([0.1, 0.0, 0.0], [1.0, 1.0, 1.0]),
                ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]),
            ),
            (
                "asin(x) - y",
                ([-0.9, 0.0, 0.0], [0.9, 1.0, 1.0]),
                ([0.9, 0.0, 0.0], [1.1, 1.0, 1.0]),
            ),
            (
                "atan2(y, x) - z",
                ([0.1, -1.0, 0.0], [1.0, 1.0, 1.0]),
                ([-1.0, -0.1, 0.0], [-0.5, 0.1, 1.0]),
            ),
            (
                "hypot(x, y) - z",
                ([0.1, -1.0, 0.0], [1.0, 1.0, 1.0]),
                ([-0.1, -0.1, 0.0], [0.1, 0.1, 1.0]),
            ),
            (
                "cbrt(x) + y^-2 - z",
                ([0.1, 0.1, 0.0], [1.0, 1.0, 1.0]),
                ([0.1, -0.1, 0.0], [1.0, 0.1, 1.0]),
            ),
        ] {
            assert!(!reaches(src, smooth.0, smooth.1), "{src} over {smooth:?}");
            assert!(
                reaches(src, singular.0, singular.1),
                "{src} over {singular:?}"
            );
        }
        // A whole-number exponent makes a polynomial; `%` may jump anywhere.
        assert!(!reaches("pow(x, 2) + pow(y, 3) - z", [-1.0; 3], [1.0; 3]));
        assert!(reaches("x % 0.3 - y", [0.01, 0.0, 0.0], [0.02, 1.0, 1.0]));
    }
}
