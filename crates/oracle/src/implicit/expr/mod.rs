//! Expressions in x, y, z: a Pratt parser compiling to a compact stack bytecode.
//!
//! Grammar: numbers (`1`, `2.5`, `.5`, `1e-3`), variables `x y z`, constants `pi e tau`,
//! binary `+ - * / %` (`%` = remainder), power `^` or `**` (right associative, binds
//! tighter than unary minus: `-x^2 = -(x^2)`), unary `-`/`+`, parentheses and calls:
//! `sqrt abs exp ln log (= ln) log10 log2 sin cos tan asin acos atan sinh cosh tanh
//! floor ceil round sign cbrt` (one argument), `pow atan2 hypot mod` (two),
//! `min max` (two or more), `clamp(v, lo, hi)`.
//!
//! Compilation folds constants, turns integer powers into multiplications and fuses
//! operations with constant operands, so `x^2 + y^2 + z^2 - 1` runs as 9 instructions.
//!
//! ```
//! use glam::DVec3;
//! use oracle::implicit::expr::{Expr, ExprError};
//!
//! let e = Expr::parse("sqrt(x^2 + y^2) - 1").unwrap();
//! assert_eq!(e.eval(DVec3::new(3.0, 4.0, 0.0)), 4.0);
//! assert!(matches!(Expr::parse("x + foo"), Err(ExprError::UnknownIdentifier { pos: 4, .. })));
//! ```

mod compile;
mod eval;
mod interval;
mod lexer;
mod parser;
mod singular;

pub use interval::ValueRange;

use std::str::FromStr;

use glam::DVec3;
use thiserror::Error;

use super::ImplicitSurface;
use crate::surface::Aabb;
use compile::{fold, Compiler, Op};
use eval::{run_with, Forced, Kinks, Natural, Record};
use lexer::{tokenize, Tok};
use parser::Parser;

/// A problem found while parsing an expression. Positions are 0-based character
/// offsets; messages show 1-based columns.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ExprError {
    /// The expression is empty or blank.
    #[error("empty expression")]
    Empty,
    /// A character that starts no token.
    #[error("unexpected character '{ch}' at column {}", pos + 1)]
    UnexpectedChar {
        /// Offset of the character.
        pos: usize,
        /// The character.
        ch: char,
    },
    /// A malformed number.
    #[error("invalid number '{text}' at column {}", pos + 1)]
    InvalidNumber {
        /// Offset of the number.
        pos: usize,
        /// Its text.
        text: String,
    },
    /// A name that is neither a variable nor a constant.
    #[error("unknown identifier '{name}' at column {} (variables: x, y, z; constants: pi, e, tau)", pos + 1)]
    UnknownIdentifier {
        /// Offset of the name.
        pos: usize,
        /// The name.
        name: String,
    },
    /// A call of an unknown function.
    #[error("unknown function '{name}' at column {}", pos + 1)]
    UnknownFunction {
        /// Offset of the name.
        pos: usize,
        /// The name.
        name: String,
    },
    /// A call with the wrong number of arguments.
    #[error("function '{name}' at column {} takes {expected} argument(s), got {found}", pos + 1)]
    WrongArity {
        /// Offset of the function name.
        pos: usize,
        /// The function.
        name: String,
        /// What it takes, e.g. "1" or "at least 2".
        expected: String,
        /// How many it got.
        found: usize,
    },
    /// A '(' without its ')'.
    #[error("unclosed '(' from column {}: expected ')' at column {}", open + 1, pos + 1)]
    UnclosedParen {
        /// Offset of the '('.
        open: usize,
        /// Where the ')' was expected.
        pos: usize,
    },
    /// A ')' without its '('.
    #[error("unmatched ')' at column {}", pos + 1)]
    UnmatchedParen {
        /// Offset of the ')'.
        pos: usize,
    },
    /// A token where something else was expected.
    #[error("expected {expected} at column {}, found {found}", pos + 1)]
    Unexpected {
        /// Offset of the token.
        pos: usize,
        /// What was expected.
        expected: &'static str,
        /// What was found.
        found: String,
    },
    /// Input left after a complete expression (e.g. `2x` or `x y`).
    #[error("unexpected {found} at column {} after a complete expression", pos + 1)]
    TrailingInput {
        /// Offset of the first left-over token.
        pos: usize,
        /// That token.
        found: String,
    },
    /// The bbox given with the expression is not a finite box with positive volume.
    #[error("invalid bounding box {min:?} .. {max:?}")]
    InvalidBbox {
        /// Its minimum corner.
        min: [f64; 3],
        /// Its maximum corner.
        max: [f64; 3],
    },
}

