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

use std::fmt;
use std::str::FromStr;

use glam::DVec3;
use thiserror::Error;

use super::ImplicitSurface;
use crate::surface::Aabb;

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

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Percent,
    Caret,
    LParen,
    RParen,
    Comma,
    End,
}

impl fmt::Display for Tok {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Tok::Num(v) => write!(f, "number {v}"),
            Tok::Ident(s) => write!(f, "'{s}'"),
            Tok::Plus => write!(f, "'+'"),
            Tok::Minus => write!(f, "'-'"),
            Tok::Star => write!(f, "'*'"),
            Tok::Slash => write!(f, "'/'"),
            Tok::Percent => write!(f, "'%'"),
            Tok::Caret => write!(f, "'^'"),
            Tok::LParen => write!(f, "'('"),
            Tok::RParen => write!(f, "')'"),
            Tok::Comma => write!(f, "','"),
            Tok::End => write!(f, "end of input"),
        }
    }
}

fn tokenize(src: &str) -> Result<Vec<(Tok, usize)>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let tok = match c {
            '+' => Tok::Plus,
            '-' => Tok::Minus,
            '*' if chars.get(i + 1) == Some(&'*') => {
                i += 1;
                Tok::Caret
            }
            '*' => Tok::Star,
            '/' => Tok::Slash,
            '%' => Tok::Percent,
            '^' => Tok::Caret,
            '(' => Tok::LParen,
            ')' => Tok::RParen,
            ',' => Tok::Comma,
            c if c.is_ascii_digit() || c == '.' => {
                let mut j = i;
                while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
                    j += 1;
                }
                // An exponent only when digits follow (so `2e` stays 2 then `e`).
                if j < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
                    let mut k = j + 1;
                    if k < chars.len() && (chars[k] == '+' || chars[k] == '-') {
                        k += 1;
                    }
                    if k < chars.len() && chars[k].is_ascii_digit() {
                        while k < chars.len() && chars[k].is_ascii_digit() {
                            k += 1;
                        }
                        j = k;
                    }
                }
                let text: String = chars[i..j].iter().collect();
                let v = text.parse::<f64>().map_err(|_| ExprError::InvalidNumber {
                    pos: start,
                    text: text.clone(),
                })?;
                i = j - 1;
                Tok::Num(v)
            }
            c if c.is_alphabetic() || c == '_' => {
                let mut j = i;
                while j < chars.len() && (chars[j].is_alphanumeric() || chars[j] == '_') {
                    j += 1;
                }
                let name: String = chars[i..j].iter().collect();
                i = j - 1;
                Tok::Ident(name)
            }
            ch => return Err(ExprError::UnexpectedChar { pos: i, ch }),
        };
        out.push((tok, start));
        i += 1;
    }
    out.push((Tok::End, chars.len()));
    Ok(out)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
}

