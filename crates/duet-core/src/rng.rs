//! Random streams: xoshiro256++ (portable, fast, with a documented algorithm), one stream per
//! trial, keyed by (run seed, generation, genotype index, trial) so that any trial can be
//! re-run on its own and results never depend on evaluation order or thread count.

use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::SplitMix64;

use crate::lanes::Lanes;

/// Identifies one random stream (MODEL 5.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StreamKey {
    pub seed: u64,
    pub generation: u64,
    pub genotype: u64,
    pub trial: u64,
}

/// SplitMix64's finaliser: a bijective, well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl StreamKey {
    pub fn new(seed: u64, generation: u64, genotype: u64, trial: u64) -> Self {
        Self {
            seed,
            generation,
            genotype,
            trial,
        }
    }

    pub fn with_trial(self, trial: u64) -> Self {
        Self { trial, ..self }
    }

    pub(crate) fn hash(self, domain: u64) -> u64 {
        [self.seed, self.generation, self.genotype, self.trial]
            .iter()
            .fold(mix(domain), |h, &part| mix(h ^ part))
    }
}

/// A seeded random stream with the few draws the model needs.
/// One random stream: xoshiro256++ seeded through SplitMix64 as `rand_xoshiro` seeds its
/// `Xoshiro256PlusPlus` (a test checks the two draw the same numbers). Its state is ours so
/// that the engine can carry it in vector lanes (`LaneStreams`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stream([u64; 4]);

impl Stream {
    pub fn new(key: StreamKey) -> Self {
        Self::for_domain(key, 0)
    }

    pub fn for_domain(key: StreamKey, domain: u64) -> Self {
        let mut seeder = SplitMix64::seed_from_u64(key.hash(domain));
        let state = [0; 4].map(|_| seeder.next_u64());
        // an all-zero state is what `rand_xoshiro` replaces by the seed 0's; SplitMix64
        // never gives four zeros in a row
        debug_assert!(state != [0; 4]);
        Stream(state)
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut s = self.0;
        let out = xoshiro_step::<f64>(&mut s);
        self.0 = s;
        out
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn uniform(&mut self) -> f64 {
        f64::unit_interval(self.next_u64())
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in [0, n), without modulo bias worth measuring (n is tiny here).
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }

    /// The factor (1 + u), u uniform in [-amplitude, amplitude] (MODEL 3.4).
    pub fn noise_factor(&mut self, amplitude: f64) -> f64 {
        1.0 + amplitude * (2.0 * self.uniform() - 1.0)
    }

    /// Standard normal deviate (Box-Muller; the second value is discarded to keep the stream simple).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// One step of xoshiro256++ on every lane's state: the output, and the state advanced.
#[inline(always)]
fn xoshiro_step<L: Lanes>(s: &mut [L::Words; 4]) -> L::Words {
    let out = L::add_words(rotate::<L, 23, 41>(L::add_words(s[0], s[3])), s[0]);
    let t = L::shl_words::<17>(s[1]);
    s[2] = L::xor_words(s[2], s[0]);
    s[3] = L::xor_words(s[3], s[1]);
    s[1] = L::xor_words(s[1], s[2]);
    s[0] = L::xor_words(s[0], s[3]);
    s[2] = L::xor_words(s[2], t);
    s[3] = rotate::<L, 45, 19>(s[3]);
    out
}

/// The words rotated left by `K` bits (`R` = 64 - `K`).
#[inline(always)]
fn rotate<L: Lanes, const K: i32, const R: i32>(x: L::Words) -> L::Words {
    L::or_words(L::shl_words::<K>(x), L::shr_words::<R>(x))
}

/// One [`Stream`] per lane, drawn from in the lanes of a mask only, so that every lane's
/// stream gives what it would alone.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneStreams<L: Lanes> {
    s: [L::Words; 4],
}

impl<L: Lanes> LaneStreams<L> {
    pub fn new() -> Self {
        let zero = L::load_words(&[0; 8]);
        Self { s: [zero; 4] }
    }

    /// Lane `k` continues `stream`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, stream: &Stream) {
        for (word, &value) in self.s.iter_mut().zip(&stream.0) {
            let mut all = [0u64; 8];
            L::store_words(*word, &mut all);
            all[k] = value;
            *word = L::load_words(&all);
        }
    }

