//! The Pratt parser: tokens to a syntax tree, with the table of known functions.

use super::interval::Shape;
use super::lexer::Tok;
use super::singular::Singular;
use super::ExprError;

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
}

impl BinOp {
    pub(super) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinOp::Add => a + b,
            BinOp::Sub => a - b,
            BinOp::Mul => a * b,
            BinOp::Div => a / b,
            BinOp::Rem => a % b,
            BinOp::Pow => a.powf(b),
        }
    }
}

/// A known function, by arity.
#[derive(Clone, Copy, Debug)]
pub(super) enum Func {
    /// A one-argument function, how it maps an interval (see [`super::interval`]), and
    /// where it is not smooth (`exp` and `sin` nowhere they are defined; `sqrt`, `cbrt`,
    /// `floor`, `tan` somewhere).
    F1(fn(f64) -> f64, Shape, Singular),
    /// A two-argument function and where it is not smooth.
    F2(fn(f64, f64) -> f64, Singular),
    /// `pow(a, b)`: `a^b`, with the power's interval range.
    Pow,
    /// `abs`: a kink (see [`super::compile::Op::Abs`]).
    Abs,
    /// Variadic `min`, at least two arguments: a kink per argument after the first.
    Min,
    /// Variadic `max`, likewise.
    Max,
    Clamp,
}

/// The syntax tree (`Var` 0, 1, 2 = x, y, z).
#[derive(Clone, Debug)]
pub(super) enum Node {
    Num(f64),
    Var(u8),
    Neg(Box<Node>),
    Bin(BinOp, Box<Node>, Box<Node>),
    Call(Func, Vec<Node>),
}

fn function(name: &str) -> Option<(Func, usize, Option<usize>)> {
    use Func::*;
    let f1 = |f: fn(f64) -> f64, shape: Shape| Some((F1(f, shape, Singular::Never), 1, Some(1)));
    // Not smooth somewhere: an infinite slope or a pole (sqrt, ln, tan, ...) or a jump.
    let singular =
        |f: fn(f64) -> f64, shape: Shape, at: Singular| Some((F1(f, shape, at), 1, Some(1)));
    let inf = f64::INFINITY;
    let up = Shape::Increasing(-inf, inf);
    let f2 = |f: fn(f64, f64) -> f64, at: Singular| Some((F2(f, at), 2, Some(2)));
    let ends = Singular::DomainEnds;
    match name {
        "sqrt" => singular(f64::sqrt, Shape::Increasing(0.0, inf), ends),
        "abs" => Some((Abs, 1, Some(1))),
        "exp" => f1(f64::exp, up),
        "ln" | "log" => singular(f64::ln, Shape::Increasing(0.0, inf), ends),
        "log10" => singular(f64::log10, Shape::Increasing(0.0, inf), ends),
        "log2" => singular(f64::log2, Shape::Increasing(0.0, inf), ends),
        "sin" => f1(f64::sin, Shape::Sin),
        "cos" => f1(f64::cos, Shape::Cos),
        "tan" => singular(f64::tan, Shape::Tan, Singular::TanPoles),
        "asin" => singular(f64::asin, Shape::Increasing(-1.0, 1.0), ends),
        "acos" => singular(f64::acos, Shape::Decreasing(-1.0, 1.0), ends),
        "atan" => f1(f64::atan, up),
        "sinh" => f1(f64::sinh, up),
        "cosh" => f1(f64::cosh, Shape::Cosh),
        "tanh" => f1(f64::tanh, up),
        "floor" => singular(f64::floor, up, Singular::Integers),
        "ceil" => singular(f64::ceil, up, Singular::Integers),
        "round" => singular(f64::round, up, Singular::HalfIntegers),
        "cbrt" => singular(f64::cbrt, up, Singular::Zero),
        "sign" => singular(
            |v| {
                if v > 0.0 {
                    1.0
                } else if v < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            },
            up,
            Singular::Zero,
        ),
        "pow" => Some((Pow, 2, Some(2))),
        "atan2" => f2(f64::atan2, Singular::Atan2),
        "hypot" => f2(f64::hypot, Singular::BothZero),
        "mod" => f2(|a, b| a % b, Singular::Anywhere),
        "min" => Some((Min, 2, None)),
        "max" => Some((Max, 2, None)),
        "clamp" => Some((Clamp, 3, Some(3))),
        _ => None,
    }
}

