//! Interval evaluation of the bytecode: an enclosure of an expression's values over a box.
//!
//! The root finder culls a piece of a segment when no crossing can lie in it. Its Lipschitz
//! test (`|f(t0)| + |f(t1)| > L·ℓ`) fails wherever f is flat near its zeros: on
//! `(x²+y²+z²−1)³` the values next to the sphere are the cube of the distance while the
//! bound stays that of a whole grid cell, so every query split its pieces next to each
//! crossing down to the minimum interval (9 s for a sphere of 1017 vertices). The range
//! of f over a piece's box decides those pieces at once: `(r²−1)³` over a box at distance
//! δ from the sphere and narrower than δ is the cube of a range that excludes 0.
//!
//! Natural interval extension, op by op, each result widened outward by a few ulps so
//! that rounding cannot shrink it below the true range. Where an operation can be
//! undefined on part of its input (`sqrt` of a negative, `0/0`, `ln` of zero or less) the
//! range says it may be NaN; operations without a tight extension here (`%`, a power
//! with a variable exponent, two-argument functions) give the whole real line.

use glam::DVec3;

use super::compile::Op;

/// An enclosure of a function's values over a region: every value that is a number lies in
/// `[lo, hi]`; `maybe_nan` when some value may not be one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValueRange {
    /// Lower end (may be −∞).
    pub lo: f64,
    /// Upper end (may be +∞).
    pub hi: f64,
    /// Whether the function may be NaN somewhere in the region.
    pub maybe_nan: bool,
}

impl ValueRange {
    /// The whole real line, NaN possible: nothing known.
    pub const UNKNOWN: ValueRange = ValueRange {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        maybe_nan: true,
    };

    fn point(v: f64) -> ValueRange {
        if v.is_nan() {
            return ValueRange::UNKNOWN;
        }
        ValueRange {
            lo: v,
            hi: v,
            maybe_nan: false,
        }
    }

    /// `[lo, hi]` widened outward by a few ulps; a NaN end (∞ − ∞, 0·∞) is unbounded.
    fn new(lo: f64, hi: f64, maybe_nan: bool) -> ValueRange {
        let (lo, hi) = (
            if lo.is_nan() { f64::NEG_INFINITY } else { lo },
            if hi.is_nan() { f64::INFINITY } else { hi },
        );
        ValueRange {
            lo: down(lo),
            hi: up(hi),
            maybe_nan,
        }
    }

    /// `self` with its lower end raised to 0: for a result that cannot be negative (a
    /// square, a sum of such), whose widened lower end may have gone just below 0, where a
    /// `sqrt` would then count it as outside its domain.
    fn non_negative(self) -> ValueRange {
        ValueRange {
            lo: self.lo.max(0.0),
            ..self
        }
    }

    pub(super) fn contains_zero(&self) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0
    }

    fn nan(&self, other: &ValueRange) -> bool {
        self.maybe_nan || other.maybe_nan
    }
}

/// Relative widening per operation (about 4.5 ulps).
const WIDEN: f64 = 1e-15;

fn down(v: f64) -> f64 {
    if v.is_finite() {
        v - v.abs() * WIDEN - f64::MIN_POSITIVE
    } else {
        v
    }
}

fn up(v: f64) -> f64 {
    if v.is_finite() {
        v + v.abs() * WIDEN + f64::MIN_POSITIVE
    } else {
        v
    }
}

/// How a one-argument function maps an interval (see [`super::parser`]'s table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Shape {
    /// Non-decreasing on its domain `[.0, .1]`, NaN outside it.
    Increasing(f64, f64),
    /// Non-increasing on its domain, NaN outside it.
    Decreasing(f64, f64),
    Sin,
    Cos,
    Tan,
    /// Even, increasing for positive arguments.
    Cosh,
}

