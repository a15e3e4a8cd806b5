//! Helpers shared by the integration tests.

use graspcore::{Region, Segment};

/// A planar segment region from `a` to `b`.
#[allow(dead_code)] // each test binary uses its own subset
pub fn seg(a: [f64; 2], b: [f64; 2]) -> Region {
    Region::Segment(Segment::new([a[0], a[1], 0.0], [b[0], b[1], 0.0]))
}

/// A small deterministic generator (xorshift) so the tests need no extra crate.
pub struct Rng(pub u64);

#[allow(dead_code)] // each test binary uses its own subset
impl Rng {
    /// Uniform in `[0, 1)`.
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// Uniform in `0..n`.
    pub fn pick(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}
