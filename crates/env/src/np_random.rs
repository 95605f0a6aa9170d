//! NumPy's default generator, bit for bit: `Generator(PCG64(SeedSequence(seed)))` and its
//! `integers(low, high)`, which is what MiniGrid draws its layouts from (Gymnasium's
//! `np_random(seed)`), so that `reset(seed=s)` builds the layout MiniGrid builds for `s`.
//!
//! Written from NumPy's algorithms (numpy 2.4.6: `bit_generator.pyx` SeedSequence,
//! `src/pcg64/pcg64.h`, `src/distributions/distributions.c` `buffered_bounded_lemire_uint32`),
//! checked against NumPy's own outputs (`tests/data/numpy_stream.json`, made by
//! `tools/numpy_stream.py`). Nothing here allocates.

/// NumPy's `SeedSequence` of an integer seed, without spawn keys: a pool of four 32-bit words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; 4],
}

const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;

impl SeedSequence {
    /// The sequence of `seed` (any non-negative integer below 2¹²⁸).
    pub fn new(seed: u128) -> SeedSequence {
        // The seed as 32-bit words, least significant first; 0 is one word. Below 2¹²⁸ there
        // are at most four, so NumPy's mixing of words past the fourth never applies.
        let words: [u32; 4] = std::array::from_fn(|i| (seed >> (32 * i)) as u32);
        let mut hash_const = INIT_A;
        let mut hashmix = |value: u32| {
            let mut v = value ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_A);
            v = v.wrapping_mul(hash_const);
            v ^ (v >> XSHIFT)
        };
        let mix = |x: u32, y: u32| {
            let r = MIX_MULT_L
                .wrapping_mul(x)
                .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
            r ^ (r >> XSHIFT)
        };
        let mut pool = [0u32; 4];
        for (p, &word) in pool.iter_mut().zip(&words) {
            // Past the seed's last word NumPy hashes 0, which the array holds there.
            *p = hashmix(word);
        }
        for src in 0..4 {
            for dst in 0..4 {
                if src != dst {
                    let h = hashmix(pool[src]);
                    pool[dst] = mix(pool[dst], h);
                }
            }
        }
        SeedSequence { pool }
    }

    /// `generate_state(N, np.uint32)`.
    pub fn generate_state_u32<const N: usize>(&self) -> [u32; N] {
        let mut hash_const = INIT_B;
        let mut out = [0u32; N];
        for (k, o) in out.iter_mut().enumerate() {
            let mut v = self.pool[k % 4] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            v = v.wrapping_mul(hash_const);
            *o = v ^ (v >> XSHIFT);
        }
        out
    }
}

/// PCG64 (XSL-RR 128/64) as NumPy seeds and steps it, with its saved 32-bit half.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    inc: u128,
    /// The high half of a 64-bit output whose low half a 32-bit draw took.
    pending: Option<u32>,
}

const PCG_MULT: u128 = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645;

impl Pcg64 {
    /// `PCG64(SeedSequence(seed))`.
    pub fn from_seed(seed: u128) -> Pcg64 {
        let w = SeedSequence::new(seed).generate_state_u32::<8>();
        let u = |k: usize| u64::from(w[2 * k]) | u64::from(w[2 * k + 1]) << 32;
        let initstate = u128::from(u(0)) << 64 | u128::from(u(1));
        let initseq = u128::from(u(2)) << 64 | u128::from(u(3));
        let mut rng = Pcg64 {
            state: 0,
            inc: initseq << 1 | 1,
            pending: None,
        };
        rng.step();
        rng.state = rng.state.wrapping_add(initstate);
        rng.step();
        rng
    }

    fn step(&mut self) {
        self.state = self.state.wrapping_mul(PCG_MULT).wrapping_add(self.inc);
    }

    /// `random_raw()`: one 64-bit output (steps, then XSL-RR of the new state).
    pub fn next_u64(&mut self) -> u64 {
        self.step();
        let s = self.state;
        ((s >> 64) as u64 ^ s as u64).rotate_right((s >> 122) as u32)
    }

    /// NumPy's `next_uint32`: the saved high half if there is one, else the low half of a new
    /// 64-bit output (its high half saved).
    pub fn next_u32(&mut self) -> u32 {
        if let Some(half) = self.pending.take() {
            return half;
        }
        let next = self.next_u64();
        self.pending = Some((next >> 32) as u32);
        next as u32
    }

    /// `Generator.integers(low, high)` (int64, `high` excluded), for ranges below 2³² − 1 (all
    /// MiniGrid asks for): one value, or `low` without a draw when the range holds one.
    ///
    /// # Panics
    /// If `high <= low` or the range is 2³² − 1 or wider (NumPy then draws differently).
    pub fn integers(&mut self, low: i64, high: i64) -> i64 {
        assert!(high > low, "integers({low}, {high}): empty range");
        let range = (high - 1 - low) as u64;
        if range == 0 {
            return low;
        }
        assert!(
            range < 0xFFFF_FFFF,
            "integers: ranges of 2^32 - 1 and more are not needed"
        );
        // Lemire's multiply-shift on 32 bits, with NumPy's rejection.
        let n = range as u32 + 1;
        let mut m = u64::from(self.next_u32()) * u64::from(n);
        let mut leftover = m as u32;
        if leftover < n {
            let threshold = (u32::MAX - range as u32) % n;
            while leftover < threshold {
                m = u64::from(self.next_u32()) * u64::from(n);
                leftover = m as u32;
            }
        }
        low + (m >> 32) as i64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NumPy's outputs for a few seeds (tools/numpy_stream.py): the SeedSequence words, raw
    /// 64-bit outputs, and a sequence of bounded draws sharing one stream.
    #[test]
    fn equals_numpys_generator_bit_for_bit() {
        let text = include_str!("../tests/data/numpy_stream.json");
        let fixture: serde_json::Value = serde_json::from_str(text).unwrap();
        for case in fixture["cases"].as_array().unwrap() {
            // Seeds as strings: some are past 2^64.
            let seed: u128 = case["seed"].as_str().unwrap().parse().unwrap();
            let words: Vec<u32> = case["state_u32"]
                .as_array()
                .unwrap()
                .iter()
                .map(|w| w.as_u64().unwrap() as u32)
                .collect();
            assert_eq!(
                SeedSequence::new(seed).generate_state_u32::<8>().to_vec(),
                words
            );
            let mut raw = Pcg64::from_seed(seed);
            for r in case["raw64"].as_array().unwrap() {
                assert_eq!(raw.next_u64(), r.as_u64().unwrap(), "seed {seed}");
            }
            let mut rng = Pcg64::from_seed(seed);
            for d in case["draws"].as_array().unwrap() {
                let (lo, hi, v) = (
                    d[0].as_i64().unwrap(),
                    d[1].as_i64().unwrap(),
                    d[2].as_i64(),
                );
                assert_eq!(
                    Some(rng.integers(lo, hi)),
                    v,
                    "seed {seed}: integers({lo}, {hi})"
                );
            }
        }
    }
}