/// The range of the one-argument function `f` of shape `shape` over `x`.
fn range_f1(f: fn(f64) -> f64, shape: Shape, x: ValueRange) -> ValueRange {
    match shape {
        Shape::Increasing(d0, d1) | Shape::Decreasing(d0, d1) => {
            let (lo, hi) = (x.lo.max(d0), x.hi.min(d1));
            let outside = x.lo < d0 || x.hi > d1;
            if lo > hi {
                return ValueRange::UNKNOWN;
            }
            let (a, b) = (f(lo), f(hi));
            let (a, b) = if matches!(shape, Shape::Increasing(..)) {
                (a, b)
            } else {
                (b, a)
            };
            ValueRange::new(a, b, x.maybe_nan || outside || a.is_nan() || b.is_nan())
        }
        Shape::Sin | Shape::Cos => {
            if !(x.lo.is_finite() && x.hi.is_finite()) || x.hi - x.lo >= std::f64::consts::TAU {
                return ValueRange::new(-1.0, 1.0, x.maybe_nan);
            }
            // sin's maxima are at π/2 + 2πk, its minima at −π/2 + 2πk; cos is sin shifted.
            let shift = if shape == Shape::Cos {
                std::f64::consts::FRAC_PI_2
            } else {
                0.0
            };
            let (lo, hi) = (x.lo + shift, x.hi + shift);
            let has = |at: f64| {
                let k = ((lo - at) / std::f64::consts::TAU).ceil();
                at + k * std::f64::consts::TAU <= hi
            };
            let (a, b) = (f(x.lo), f(x.hi));
            let top = if has(std::f64::consts::FRAC_PI_2) {
                1.0
            } else {
                a.max(b)
            };
            let bottom = if has(-std::f64::consts::FRAC_PI_2) {
                -1.0
            } else {
                a.min(b)
            };
            // The shift and the period rounding are not exact: near an extremum take it.
            ValueRange::new(bottom, top, x.maybe_nan)
        }
        Shape::Tan => {
            // Increasing between poles at π/2 + πk: tight when no pole is inside.
            let pole = |v: f64| ((v - std::f64::consts::FRAC_PI_2) / std::f64::consts::PI).floor();
            if x.lo.is_finite() && x.hi.is_finite() && pole(x.lo) == pole(x.hi) {
                ValueRange::new(f(x.lo), f(x.hi), x.maybe_nan)
            } else {
                ValueRange::UNKNOWN
            }
        }
        Shape::Cosh => {
            let (a, b) = (f(x.lo), f(x.hi));
            let bottom = if x.contains_zero() { 1.0 } else { a.min(b) };
            ValueRange::new(bottom, a.max(b), x.maybe_nan)
        }
    }
}

fn mul(a: ValueRange, b: ValueRange) -> ValueRange {
    let p = [a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi];
    // 0·∞ is NaN: the product of a zero and an unbounded end is unbounded here.
    if p.iter().any(|v| v.is_nan()) {
        return ValueRange {
            maybe_nan: a.nan(&b),
            ..ValueRange::UNKNOWN
        };
    }
    let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    ValueRange::new(lo, hi, a.nan(&b))
}

fn div(a: ValueRange, b: ValueRange) -> ValueRange {
    if b.contains_zero() {
        // 1/b is unbounded, and 0/0 may be NaN.
        return ValueRange::UNKNOWN;
    }
    let inv = ValueRange::new(1.0 / b.hi, 1.0 / b.lo, b.maybe_nan);
    mul(a, inv)
}

/// `x^n` for an integer `n`.
fn powi(x: ValueRange, n: i32) -> ValueRange {
    if n == 0 {
        return ValueRange::new(1.0, 1.0, x.maybe_nan);
    }
    if n < 0 {
        return div(ValueRange::point(1.0), powi(x, -n));
    }
    let p = |v: f64| v.powi(n);
    if n % 2 == 1 {
        ValueRange::new(p(x.lo), p(x.hi), x.maybe_nan)
    } else if x.contains_zero() {
        ValueRange::new(0.0, p(x.lo).max(p(x.hi)), x.maybe_nan).non_negative()
    } else {
        let (a, b) = (p(x.lo), p(x.hi));
        ValueRange::new(a.min(b), a.max(b), x.maybe_nan).non_negative()
    }
}

