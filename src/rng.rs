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

/// The independent streams drawn from one seed, one per consumer, so that no two consumers
/// share numbers and one that draws more changes no other's draws. Each is a tag and an item
/// (the partition, the rollout, …) mixed into the seed ([`stream`]); the tags are fixed (a
/// new consumer takes a new one), since every emitted domain depends on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Partitioning: the overlap test's subsamples.
    Partition,
    /// The precondition classifier of partition `p`.
    Precondition(usize),
    /// The effect density of partition `p`'s outcome `o` (`p` × 1000 + `o`: distinct while
    /// a partition has fewer than 1000 outcomes).
    Effect(usize, usize),
    /// Factors and symbols.
    Symbols,
    /// The operators of partition `p`.
    Operators(usize),
    /// The initial state and the goal.
    InitGoal,
    /// The goal classifier learned from the experience's goal transitions.
    GoalFromData,
    /// Rollout `r` of a run in the world.
    Rollout(usize),
    /// The refinement loop's collection at surprises.
    Refine,
}

impl Stream {
    /// The tag and the item of this stream.
    fn tag_item(self) -> (u64, u64) {
        match self {
            Stream::Partition => (1, 0),
            Stream::Precondition(p) => (2, p as u64),
            Stream::Effect(p, o) => (3, (p * 1000 + o) as u64),
            Stream::Symbols => (4, 0),
            Stream::Operators(p) => (5, p as u64),
            Stream::InitGoal => (6, 0),
            Stream::GoalFromData => (7, 0),
            Stream::Rollout(r) => (100, r as u64),
            Stream::Refine => (200, 0),
        }
    }
}

/// The stream `s` of `seed`: SplitMix64's finaliser over the seed, the tag and the item.
pub fn stream(seed: u64, s: Stream) -> Rng {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    let (tag, i) = s.tag_item();
    seeded(mix(seed ^ mix(tag.wrapping_mul(0x1_0000_0001) ^ mix(i))))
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
