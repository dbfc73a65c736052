//! Deterministic, dependency-free pseudo-random generators: a seed reproduces a run on every
//! platform.
//!
//! [`SplitMix64`] is the workspace's generator: use it for every new need (sampling, shuffles,
//! jitter). `XorShift` (crate-private) stays only for the triangulation's own choices — the
//! BRIO shuffle and the direction of each walk step — because the meshes built on top depend
//! on that exact sequence: the walk's stopping tet among several valid ones (for points outside
//! the hull) decides tet ids, and refinement order follows them. Replacing it by `SplitMix64`
//! changes the meshers' outputs (e.g. the implicit sphere at size 0.1 gets 815 vertices instead
//! of 820), which a refactoring must not do.

/// SplitMix64 (Steele, Lea & Flood, *Fast splittable pseudorandom number generators*, 2014):
/// a 64-bit state advanced by a Weyl increment and scrambled by a mixing function.
///
/// Not for cryptography. The same seed always gives the same sequence; callers whose outputs
/// must stay reproducible (sampling, BRIO shuffles, walk randomisation) rely on that.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed` (any value, zero included).
    #[inline]
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed ^ 0x5851_f42d_4c95_7f2d)
    }

    /// The next 64 uniformly distributed bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 random bits).
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `0..n` (by multiply-shift of 32 random bits; `n` below 2^32).
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }
}

/// Marsaglia's xorshift64 (shifts 13, 7, 17): the triangulation's walk and BRIO generator.
///
/// The state must not be zero (it would stay zero); seeds are or-ed with 1.
#[derive(Clone, Debug)]
pub(crate) struct XorShift(pub u64);

impl XorShift {
    /// The next 64 bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }

    /// Uniform in `0..n` (by multiply-shift of 32 random bits; `n` below 2^32).
    #[inline(always)]
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_sequence() {
        // The reference SplitMix64 (state 0 after the seed mix) starts with these outputs.
        let mut r = SplitMix64::new(0x5851_f42d_4c95_7f2d);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(r.next_u64(), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn ranges() {
        let mut r = SplitMix64::new(1);
        for _ in 0..10_000 {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x));
            assert!(r.below(7) < 7);
        }
    }
}
