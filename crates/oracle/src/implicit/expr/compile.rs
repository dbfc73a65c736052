//! Compilation of a syntax tree to stack bytecode: constant folding, integer powers as
//! multiplications, operations with a constant operand fused into one instruction.

use super::parser::{BinOp, Func, Node};
use super::singular::Singular;

/// Evaluates the constant subtrees of `n`.
pub(super) fn fold(n: Node) -> Node {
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
                    Func::F1(g, ..) => g(v[0]),
                    Func::F2(g, _) => g(v[0], v[1]),
                    Func::Pow => v[0].powf(v[1]),
                    Func::Abs => v[0].abs(),
                    Func::Min => v[1..].iter().fold(v[0], |acc, &x| acc.min(x)),
                    Func::Max => v[1..].iter().fold(v[0], |acc, &x| acc.max(x)),
                    Func::Clamp => v[0].max(v[1]).min(v[2]),
                }),
                None => Node::Call(f, args),
            }
        }
        n => n,
    }
}

/// A stack-machine instruction.
#[derive(Clone, Copy, Debug)]
pub(super) enum Op {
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
    /// A one-argument function and its interval shape.
    F1(fn(f64) -> f64, super::interval::Shape, Singular),
    /// A two-argument function and where it is not smooth.
    F2(fn(f64, f64) -> f64, Singular),
    /// `|top|`, a kink: one branch choice (`top ≥ 0`).
    Abs,
    /// `min(a, b)` of the two top entries, a kink: one branch choice (`a` chosen).
    Min,
    /// `max(a, b)`, likewise.
    Max,
    /// `clamp(v, lo, hi)` = `min(max(v, lo), hi)`: two branch choices.
    Clamp,
}

/// Emits the bytecode of a tree, tracking the stack depth it needs.
pub(super) struct Compiler {
    pub(super) ops: Vec<Op>,
    pub(super) depth: usize,
    pub(super) max_depth: usize,
    /// Whether a function that is not smooth wherever it is defined was emitted (see
    /// [`super::Expr::has_singular_functions`]).
    pub(super) singular: bool,
}

impl Compiler {
    fn push(&mut self, op: Op, delta: isize) {
        self.ops.push(op);
        self.depth = (self.depth as isize + delta) as usize;
        self.max_depth = self.max_depth.max(self.depth);
    }

    pub(super) fn emit(&mut self, n: &Node) {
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
                        n => {
                            // A negative power has a pole.
                            self.singular |= n < 0;
                            Op::PowI(n)
                        }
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
                (BinOp::Div, a, Node::Num(c)) if *c != 0.0 => {
                    self.emit(a);
                    self.push(Op::DivC(*c), 0);
                }
                (op, a, b) => {
                    // A quotient has poles, a remainder jumps, a real power has an
                    // infinite slope or a pole at zero.
                    self.singular |= matches!(op, BinOp::Div | BinOp::Rem | BinOp::Pow);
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
                Func::F1(g, shape, singular) => {
                    self.singular |= *singular != Singular::Never;
                    self.emit(&args[0]);
                    self.push(Op::F1(*g, *shape, *singular), 0);
                }
                Func::Pow => {
                    // As `^` with an operand that is not a constant integer, including its
                    // infinite slope or pole at zero.
                    self.singular = true;
                    self.emit(&args[0]);
                    self.emit(&args[1]);
                    self.push(Op::Pow, -1);
                }
                Func::F2(g, singular) => {
                    // atan2, hypot, mod: each has points where it is not smooth.
                    self.singular |= *singular != Singular::Never;
                    self.emit(&args[0]);
                    self.emit(&args[1]);
                    self.push(Op::F2(*g, *singular), -1);
                }
                Func::Abs => {
                    self.emit(&args[0]);
                    self.push(Op::Abs, 0);
                }
                Func::Min | Func::Max => {
                    let op = if matches!(f, Func::Min) {
                        Op::Min
                    } else {
                        Op::Max
                    };
                    self.emit(&args[0]);
                    for a in &args[1..] {
                        self.emit(a);
                        self.push(op, -1);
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