/// A compiled expression in x, y, z.
#[derive(Clone, Debug)]
pub struct Expr {
    ops: Vec<Op>,
    max_depth: usize,
    singular: bool,
    source: String,
}

impl Expr {
    /// Parses and compiles `src`.
    ///
    /// # Errors
    /// An [`ExprError`] naming the problem and its position.
    pub fn parse(src: &str) -> Result<Expr, ExprError> {
        let toks = tokenize(src)?;
        if toks.len() == 1 {
            return Err(ExprError::Empty);
        }
        let mut p = Parser { toks, at: 0 };
        let node = p.expr(0)?;
        match p.peek() {
            Tok::End => {}
            Tok::RParen => return Err(ExprError::UnmatchedParen { pos: p.pos() }),
            other => {
                return Err(ExprError::TrailingInput {
                    pos: p.pos(),
                    found: other.to_string(),
                })
            }
        }
        let node = fold(node);
        let mut c = Compiler {
            ops: Vec::new(),
            depth: 0,
            max_depth: 0,
            singular: false,
        };
        c.emit(&node);
        Ok(Expr {
            ops: c.ops,
            max_depth: c.max_depth,
            singular: c.singular,
            source: src.to_string(),
        })
    }

    /// The source text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Number of bytecode instructions.
    pub fn num_ops(&self) -> usize {
        self.ops.len()
    }

    /// Evaluates at `p`.
    #[inline]
    pub fn eval(&self, p: DVec3) -> f64 {
        self.run(p, &mut Natural)
    }

    /// Number of kinks: the branch choices one evaluation makes (one per `abs`, per `min` or
    /// `max` argument after the first, two per `clamp`). An expression without kinks and
    /// without non-smooth functions (`floor`, `sign`, `%`, ...) is smooth wherever its
    /// functions are; its surface has no creases.
    pub fn kinks(&self) -> usize {
        self.ops
            .iter()
            .map(|op| match op {
                Op::Abs | Op::Min | Op::Max => 1,
                Op::Clamp => 2,
                _ => 0,
            })
            .sum()
    }

    /// Whether the expression uses a function that is not smooth wherever it is defined:
    /// `sqrt`, `cbrt`, `ln`, `log10`, `log2`, `asin`, `acos` (an infinite slope at an end of
    /// their domain), `tan`, a division by a non-constant, a negative integer power (poles),
    /// `floor`, `ceil`, `round`, `sign`, `%`, `mod` (jumps), `pow`, `^` with a non-integer
    /// exponent, `hypot`, `atan2`. Only these make cone points (the apex of
    /// `sqrt(x^2 + y^2) - (1 - z)`): a field built of smooth functions and kinks is smooth
    /// off its kinks, whose meetings are corners of creases.
    pub fn has_singular_functions(&self) -> bool {
        self.singular
    }

    /// Evaluates at `p`, with the branch each kink takes there written to `branches`
    /// (cleared first; [`Expr::kinks`] entries): the smooth piece of the expression that
    /// holds at `p`.
    pub fn eval_branches(&self, p: DVec3, branches: &mut Vec<bool>) -> f64 {
        branches.clear();
        self.run(p, &mut Record(branches))
    }

    /// Evaluates the smooth piece `branches` (from [`Expr::eval_branches`]) at `p`, wherever
    /// `p` is: every kink takes its given branch, whatever its operands select. Extends a
    /// piece beyond the region where it holds, as a crease tracer needs.
    pub fn eval_forced(&self, p: DVec3, branches: &[bool]) -> f64 {
        self.run(p, &mut Forced { branches, at: 0 })
    }

    /// An enclosure of the values over the box `b` (natural interval arithmetic, widened
    /// for rounding): every value at a point of `b` that is a number lies in it.
    pub fn range(&self, b: &Aabb) -> ValueRange {
        // On the stack when it fits, as for `eval`: the root finder asks at every piece the
        // Lipschitz test leaves.
        if self.max_depth <= 16 {
            let mut st = [ValueRange::UNKNOWN; 16];
            interval::range_over(&self.ops, b.min, b.max, &mut st)
        } else {
            let mut st = vec![ValueRange::UNKNOWN; self.max_depth];
            interval::range_over(&self.ops, b.min, b.max, &mut st)
        }
    }