/// `a^b` (`f64::powf`) for a constant exponent `b`; unknown otherwise, and for a negative
/// base with an integer exponent (a constant one of at most 64 is compiled to a product).
fn pow(a: ValueRange, b: ValueRange) -> ValueRange {
    let p = b.lo;
    if b.hi != p || b.maybe_nan || !p.is_finite() {
        return ValueRange::UNKNOWN;
    }
    if p == 0.0 {
        return ValueRange::new(1.0, 1.0, a.maybe_nan);
    }
    if a.lo < 0.0 && p.fract() == 0.0 {
        return ValueRange::UNKNOWN;
    }
    // A negative base with a fractional exponent is NaN: what is a number comes from [0, hi].
    let (lo, nan) = if a.lo < 0.0 {
        (0.0, true)
    } else {
        (a.lo, a.maybe_nan)
    };
    if a.hi < 0.0 {
        return ValueRange::UNKNOWN;
    }
    if p > 0.0 {
        ValueRange::new(lo.powf(p), a.hi.powf(p), nan).non_negative()
    } else if lo > 0.0 {
        ValueRange::new(a.hi.powf(p), lo.powf(p), nan).non_negative()
    } else {
        // A pole at zero.
        ValueRange::new(a.hi.powf(p), f64::INFINITY, nan).non_negative()
    }
}

/// `min(a, b)` as the evaluator takes it: a NaN operand loses, so where one side may be
/// NaN the other's whole range may come out.
fn min(a: ValueRange, b: ValueRange) -> ValueRange {
    let mut hi = a.hi.min(b.hi);
    if a.maybe_nan {
        hi = hi.max(b.hi);
    }
    if b.maybe_nan {
        hi = hi.max(a.hi);
    }
    ValueRange::new(a.lo.min(b.lo), hi, a.maybe_nan && b.maybe_nan)
}

/// `max(a, b)`, likewise.
fn max(a: ValueRange, b: ValueRange) -> ValueRange {
    let mut lo = a.lo.max(b.lo);
    if a.maybe_nan {
        lo = lo.min(b.lo);
    }
    if b.maybe_nan {
        lo = lo.min(a.lo);
    }
    ValueRange::new(lo, a.hi.max(b.hi), a.maybe_nan && b.maybe_nan)
}

/// The range of `ops` over the box `[lo, hi]`, on the stack `st` (at least the compiled
/// maximum depth).
pub(super) fn range_over(ops: &[Op], lo: DVec3, hi: DVec3, st: &mut [ValueRange]) -> ValueRange {
    ranges_until(ops, lo, hi, st, |_, _| false).unwrap_or(ValueRange::UNKNOWN)
}

