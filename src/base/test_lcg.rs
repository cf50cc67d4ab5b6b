//! A 64-bit linear congruential generator for the tests' random inputs (Knuth's MMIX
//! constants): reproducible sequences without a dependency, not for anything statistical.

/// The generator's state.
pub(crate) struct Lcg(u64);

impl Lcg {
    /// A generator starting from `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next state.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        self.0
    }

    /// A uniform number in `[0, 1)` from the top 53 bits of the next state.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sequence_is_the_mmix_recurrence_and_units_lie_in_zero_one() {
        let mut g = Lcg::new(1);
        assert_eq!(g.next_u64(), 6_364_136_223_846_793_005u64.wrapping_add(1_442_695_040_888_963_407));
        let mut g = Lcg::new(7);
        assert!((0..10_000).map(|_| g.unit()).all(|u| (0.0..1.0).contains(&u)));
        assert_eq!(Lcg::new(0).unit(), (1_442_695_040_888_963_407u64 >> 11) as f64 / (1u64 << 53) as f64);
    }
}