    /// Whether a function that is not smooth everywhere (see
    /// [`Expr::has_singular_functions`]) may be evaluated, somewhere in the box `b`, where it
    /// is not smooth: `sqrt` or `ln` at an argument of 0 or less, a quotient at a zero
    /// denominator, `floor` at an integer. By interval arithmetic, so `false` is certain: the
    /// field is smooth over `b` off its kinks, and its surface has no cone point there.
    pub(crate) fn may_be_singular(&self, b: &Aabb) -> bool {
        if !self.singular {
            return false;
        }
        let breaks = |op: &Op, st: &[ValueRange]| singular::op_may_break(op, st);
        if self.max_depth <= 16 {
            let mut st = [ValueRange::UNKNOWN; 16];
            interval::ranges_until(&self.ops, b.min, b.max, &mut st, breaks).is_none()
        } else {
            let mut st = vec![ValueRange::UNKNOWN; self.max_depth];
            interval::ranges_until(&self.ops, b.min, b.max, &mut st, breaks).is_none()
        }
    }

    #[inline]
    fn run(&self, p: DVec3, kinks: &mut impl Kinks) -> f64 {
        if self.max_depth <= 16 {
            let mut st = [0.0f64; 16];
            run_with(&self.ops, p, &mut st, kinks)
        } else {
            let mut st = vec![0.0f64; self.max_depth];
            run_with(&self.ops, p, &mut st, kinks)
        }
    }
}

impl FromStr for Expr {
    type Err = ExprError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Expr::parse(s)
    }
}

