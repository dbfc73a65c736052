//! Spatial sorting: BRIO rounds (Amenta, Choi & Rote 2003), each round sorted along a 3D
//! Hilbert curve on a 2^21 grid over the bounding box.

use glam::DVec3;

use crate::rng::XorShift;

const BITS: u32 = 21;

/// Spreads the low 21 bits of `x` so that bit i lands on bit 3i.
#[inline(always)]
fn spread3(x: u32) -> u64 {
    let mut x = x as u64 & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Hilbert index of a point with integer coordinates < 2^BITS (Skilling's transpose algorithm,
/// branch-free: the data-dependent branches of the textbook version mispredict constantly).
#[inline]
pub(crate) fn hilbert_key(x: [u32; 3]) -> u64 {
    hilbert_key_bits(x, BITS)
}

/// Hilbert index on a 2^bits grid (`bits` <= 21).
#[inline]
pub(crate) fn hilbert_key_bits(mut x: [u32; 3], bits: u32) -> u64 {
    let m = 1u32 << (bits - 1);
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            let set = 0u32.wrapping_sub(((x[i] & q) != 0) as u32);
            let t = (x[0] ^ x[i]) & p & !set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
        q >>= 1;
    }
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    q = m;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub(((x[2] & q) != 0) as u32);
        q >>= 1;
    }
    for v in &mut x {
        *v ^= t;
    }
    // Interleave the transposed form, x[0] holding the most significant bit of each triple.
    (spread3(x[0]) << 2) | (spread3(x[1]) << 1) | spread3(x[2])
}

/// Returns a permutation of `0..points.len()`: a random shuffle split into BRIO rounds of
/// geometrically growing size, each round in Hilbert order.
/// Also returns the rounds as `(start, end)` ranges of the order, first round first.
pub(crate) fn brio_hilbert_order(points: &[DVec3], seed: u64) -> (Vec<u32>, Vec<(usize, usize)>) {
    let n = points.len();
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let ext = (hi - lo).max_element();
    // A grid much finer than the point spacing only costs time: about 16 cells per point
    // spacing along each axis.
    let bits = ((usize::BITS - n.leading_zeros()) / 3 + 4).clamp(4, BITS);
    let scale = if ext > 0.0 {
        ((1u64 << bits) as f64 - 1.0) / ext
    } else {
        0.0
    };
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let g = (*p - lo) * scale;
            (hilbert_key([g.x as u32, g.y as u32, g.z as u32]), i as u32)
        })
        .collect();
    let mut rng = XorShift(seed ^ 0x9E37_79B9_7F4A_7C15 | 1);
    for i in (1..n).rev() {
        let j = rng.below(i + 1);
        keyed.swap(i, j);
    }
    // Rounds: [0,e0) [e0,e1) ... with each round the last (1 - RATIO) part of its prefix.
    const RATIO: f64 = 0.125;
    const THRESHOLD: usize = 256;
    let mut end = n;
    let mut rounds = Vec::new();
    while end > 0 {
        let start = if end >= THRESHOLD {
            (end as f64 * RATIO) as usize
        } else {
            0
        };
        keyed[start..end].sort_unstable_by_key(|k| k.0);
        rounds.push((start, end));
        end = start;
    }
    rounds.reverse();
    (keyed.into_iter().map(|k| k.1).collect(), rounds)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook (branchy) version, as a reference.
    fn hilbert_key_reference(mut x: [u32; 3]) -> u64 {
        let m = 1u32 << (BITS - 1);
        let mut q = m;
        while q > 1 {
            let p = q - 1;
            for i in 0..3 {
                if x[i] & q != 0 {
                    x[0] ^= p;
                } else {
                    let t = (x[0] ^ x[i]) & p;
                    x[0] ^= t;
                    x[i] ^= t;
                }
            }
            q >>= 1;
        }
        x[1] ^= x[0];
        x[2] ^= x[1];
        let mut t = 0;
        q = m;
        while q > 1 {
            if x[2] & q != 0 {
                t ^= q - 1;
            }
            q >>= 1;
        }
        for v in &mut x {
            *v ^= t;
        }
        let mut key = 0u64;
        for b in (0..BITS).rev() {
            for v in &x {
                key = (key << 1) | ((v >> b) & 1) as u64;
            }
        }
        key
    }

    #[test]
    fn branch_free_key_matches_reference() {
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..10000 {
            let x = [0, 1, 2].map(|_| rng.below(1 << BITS) as u32);
            assert_eq!(hilbert_key(x), hilbert_key_reference(x));
        }
    }

    #[test]
    fn hilbert_keys_are_a_bijection_on_a_small_grid_and_local() {
        // On the coarse 2^1 grid scaled up, consecutive keys must be grid neighbours.
        let s = 1u32 << (BITS - 2);
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..4 {
            for y in 0..4 {
                for z in 0..4 {
                    let c = [x * s, y * s, z * s];
                    cells.push((hilbert_key(c), [x, y, z]));
                }
            }
        }
        cells.sort();
        cells.dedup_by_key(|c| c.0);
        assert_eq!(cells.len(), 64);
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|i| w[0].1[i].abs_diff(w[1].1[i])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
        }
    }

    #[test]
    fn order_is_a_permutation() {
        let mut rng = crate::rng::SplitMix64::new(7);
        let pts: Vec<DVec3> = (0..5000)
            .map(|_| {
                DVec3::new(
                    rng.below(1000) as f64,
                    rng.below(1000) as f64,
                    rng.below(1000) as f64,
                )
            })
            .collect();
        let (mut o, rounds) = brio_hilbert_order(&pts, 1);
        assert_eq!(rounds.first().map(|r| r.0), Some(0));
        assert_eq!(rounds.last().map(|r| r.1), Some(5000));
        assert!(rounds.windows(2).all(|w| w[0].1 == w[1].0));
        o.sort();
        assert!(o.iter().enumerate().all(|(i, &v)| v as usize == i));
    }
}
