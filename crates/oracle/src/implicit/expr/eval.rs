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

/// Runs `ops` at `p` on the stack `st` (at least the compiled maximum depth).
#[inline]
pub(super) fn run(ops: &[Op], p: DVec3, st: &mut [f64]) -> f64 {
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
