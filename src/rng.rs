//! A small seeded random number generator: xoshiro256** seeded through SplitMix64, with uniform and normal draws.
//! The same seed gives the same stream on every machine; `derive(seed, stream)` gives independent streams (one per
//! Monte-Carlo run, one per turbulence axis) from one campaign seed.

/// xoshiro256** (Blackman & Vigna), seeded with SplitMix64.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
    spare_normal: Option<u64>,
}

/// One SplitMix64 step: a good 64-bit mix of `x`.
pub fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        let mut x = seed;
        let s = [
            splitmix64(&mut x),
            splitmix64(&mut x),
            splitmix64(&mut x),
            splitmix64(&mut x),
        ];
        Rng {
            s,
            spare_normal: None,
        }
    }

    /// An independent generator for sub-stream `stream` of `seed` (run i of a campaign, axis k of a filter).
    pub fn derive(seed: u64, stream: u64) -> Rng {
        let mut x = seed ^ 0xD1B5_4A32_D192_ED03;
        let a = splitmix64(&mut x);
        let mut y = stream.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ a;
        Rng::new(splitmix64(&mut y))
    }

    /// The seed of sub-stream `stream` of `seed`, as a plain number (for logs and re-runs).
    pub fn derive_seed(seed: u64, stream: u64) -> u64 {
        let mut r = Rng::derive(seed, stream);
        r.next_u64()
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box–Muller; the second value of each pair is kept for the next call).
    pub fn normal(&mut self) -> f64 {
        if let Some(bits) = self.spare_normal.take() {
            return f64::from_bits(bits);
        }
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare_normal = Some((r * s).to_bits());
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_and_normal_have_the_right_moments() {
        let mut r = Rng::new(42);
        let n = 200_000;
        let (mut su, mut sn, mut sn2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            su += r.uniform();
            let z = r.normal();
            sn += z;
            sn2 += z * z;
        }
        let (mu, mn, vn) = (su / n as f64, sn / n as f64, sn2 / n as f64);
        // standard errors: 0.29/sqrt(n) = 6.5e-4, 1/sqrt(n) = 2.2e-3, sqrt(2/n) = 3.2e-3; bounds at 5 sigma
        assert!((mu - 0.5).abs() < 3.3e-3, "{mu}");
        assert!(mn.abs() < 1.1e-2, "{mn}");
        assert!((vn - 1.0).abs() < 1.6e-2, "{vn}");
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        assert_eq!(Rng::derive(7, 3).next_u64(), Rng::derive(7, 3).next_u64());
        assert_ne!(Rng::derive(7, 3).next_u64(), Rng::derive(7, 4).next_u64());
        assert_ne!(Rng::derive(7, 3).next_u64(), Rng::derive(8, 3).next_u64());
    }
}
