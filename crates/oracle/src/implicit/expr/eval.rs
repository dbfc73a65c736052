//! The bytecode interpreter.

use glam::DVec3;

use super::compile::Op;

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

/// How the kinks (`abs`, `min`, `max`, `clamp`) choose their branch. Each kink asks once per
/// evaluation, in bytecode order, with the branch its operands select (`natural`); the
/// answer is the branch taken.
pub(super) trait Kinks {
    /// The branch taken at the next kink.
    fn pick(&mut self, natural: bool) -> bool;
}

/// Every kink takes the branch its operands select: plain evaluation.
pub(super) struct Natural;

impl Kinks for Natural {
    #[inline(always)]
    fn pick(&mut self, natural: bool) -> bool {
        natural
    }
}

/// Records the branches selected, in order.
pub(super) struct Record<'a>(pub &'a mut Vec<bool>);

impl Kinks for Record<'_> {
    #[inline]
    fn pick(&mut self, natural: bool) -> bool {
        self.0.push(natural);
        natural
    }
}

/// Takes the given branches, in order (the natural one past their end).
pub(super) struct Forced<'a> {
    pub branches: &'a [bool],
    pub at: usize,
}

impl Kinks for Forced<'_> {
    #[inline]
    fn pick(&mut self, natural: bool) -> bool {
        let b = self.branches.get(self.at).copied().unwrap_or(natural);
        self.at += 1;
        b
    }
}

/// `min(a, b)` (`smaller`) or `max(a, b)` with the branch chosen by `kinks`; the natural
/// branch is `f64::min`/`f64::max`'s (a NaN operand loses).
#[inline(always)]
fn pick2(a: f64, b: f64, smaller: bool, kinks: &mut impl Kinks) -> f64 {
    let left = if smaller { a <= b } else { a >= b } || b.is_nan();
    if kinks.pick(left) {
        a
    } else {
        b
    }
}

/// Runs `ops` at `p` on the stack `st` (at least the compiled maximum depth), the kinks'
/// branches chosen by `kinks`.
#[inline]
pub(super) fn run_with(ops: &[Op], p: DVec3, st: &mut [f64], kinks: &mut impl Kinks) -> f64 {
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
            Op::F1(f, ..) => st[sp - 1] = f(st[sp - 1]),
            Op::F2(f, _) => {
                sp -= 1;
                st[sp - 1] = f(st[sp - 1], st[sp]);
            }
            Op::Abs => {
                let v = st[sp - 1];
                let positive = !(v < 0.0);
                let take = kinks.pick(positive);
                st[sp - 1] = if take == positive {
                    v.abs()
                } else if take {
                    v
                } else {
                    -v
                };
            }
            Op::Min | Op::Max => {
                sp -= 1;
                st[sp - 1] = pick2(st[sp - 1], st[sp], matches!(op, Op::Min), kinks);
            }
            Op::Clamp => {
                sp -= 2;
                let low = pick2(st[sp - 1], st[sp], false, kinks);
                st[sp - 1] = pick2(low, st[sp + 1], true, kinks);
            }
        }
    }
    st[0]
}
