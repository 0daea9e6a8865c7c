//! The random numbers of the resampling methods: xoshiro256++ (Blackman and
//! Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS 2021),
//! one independent generator per replicate, seeded from `(seed, stream,
//! replicate)` through SplitMix64.
//!
//! Keying every replicate by its index is what makes the results independent
//! of the thread count: replicate `b` draws the same numbers whichever thread
//! computes it and in whatever order. The generator is written out here (a
//! dozen lines) rather than taken from a crate so that the stream for a seed
//! is part of this crate's contract and cannot change with a dependency
//! update: the same seed gives the same intervals in every release.

/// Stream tag of the (paired) bootstrap resamples.
pub(crate) const STREAM_BOOTSTRAP: u64 = 0x626f_6f74; // "boot"
/// Stream tag of the permutation (approximate randomisation) test.
pub(crate) const STREAM_PERMUTATION: u64 = 0x7065_726d; // "perm"

/// SplitMix64 (Steele, Lea, Flood 2014): one step of the state and its output.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A xoshiro256++ generator.
#[derive(Debug, Clone)]
pub(crate) struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// The generator of replicate `index` of stream `stream` under `seed`:
    /// the key is hashed word by word with SplitMix64, and the four state
    /// words are the next four SplitMix64 outputs (never all zero in practice;
    /// a zero state is replaced all the same).
    pub(crate) fn for_replicate(seed: u64, stream: u64, index: u64) -> Self {
        let mut h = seed;
        let mut key = splitmix64(&mut h);
        key ^= stream;
        let mut h2 = key;
        key = splitmix64(&mut h2) ^ index;
        let mut sm = key;
        let mut s = [0u64; 4];
        for w in &mut s {
            *w = splitmix64(&mut sm);
        }
        if s == [0; 4] {
            s[0] = 1;
        }
        Self { s }
    }

    /// The next 64 random bits.
    #[inline]
    pub(crate) fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform integer in `0..n` without bias (Lemire, "Fast random integer
    /// generation in an interval", ACM TOMACS 2019).
    ///
    /// # Panics
    /// If `n == 0`.
    #[inline]
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "empty range");
        let mut m = u128::from(self.next_u64()) * u128::from(n);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = u128::from(self.next_u64()) * u128::from(n);
            }
        }
        (m >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_matches_the_reference_implementation() {
        // State {1, 2, 3, 4}: the first outputs of the C reference
        // implementation (xoshiro256plusplus.c).
        let mut r = Rng { s: [1, 2, 3, 4] };
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [41943041, 58720359, 3588806011781223, 3591011842654386]
        );
    }

    #[test]
    fn splitmix_matches_the_reference_implementation() {
        // splitmix64.c with x = 1234567: first outputs.
        let mut s = 1234567u64;
        assert_eq!(splitmix64(&mut s), 6457827717110365317);
        assert_eq!(splitmix64(&mut s), 3203168211198807973);
    }

    #[test]
    fn replicates_are_keyed_and_uniform() {
        let a: Vec<u64> = {
            let mut r = Rng::for_replicate(7, STREAM_BOOTSTRAP, 3);
            (0..8).map(|_| r.next_u64()).collect()
        };
        let mut r = Rng::for_replicate(7, STREAM_BOOTSTRAP, 3);
        assert_eq!(a, (0..8).map(|_| r.next_u64()).collect::<Vec<_>>());
        let mut other = Rng::for_replicate(7, STREAM_BOOTSTRAP, 4);
        assert_ne!(a[0], other.next_u64());
        let mut other = Rng::for_replicate(7, STREAM_PERMUTATION, 3);
        assert_ne!(a[0], other.next_u64());
        // below(n): every value appears, roughly equally often.
        let mut r = Rng::for_replicate(1, 2, 3);
        let mut hist = [0u32; 7];
        for _ in 0..70_000 {
            hist[r.below(7) as usize] += 1;
        }
        for h in hist {
            // Binomial sd ≈ 93; 6 sd.
            assert!((h as i64 - 10_000).abs() < 560, "{hist:?}");
        }
        assert_eq!(Rng::for_replicate(0, 0, 0).below(1), 0);
    }
}