/// As [`range_over`], but `stop` sees each operation with the stack of ranges below it (its
/// arguments on top) first, and `None` comes back as soon as it says stop.
pub(super) fn ranges_until(
    ops: &[Op],
    lo: DVec3,
    hi: DVec3,
    st: &mut [ValueRange],
    mut stop: impl FnMut(&Op, &[ValueRange]) -> bool,
) -> Option<ValueRange> {
    let vars = [(lo.x, hi.x), (lo.y, hi.y), (lo.z, hi.z)];
    let mut sp = 0usize;
    for op in ops {
        if stop(op, &st[..sp]) {
            return None;
        }
        let top = if sp > 0 {
            st[sp - 1]
        } else {
            ValueRange::UNKNOWN
        };
        let r = match *op {
            Op::Const(c) => {
                st[sp] = ValueRange::point(c);
                sp += 1;
                continue;
            }
            Op::Var(k) => {
                let (a, b) = vars[k as usize];
                st[sp] = ValueRange {
                    lo: a,
                    hi: b,
                    maybe_nan: false,
                };
                sp += 1;
                continue;
            }
            Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Rem | Op::Pow | Op::F2(..) => {
                sp -= 1;
                let (a, b) = (st[sp - 1], st[sp]);
                match *op {
                    Op::Add => {
                        let sum = ValueRange::new(a.lo + b.lo, a.hi + b.hi, a.nan(&b));
                        // The rounded sum of two non-negative numbers is not negative.
                        if a.lo >= 0.0 && b.lo >= 0.0 {
                            sum.non_negative()
                        } else {
                            sum
                        }
                    }
                    Op::Sub => ValueRange::new(a.lo - b.hi, a.hi - b.lo, a.nan(&b)),
                    Op::Mul => mul(a, b),
                    Op::Div => div(a, b),
                    Op::Pow => pow(a, b),
                    _ => ValueRange::UNKNOWN,
                }
            }
            Op::Neg => ValueRange::new(-top.hi, -top.lo, top.maybe_nan),
            Op::AddC(c) => ValueRange::new(top.lo + c, top.hi + c, top.maybe_nan),
            Op::RSubC(c) => ValueRange::new(c - top.hi, c - top.lo, top.maybe_nan),
            Op::MulC(c) => mul(top, ValueRange::point(c)),
            Op::DivC(c) => div(top, ValueRange::point(c)),
            Op::Square => powi(top, 2),
            Op::Cube => powi(top, 3),
            Op::PowI(n) => powi(top, n),
            Op::F1(f, shape, _) => range_f1(f, shape, top),
            Op::Abs => {
                if top.contains_zero() {
                    ValueRange::new(0.0, (-top.lo).max(top.hi), top.maybe_nan).non_negative()
                } else if top.lo > 0.0 {
                    top
                } else {
                    ValueRange::new(-top.hi, -top.lo, top.maybe_nan)
                }
            }
            Op::Min | Op::Max => {
                sp -= 1;
                let (a, b) = (st[sp - 1], st[sp]);
                if matches!(op, Op::Min) {
                    min(a, b)
                } else {
                    max(a, b)
                }
            }
            Op::Clamp => {
                sp -= 2;
                min(max(st[sp - 1], st[sp]), st[sp + 1])
            }
        };
        st[sp - 1] = r;
    }
    Some(st[0])
}

#[cfg(test)]
mod tests {
    use super::super::Expr;
    use crate::surface::Aabb;
    use glam::DVec3;