impl ImplicitSurface {
    /// The surface `expr = 0` (negative inside) in `bbox`, e.g. `"x^2 + y^2 + z^2 - 1"`.
    /// The gradient is taken by finite differences and the Lipschitz bound estimated
    /// (see the [`super`] module docs).
    ///
    /// # Errors
    /// [`ExprError`] for a parse problem (with its position) or a bbox that is not a
    /// finite box of positive volume.
    pub fn from_expression(expr: &str, bbox: Aabb) -> Result<ImplicitSurface, ExprError> {
        let e = Expr::parse(expr)?;
        let ext = bbox.max - bbox.min;
        if !bbox.min.is_finite() || !bbox.max.is_finite() || !(ext.min_element() > 0.0) {
            return Err(ExprError::InvalidBbox {
                min: bbox.min.to_array(),
                max: bbox.max.to_array(),
            });
        }
        let ranges = e.clone();
        Ok(ImplicitSurface::new(move |p| e.eval(p), bbox).with_range(move |b| ranges.range(b)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, p: DVec3) -> f64 {
        Expr::parse(s).unwrap().eval(p)
    }

    #[test]
    fn arithmetic_and_precedence() {
        let p = DVec3::new(2.0, 3.0, 5.0);
        assert_eq!(ev("1 + 2 * 3", p), 7.0);
        assert_eq!(ev("(1 + 2) * 3", p), 9.0);
        assert_eq!(ev("-x^2", p), -4.0);
        assert_eq!(ev("2^3^2", p), 512.0);
        assert_eq!(ev("2**3", p), 8.0);
        assert_eq!(ev("x - y - z", p), -6.0);
        assert_eq!(ev("z / x / x", p), 1.25);
        assert_eq!(ev("10 - x", p), 8.0);
        assert_eq!(ev("z % y", p), 2.0);
        assert_eq!(ev("x^-1", p), 0.5);
        assert_eq!(ev("x^4 + x^5 - y^-2", p), 48.0 - 1.0 / 9.0);
        assert_eq!(ev("min(x, y, z) + max(x, y)", p), 5.0);
        assert_eq!(ev("clamp(z, 0, 4)", p), 4.0);
        assert_eq!(ev("atan2(0, -1)", p), std::f64::consts::PI);
        assert_eq!(ev("pow(x, 0.5)", p), 2f64.sqrt());
        assert_eq!(ev("1e-3 * 1E3 + .5", p), 1.5);
        assert!((ev("ln(e) + log(e^2) + cos(pi) + sqrt(abs(-16))", p) - 6.0).abs() < 1e-15);
        assert_eq!(ev("x^2 * y + x^y^0.0", p), 14.0);
    }

    #[test]
    fn kinks_record_and_force_their_branches() {
        let e = Expr::parse("max(abs(x), y, clamp(z, 0, 1)) - 0.5").unwrap();
        assert_eq!(e.kinks(), 1 + 2 + 2);
        let p = DVec3::new(-2.0, 1.0, 3.0);
        let mut b = Vec::new();
        assert_eq!(e.eval_branches(p, &mut b), 1.5);
        // In bytecode order: abs(x) negative; max(|x|, y) takes |x|; the clamp's max(z, 0)
        // takes z and its min(z, 1) takes 1; the outer max takes max(|x|, y).
        assert_eq!(b, vec![false, true, true, false, true]);
        assert_eq!(e.eval_forced(p, &b), e.eval(p));
        // Forcing y where |x| is larger: the piece `y - 0.5` extended.
        let mut y = b.clone();
        y[1] = false;
        assert_eq!(e.eval_forced(p, &y), 0.5);
        // Forcing the positive branch of abs: `x - 0.5`, negative here.
        let mut pos = b.clone();
        pos[0] = true;
        assert_eq!(e.eval_forced(p, &pos), -2.5);
        // NaN operands lose, as with f64::min / f64::max.
        assert_eq!(ev("min(x, sqrt(y))", DVec3::new(2.0, -1.0, 0.0)), 2.0);
        assert_eq!(ev("max(sqrt(y), x)", DVec3::new(2.0, -1.0, 0.0)), 2.0);
    }

    #[test]
    fn constant_folding_and_fusion() {
        let e = Expr::parse("x^2 + y^2 + z^2 - 1").unwrap();
        assert_eq!(e.num_ops(), 9);
        let e = Expr::parse("2 * pi * 3 + sin(0)").unwrap();
        assert_eq!(e.num_ops(), 1);
        assert_eq!(e.eval(DVec3::ZERO), 6.0 * std::f64::consts::PI);
    }

    #[test]
    fn parse_errors_name_their_position() {
        use ExprError::*;
        assert_eq!(Expr::parse("   ").unwrap_err(), Empty);
        assert!(
            matches!(Expr::parse("x + w").unwrap_err(), UnknownIdentifier { pos: 4, ref name } if name == "w")
        );
        assert!(matches!(
            Expr::parse("foo(x)").unwrap_err(),
            UnknownFunction { pos: 0, .. }
        ));
        assert_eq!(
            Expr::parse("(x + 1").unwrap_err(),
            UnclosedParen { open: 0, pos: 6 }
        );
        assert_eq!(
            Expr::parse("sin(x").unwrap_err(),
            UnclosedParen { open: 3, pos: 5 }
        );
        assert_eq!(
            Expr::parse("x + 1)").unwrap_err(),
            UnmatchedParen { pos: 5 }
        );
        assert!(matches!(
            Expr::parse("2x").unwrap_err(),
            TrailingInput { pos: 1, .. }
        ));
        assert!(matches!(
            Expr::parse("x y").unwrap_err(),
            TrailingInput { pos: 2, .. }
        ));
        assert!(matches!(
            Expr::parse("x +").unwrap_err(),
            Unexpected { pos: 3, .. }
        ));
        assert!(matches!(
            Expr::parse("x # y").unwrap_err(),
            UnexpectedChar { pos: 2, ch: '#' }
        ));
        assert!(matches!(
            Expr::parse("1.2.3").unwrap_err(),
            InvalidNumber { pos: 0, .. }
        ));
        assert!(matches!(
            Expr::parse("atan2(x)").unwrap_err(),
            WrongArity { found: 1, .. }
        ));
        assert!(matches!(
            Expr::parse("min(x)").unwrap_err(),
            WrongArity { .. }
        ));
        assert!(matches!(
            Expr::parse("sqrt + 1").unwrap_err(),
            Unexpected { pos: 5, .. }
        ));
        let msg = Expr::parse("x + w").unwrap_err().to_string();
        assert!(msg.contains("'w'") && msg.contains("column 5"), "{msg}");
    }

    #[test]
    fn from_expression_rejects_bad_boxes() {
        let bad = Aabb {
            min: DVec3::ZERO,
            max: DVec3::new(1.0, 0.0, 1.0),
        };
        assert!(matches!(
            ImplicitSurface::from_expression("x", bad),
            Err(ExprError::InvalidBbox { .. })
        ));
    }
}