/// Pratt parser over a token list ending with [`Tok::End`].
pub(super) struct Parser {
    pub(super) toks: Vec<(Tok, usize)>,
    pub(super) at: usize,
}

impl Parser {
    pub(super) fn peek(&self) -> &Tok {
        &self.toks[self.at].0
    }
    pub(super) fn pos(&self) -> usize {
        self.toks[self.at].1
    }
    fn next(&mut self) -> (Tok, usize) {
        let t = self.toks[self.at].clone();
        if self.at + 1 < self.toks.len() {
            self.at += 1;
        }
        t
    }

    pub(super) fn expr(&mut self, min_bp: u8) -> Result<Node, ExprError> {
        let (tok, pos) = self.next();
        let mut lhs = match tok {
            Tok::Num(v) => Node::Num(v),
            Tok::Ident(name) => {
                if *self.peek() == Tok::LParen {
                    self.call(name, pos)?
                } else {
                    match name.as_str() {
                        "x" => Node::Var(0),
                        "y" => Node::Var(1),
                        "z" => Node::Var(2),
                        "pi" => Node::Num(std::f64::consts::PI),
                        "e" => Node::Num(std::f64::consts::E),
                        "tau" => Node::Num(std::f64::consts::TAU),
                        _ if function(&name).is_some() => {
                            return Err(ExprError::Unexpected {
                                pos: self.pos(),
                                expected: "'(' after a function name",
                                found: self.peek().to_string(),
                            })
                        }
                        _ => return Err(ExprError::UnknownIdentifier { pos, name }),
                    }
                }
            }
            Tok::LParen => {
                let inner = self.expr(0)?;
                if *self.peek() != Tok::RParen {
                    return Err(ExprError::UnclosedParen {
                        open: pos,
                        pos: self.pos(),
                    });
                }
                self.next();
                inner
            }
            Tok::Minus => Node::Neg(Box::new(self.expr(5)?)),
            Tok::Plus => self.expr(5)?,
            Tok::RParen => return Err(ExprError::UnmatchedParen { pos }),
            other => {
                return Err(ExprError::Unexpected {
                    pos,
                    expected: "a number, variable, function call or '('",
                    found: other.to_string(),
                })
            }
        };
        loop {
            let (op, l_bp, r_bp) = match self.peek() {
                Tok::Plus => (BinOp::Add, 1, 2),
                Tok::Minus => (BinOp::Sub, 1, 2),
                Tok::Star => (BinOp::Mul, 3, 4),
                Tok::Slash => (BinOp::Div, 3, 4),
                Tok::Percent => (BinOp::Rem, 3, 4),
                Tok::Caret => (BinOp::Pow, 8, 7),
                _ => break,
            };
            if l_bp < min_bp {
                break;
            }
            self.next();
            let rhs = self.expr(r_bp)?;
            lhs = Node::Bin(op, Box::new(lhs), Box::new(rhs));
        }
        Ok(lhs)
    }

    fn call(&mut self, name: String, pos: usize) -> Result<Node, ExprError> {
        let Some((func, min_args, max_args)) = function(&name) else {
            return Err(ExprError::UnknownFunction { pos, name });
        };
        let (_, open) = self.next(); // '('
        let mut args = Vec::new();
        if *self.peek() == Tok::RParen {
            self.next();
        } else {
            loop {
                args.push(self.expr(0)?);
                match self.peek() {
                    Tok::Comma => {
                        self.next();
                    }
                    Tok::RParen => {
                        self.next();
                        break;
                    }
                    Tok::End => {
                        return Err(ExprError::UnclosedParen {
                            open,
                            pos: self.pos(),
                        })
                    }
                    other => {
                        return Err(ExprError::Unexpected {
                            pos: self.pos(),
                            expected: "',' or ')'",
                            found: other.to_string(),
                        })
                    }
                }
            }
        }
        let ok = args.len() >= min_args && max_args.is_none_or(|m| args.len() <= m);
        if !ok {
            return Err(ExprError::WrongArity {
                pos,
                name,
                expected: match max_args {
                    Some(m) => m.to_string(),
                    None => format!("at least {min_args}"),
                },
                found: args.len(),
            });
        }
        Ok(Node::Call(func, args))
    }
}