    /// Every value at random points of random boxes lies in the box's range, for
    /// expressions that use every operation with an interval extension.
    #[test]
    fn every_sampled_value_lies_in_the_range_of_its_box() {
        let exprs = [
            "(x^2+y^2+z^2-1)^3",
            "x*y - z/3 + 2",
            "x/(y-0.3) + z^-2",
            "sqrt(x) + ln(y) - log10(abs(z)) + log2(x*x+1)",
            "exp(x) - sinh(y) + cosh(z) * tanh(x) + atan(y) + cbrt(z)",
            "sin(3*x) * cos(5*y) + tan(z)",
            "asin(x) + acos(y/2)",
            "floor(2*x) + ceil(y) - round(z) + sign(x*y)",
            "min(x, y, -z) - max(abs(x) - 1, y^4, z^5) + clamp(x*z, -0.2, 0.3)",
            "max(sqrt(1-x^2-y^2), z) - 0.5",
            "min(sqrt(x), y)",
            "-x^2 + 3 - 2*y + 1/(1+z^2) - (0.5 - x)",
            "pow(x, 1.5) + x % 0.3 + atan2(y, z) + hypot(x, y)",
            "pow(abs(x), 0.7) + y^0.5 - pow(y*y + 0.1, -1.5) + (x*x + z^2)^-0.5 + pow(z, 0)",
            "sqrt(x^2 + y^2) + sqrt(z^4 + abs(x)) - pow(x, 2) * pow(y, 3)",
        ];
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut rand = move || {
            // SplitMix64 step, mapped to [0, 1).
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            (z ^ (z >> 31)) as f64 / u64::MAX as f64
        };
        for src in exprs {
            let e = Expr::parse(src).unwrap();
            for _ in 0..300 {
                let c = DVec3::new(rand(), rand(), rand()) * 4.0 - 2.0;
                let h = DVec3::new(rand(), rand(), rand()) * 10f64.powf(-3.0 * rand());
                let b = Aabb::new(c - h, c + h);
                let r = e.range(&b);
                assert!(r.lo <= r.hi, "{src} over {b:?}: {r:?}");
                for _ in 0..20 {
                    let t = DVec3::new(rand(), rand(), rand());
                    let p = b.min + t * (b.max - b.min);
                    let v = e.eval(p);
                    if v.is_nan() {
                        assert!(r.maybe_nan, "{src} is NaN at {p} but {r:?} over {b:?}");
                    } else {
                        assert!(
                            r.lo <= v && v <= r.hi,
                            "{src} = {v} at {p}, {r:?} over {b:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn ranges_are_tight_where_the_root_finder_needs_them() {
        let cube = Expr::parse("(x^2+y^2+z^2-1)^3").unwrap();
        // A box 0.01 wide, 0.1 outside the unit sphere: positive, and close to the true range.
        let b = Aabb::new(
            DVec3::new(1.1, -0.005, -0.005),
            DVec3::new(1.11, 0.005, 0.005),
        );
        let r = cube.range(&b);
        let (lo, hi) = (
            (1.21f64 - 1.0).powi(3),
            (1.11f64.powi(2) + 5e-5 - 1.0).powi(3),
        );
        assert!(
            r.lo > 0.0 && r.lo <= lo && r.hi >= hi && r.hi < 1.01 * hi,
            "{r:?}"
        );
        assert!(!r.maybe_nan);
        // sin over an interval holding its maximum, cos over one holding neither extremum.
        let r = Expr::parse("sin(x)").unwrap().range(&Aabb::new(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
        ));
        assert!(r.hi >= 1.0 && (r.lo - 1f64.sin()).abs() < 1e-12, "{r:?}");
        let r = Expr::parse("cos(x)").unwrap().range(&Aabb::new(
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
        ));
        assert!(
            (r.lo - 1f64.cos()).abs() < 1e-12 && (r.hi - 0.5f64.cos()).abs() < 1e-12,
            "{r:?}"
        );
        // A sum of squares is not negative, so its root is a number: over a box on the axis
        // the cone `sqrt(x^2 + y^2) - z` is known, not the other operand's range of a max.
        let r = Expr::parse("max(sqrt(x^2 + y^2) - (1 - z), -z)")
            .unwrap()
            .range(&Aabb::new(
                DVec3::new(0.0, -0.01, 0.99),
                DVec3::new(0.01, 0.0, 1.0),
            ));
        assert!(!r.maybe_nan && r.lo > -0.02 && r.hi < 0.03, "{r:?}");
        let r = Expr::parse("pow(x, 0.5)").unwrap().range(&Aabb::new(
            DVec3::new(0.25, 0.0, 0.0),
            DVec3::new(4.0, 0.0, 0.0),
        ));
        assert!(
            !r.maybe_nan && r.lo <= 0.5 && r.lo > 0.49 && r.hi >= 2.0 && r.hi < 2.01,
            "{r:?}"
        );
        // A square root of a range reaching below zero may be NaN; a NaN operand of min
        // loses, so the other operand's range comes out.
        let r = Expr::parse("min(sqrt(x), 5)").unwrap().range(&Aabb::new(
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(4.0, 0.0, 0.0),
        ));
        assert!(!r.maybe_nan && r.lo <= 0.0 && r.hi >= 5.0, "{r:?}");
    }
}
