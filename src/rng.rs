//! The one source of randomness: a seeded PCG stream passed by `&mut` to whoever draws.
//!
//! A named algorithm (PCG-64 MCG, not `StdRng`, whose algorithm may change between rand
//! versions) and our own samplers on top of raw `u64`s, so that the same seed gives the same
//! numbers on any machine and with any version of rand's distribution code.

use rand::{Rng as _, SeedableRng};

/// The RNG every pass takes.
pub type Rng = rand_pcg::Pcg64Mcg;

/// A fresh stream from a seed.
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}

/// A uniform real in [0, 1), from the top 53 bits of one draw.
pub fn unit(rng: &mut Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform real in [lo, hi).
pub fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit(rng)
}

/// A uniform integer in 0..n (n > 0), without modulo bias (Lemire's method).
pub fn below(rng: &mut Rng, n: u64) -> u64 {
    assert!(n > 0, "below(0)");
    let mut m = (rng.next_u64() as u128) * (n as u128);
    let mut low = m as u64;
    if low < n {
        let threshold = n.wrapping_neg() % n;
        while low < threshold {
            m = (rng.next_u64() as u128) * (n as u128);
            low = m as u64;
        }
    }
    (m >> 64) as u64
}

/// True with probability p.
pub fn chance(rng: &mut Rng, p: f64) -> bool {
    unit(rng) < p
}

/// A normal deviate (Box–Muller; one draw of the pair is used, so each call takes two draws).
pub fn normal(rng: &mut Rng, mean: f64, sd: f64) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]
    let u2 = unit(rng);
    mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream() {
        let mut a = seeded(7);
        let mut b = seeded(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn samplers_stay_in_range_and_centre() {
        let mut r = seeded(1);
        let n = 20_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = uniform(&mut r, 2.0, 4.0);
            assert!((2.0..4.0).contains(&u));
            assert!(below(&mut r, 5) < 5);
            sum += normal(&mut r, 1.0, 2.0);
        }
        assert!((sum / n as f64 - 1.0).abs() < 0.1);
    }
}