impl BinOp {
    fn apply(self, a: f64, b: f64) -> f64 {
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

#[derive(Clone, Copy, Debug)]
enum Func {
    F1(fn(f64) -> f64),
    F2(fn(f64, f64) -> f64),
    /// Variadic fold (min, max), at least two arguments.
    Fold(fn(f64, f64) -> f64),
    Clamp,
}

#[derive(Clone, Debug)]
enum Node {
    Num(f64),
    Var(u8),
    Neg(Box<Node>),
    Bin(BinOp, Box<Node>, Box<Node>),
    Call(Func, Vec<Node>),
}

fn function(name: &str) -> Option<(Func, usize, Option<usize>)> {
    use Func::*;
    let f1 = |f: fn(f64) -> f64| Some((F1(f), 1, Some(1)));
    let f2 = |f: fn(f64, f64) -> f64| Some((F2(f), 2, Some(2)));
    match name {
        "sqrt" => f1(f64::sqrt),
        "abs" => f1(f64::abs),
        "exp" => f1(f64::exp),
        "ln" | "log" => f1(f64::ln),
        "log10" => f1(f64::log10),
        "log2" => f1(f64::log2),
        "sin" => f1(f64::sin),
        "cos" => f1(f64::cos),
        "tan" => f1(f64::tan),
        "asin" => f1(f64::asin),
        "acos" => f1(f64::acos),
        "atan" => f1(f64::atan),
        "sinh" => f1(f64::sinh),
        "cosh" => f1(f64::cosh),
        "tanh" => f1(f64::tanh),
        "floor" => f1(f64::floor),
        "ceil" => f1(f64::ceil),
        "round" => f1(f64::round),
        "cbrt" => f1(f64::cbrt),
        "sign" => f1(|v| {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        "pow" => f2(f64::powf),
        "atan2" => f2(f64::atan2),
        "hypot" => f2(f64::hypot),
        "mod" => f2(|a, b| a % b),
        "min" => Some((Fold(f64::min), 2, None)),
        "max" => Some((Fold(f64::max), 2, None)),
        "clamp" => Some((Clamp, 3, Some(3))),
        _ => None,
    }
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    at: usize,
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.at].0
    }
    fn pos(&self) -> usize {
        self.toks[self.at].1
    }
    fn next(&mut self) -> (Tok, usize) {
        let t = self.toks[self.at].clone();
        if self.at + 1 < self.toks.len() {
            self.at += 1;
        }
        t
    }

    fn expr(&mut self, min_bp: u8) -> Result<Node, ExprError> {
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
        let ok = args.len() >= min_args && max_args.map_or(true, |m| args.len() <= m);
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

fn fold(n: Node) -> Node {
    match n {
        Node::Neg(a) => match fold(*a) {
            Node::Num(v) => Node::Num(-v),
            a => Node::Neg(Box::new(a)),
        },
        Node::Bin(op, a, b) => match (fold(*a), fold(*b)) {
            (Node::Num(x), Node::Num(y)) => Node::Num(op.apply(x, y)),
            (a, b) => Node::Bin(op, Box::new(a), Box::new(b)),
        },
        Node::Call(f, args) => {
            let args: Vec<Node> = args.into_iter().map(fold).collect();
            let nums: Option<Vec<f64>> = args
                .iter()
                .map(|a| if let Node::Num(v) = a { Some(*v) } else { None })
                .collect();
            match nums {
                Some(v) => Node::Num(match f {
                    Func::F1(g) => g(v[0]),
                    Func::F2(g) => g(v[0], v[1]),
                    Func::Fold(g) => v[1..].iter().fold(v[0], |acc, &x| g(acc, x)),
                    Func::Clamp => v[0].max(v[1]).min(v[2]),
                }),
                None => Node::Call(f, args),
            }
        }
        n => n,
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(f64),
    Var(u8),
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
    Neg,
    /// top + c
    AddC(f64),
    /// c − top
    RSubC(f64),
    /// top · c
    MulC(f64),
    /// top / c
    DivC(f64),
    Square,
    Cube,
    PowI(i32),
    F1(fn(f64) -> f64),
    F2(fn(f64, f64) -> f64),
    Clamp,
}

struct Compiler {
    ops: Vec<Op>,
    depth: usize,
    max_depth: usize,
}

impl Compiler {
    fn push(&mut self, op: Op, delta: isize) {
        self.ops.push(op);
        self.depth = (self.depth as isize + delta) as usize;
        self.max_depth = self.max_depth.max(self.depth);
    }

    fn emit(&mut self, n: &Node) {
        match n {
            Node::Num(v) => self.push(Op::Const(*v), 1),
            Node::Var(k) => self.push(Op::Var(*k), 1),
            Node::Neg(a) => {
                self.emit(a);
                self.push(Op::Neg, 0);
            }
            Node::Bin(op, a, b) => match (op, &**a, &**b) {
                (BinOp::Pow, a, Node::Num(e)) if e.fract() == 0.0 && e.abs() <= 64.0 => {
                    self.emit(a);
                    let op = match *e as i32 {
                        1 => return,
                        2 => Op::Square,
                        3 => Op::Cube,
                        n => Op::PowI(n),
                    };
                    self.push(op, 0);
                }
                (BinOp::Add, a, Node::Num(c)) | (BinOp::Add, Node::Num(c), a) => {
                    self.emit(a);
                    self.push(Op::AddC(*c), 0);
                }
                (BinOp::Sub, a, Node::Num(c)) => {
                    self.emit(a);
                    self.push(Op::AddC(-*c), 0);
                }
                (BinOp::Sub, Node::Num(c), a) => {
                    self.emit(a);
                    self.push(Op::RSubC(*c), 0);
                }
                (BinOp::Mul, a, Node::Num(c)) | (BinOp::Mul, Node::Num(c), a) => {
                    self.emit(a);
                    self.push(Op::MulC(*c), 0);
                }
                (BinOp::Div, a, Node::Num(c)) => {
                    self.emit(a);
                    self.push(Op::DivC(*c), 0);
                }
                (op, a, b) => {
                    self.emit(a);
                    self.emit(b);
                    let op = match op {
                        BinOp::Add => Op::Add,
                        BinOp::Sub => Op::Sub,
                        BinOp::Mul => Op::Mul,
                        BinOp::Div => Op::Div,
                        BinOp::Rem => Op::Rem,
                        BinOp::Pow => Op::Pow,
                    };
                    self.push(op, -1);
                }
            },
            Node::Call(f, args) => match f {
                Func::F1(g) => {
                    self.emit(&args[0]);
                    self.push(Op::F1(*g), 0);
                }
                Func::F2(g) => {
                    self.emit(&args[0]);
                    self.emit(&args[1]);
                    self.push(Op::F2(*g), -1);
                }
                Func::Fold(g) => {
                    self.emit(&args[0]);
                    for a in &args[1..] {
                        self.emit(a);
                        self.push(Op::F2(*g), -1);
                    }
                }
                Func::Clamp => {
                    for a in args {
                        self.emit(a);
                    }
                    self.push(Op::Clamp, -2);
                }
            },
        }
    }
}

/// A compiled expression in x, y, z.
#[derive(Clone, Debug)]
pub struct Expr {
    ops: Vec<Op>,
    max_depth: usize,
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
        };
        c.emit(&node);
        Ok(Expr {
            ops: c.ops,
            max_depth: c.max_depth,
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
        if self.max_depth <= 16 {
            let mut st = [0.0f64; 16];
            run(&self.ops, p, &mut st)
        } else {
            let mut st = vec![0.0f64; self.max_depth];
            run(&self.ops, p, &mut st)
        }
    }
}

impl FromStr for Expr {
    type Err = ExprError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Expr::parse(s)
    }
}

/// Integer power by repeated squaring (`f64::powi` is a library call on some targets).
#[inline]
fn powi(v: f64, n: i32) -> f64 {
    let mut e = n.unsigned_abs();
    let (mut base, mut acc) = (v, 1.0);
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    if n < 0 {
        1.0 / acc
    } else {
        acc
    }
}

#[inline]
fn run(ops: &[Op], p: DVec3, st: &mut [f64]) -> f64 {
    let vars = [p.x, p.y, p.z];
    let mut sp = 0usize;
    for op in ops {
        match *op {
            Op::Const(c) => {
                st[sp] = c;
                sp += 1;
            }
            Op::Var(k) => {
                st[sp] = vars[k as usize];
                sp += 1;
            }
            Op::Add => {
                sp -= 1;
                st[sp - 1] += st[sp];
            }
            Op::Sub => {
                sp -= 1;
                st[sp - 1] -= st[sp];
            }
            Op::Mul => {
                sp -= 1;
                st[sp - 1] *= st[sp];
            }
            Op::Div => {
                sp -= 1;
                st[sp - 1] /= st[sp];
            }
            Op::Rem => {
                sp -= 1;
                st[sp - 1] %= st[sp];
            }
            Op::Pow => {
                sp -= 1;
                st[sp - 1] = st[sp - 1].powf(st[sp]);
            }
            Op::Neg => st[sp - 1] = -st[sp - 1],
            Op::AddC(c) => st[sp - 1] += c,
            Op::RSubC(c) => st[sp - 1] = c - st[sp - 1],
            Op::MulC(c) => st[sp - 1] *= c,
            Op::DivC(c) => st[sp - 1] /= c,
            Op::Square => st[sp - 1] *= st[sp - 1],
            Op::Cube => {
                let v = st[sp - 1];
                st[sp - 1] = v * v * v;
            }
            Op::PowI(n) => st[sp - 1] = powi(st[sp - 1], n),
            Op::F1(f) => st[sp - 1] = f(st[sp - 1]),
            Op::F2(f) => {
                sp -= 1;
                st[sp - 1] = f(st[sp - 1], st[sp]);
            }
            Op::Clamp => {
                sp -= 2;
                st[sp - 1] = st[sp - 1].max(st[sp]).min(st[sp + 1]);
            }
        }
    }
    st[0]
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
        Ok(ImplicitSurface::new(move |p| e.eval(p), bbox))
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
