//! The seeded generator.

/// SplitMix64 (Steele, Lea, Flood 2014): every test campaign is reproducible from its seed.
/// `SplitMix64::new(seed)` starts from the state `seed`, so its stream is the textbook one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed (any value, including 0).
    #[must_use]
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in the open interval `(0, 1)`: the top 53 bits and a half.
    pub fn open_unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Uniform in `[-1, 1)`.
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.unit() - 1.0
    }

    /// Uniform in `0..n` (`n > 0`; the modulo bias is irrelevant for test campaigns).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// `1.0` or `-1.0`, with probability ½ each.
    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 0 { 1.0 } else { -1.0 }
    }

    /// A good value `good·u` or, with probability ½, a hostile one aimed at the range `good`:
    /// [`mixed`](crate::mixed) for a scalar whose largest value is `f64::MAX` (in `f32` the
    /// `f64`-sized kinds become ±∞ on conversion, and ±1e39 overflows).
    pub fn mixed(&mut self, good: f64) -> f64 {
        crate::mixed(self, good, f64::MAX)
    }

    /// `N` independent [`mixed`](Self::mixed) values.
    pub fn mixed_array<const N: usize>(&mut self, good: f64) -> [f64; N] {
        core::array::from_fn(|_| self.mixed(good))
    }

    /// A standard normal sample (Box–Muller on two [`open_unit`](Self::open_unit) draws, the
    /// cosine half).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.open_unit(), self.open_unit());
        (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
    }
}