    /// The next uniform number in [0, 1) of each lane in `draw`; the other lanes' streams
    /// stay where they are (and their lanes of the result mean nothing).
    #[inline(always)]
    pub fn uniform(&mut self, draw: L::Mask) -> L {
        let mut next = self.s;
        let out = xoshiro_step::<L>(&mut next);
        for (s, n) in self.s.iter_mut().zip(next) {
            *s = L::select_words(draw, n, *s);
        }
        L::unit_interval(out)
    }

    /// [`Stream::noise_factor`] lane by lane, for the lanes in `draw`.
    #[inline(always)]
    pub fn noise_factor(&mut self, draw: L::Mask, amplitude: f64) -> L {
        let k = L::splat;
        k(1.0) + k(amplitude) * (k(2.0) * self.uniform(draw) - k(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_key_same_stream_and_neighbouring_keys_differ() {
        let key = StreamKey::new(1, 2, 3, 4);
        let a: Vec<u64> = (0..4)
            .map({
                let mut s = Stream::new(key);
                move |_| s.next_u64()
            })
            .collect();
        let b: Vec<u64> = (0..4)
            .map({
                let mut s = Stream::new(key);
                move |_| s.next_u64()
            })
            .collect();
        assert_eq!(a, b);
        for other in [
            key.with_trial(5),
            StreamKey::new(1, 2, 4, 4),
            StreamKey::new(2, 2, 3, 4),
        ] {
            assert_ne!(Stream::new(other).next_u64(), a[0]);
        }
        assert_ne!(Stream::for_domain(key, 1).next_u64(), a[0]);
    }

    #[test]
    fn the_stream_draws_what_rand_xoshiro_draws() {
        use rand_xoshiro::Xoshiro256PlusPlus;
        for n in 0..200u64 {
            let key = StreamKey::new(n, n * 7, n % 5, n / 3);
            let mut ours = Stream::for_domain(key, n % 3);
            let mut theirs = Xoshiro256PlusPlus::seed_from_u64(key.hash(n % 3));
            for _ in 0..50 {
                assert_eq!(ours.next_u64(), theirs.next_u64());
            }
        }
    }

    #[test]
    fn lane_streams_draw_what_each_stream_draws_alone() {
        fn check<L: Lanes>() {
            let mut lanes = LaneStreams::<L>::new();
            let mut alone: Vec<Stream> = (0..L::WIDTH as u64)
                .map(|k| Stream::new(StreamKey::new(k, 1, 2, 3)))
                .collect();
            for (k, s) in alone.iter().enumerate() {
                lanes.set(k, s);
            }
            for round in 0..2000u32 {
                // lanes draw in different patterns
                let bits = (round.wrapping_mul(2654435761) >> 7) & L::FULL;
                let u = lanes.uniform(L::from_bits(bits));
                let f = lanes.noise_factor(L::from_bits(!bits & L::FULL), 0.1);
                for (k, s) in alone.iter_mut().enumerate() {
                    if bits >> k & 1 != 0 {
                        assert_eq!(u.lane(k).to_bits(), s.uniform().to_bits(), "lane {k}");
                    } else {
                        assert_eq!(
                            f.lane(k).to_bits(),
                            s.noise_factor(0.1).to_bits(),
                            "lane {k}"
                        );
                    }
                }
            }
        }
        check::<f64>();
        check::<crate::lanes::F64x2>();
        check::<crate::lanes::Plain<4>>();
        check::<crate::lanes::Plain<8>>();
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::avx2_available() {
            check::<crate::lanes::F64x4>();
        }
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::avx512_available() {
            check::<crate::lanes::F64x8>();
        }
    }

    #[test]
    fn draws_stay_in_their_ranges() {
        let mut s = Stream::new(StreamKey::default());
        for _ in 0..10_000 {
            let u = s.uniform();
            assert!((0.0..1.0).contains(&u));
            let f = s.noise_factor(0.1);
            assert!((0.9..=1.1).contains(&f));
            assert!(s.below(3) < 3);
        }
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let mut s = Stream::new(StreamKey::default());
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| s.gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }
}
