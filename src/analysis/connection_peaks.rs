//! One connection's running peaks over a run: the force and moment magnitudes at the arm's root
//! and at its vehicle joint, and the worst interaction `|F|/F_r + |M|/M_r` with its end and time
//! ([`crate::analysis::metrics::interaction`]).
//!
//! A step's loads arrive as wrenches; their magnitudes are square roots and the interaction
//! takes a division per rated term, which a campaign run would evaluate at each of its 4000
//! steps for every connection. The accumulator keeps the same results without most of them:
//! - `sqrt` rounds monotonically, so the largest magnitude is the root of the largest square
//!   (taken at the end), and a sample can raise the timed peak force only when its square is
//!   larger than the peak's (its root is then compared as before);
//! - by Cauchy-Schwarz `(f/F_r + m/M_r)^2 <= 2 (f^2/F_r^2 + m^2/M_r^2)`, so an end whose bound,
//!   from the squares and the ratings' inverses, lies below the worst interaction so far by a
//!   margin of 1e-9 (far more than the round-off of either side) cannot raise it and is not
//!   evaluated; any other end is, exactly as before.
//!
//! Every result is bit for bit the direct evaluation's (a test compares them on random load
//! histories at every scale, with non-finite samples).

use crate::analysis::metrics::{ArmEnd, interaction};
use crate::base::math::Vector6;
use crate::fleet::Rating;

/// The interaction bound's relative margin over its round-off.
const MARGIN: f64 = 1e-9;
/// The least worst interaction the bound is used against: below it the squares could be
/// subnormal, where their relative round-off is not bounded (every end is then evaluated).
const LEAST_WORST: f64 = 1e-100;
/// The largest rating inverse (1/N, 1/(N m)) the bound is used with, for the same reason.
const LARGEST_INVERSE: f64 = 1e100;

/// The running peaks of one connection (see the module's documentation).
#[derive(Debug, Clone)]
pub(crate) struct ConnectionPeaks {
    rating: Rating,
    /// `1 / F_r` and `1 / M_r` (0 for a term without a rating), when both are at most
    /// [`LARGEST_INVERSE`] (else `None`: every end is evaluated).
    inverse: Option<(f64, f64)>,
    /// The root's largest force magnitude (N), its square and its time (s).
    peak_force: f64,
    peak_force_square: f64,
    time_of_peak_force: f64,
    /// The largest squares of the root's moment (N^2 m^2), the joint's force (N^2) and moment.
    peak_moment_square: f64,
    joint_peak_force_square: f64,
    joint_peak_moment_square: f64,
    /// (interaction, end, time) of the worst sample so far.
    worst: Option<(f64, ArmEnd, f64)>,
    /// How many ends took their interaction (the others the bound kept out), for the tests.
    #[cfg(test)]
    evaluated: usize,
}

/// The squared force and moment magnitudes of a wrench `[f; m]`.
#[inline]
fn squares(w: &Vector6) -> (f64, f64) {
    (w[0] * w[0] + w[1] * w[1] + w[2] * w[2], w[3] * w[3] + w[4] * w[4] + w[5] * w[5])
}

/// `*acc = max(*acc, x)`, never taking a NaN (as the metrics' running maxima).
#[inline]
fn raise(acc: &mut f64, x: f64) {
    if x > *acc {
        *acc = x;
    }
}

impl ConnectionPeaks {
    /// Empty peaks for a connection rated `rating`.
    pub(crate) fn new(rating: Rating) -> Self {
        let inv = |r: Option<f64>| r.map_or(0.0, |r| 1.0 / r);
        let (f, m) = (inv(rating.force), inv(rating.moment));
        let usable = |x: f64| (0.0..=LARGEST_INVERSE).contains(&x);
        Self {
            rating,
            inverse: (usable(f) && usable(m)).then_some((f, m)),
            peak_force: 0.0,
            peak_force_square: 0.0,
            time_of_peak_force: 0.0,
            peak_moment_square: 0.0,
            joint_peak_force_square: 0.0,
            joint_peak_moment_square: 0.0,
            worst: None,
            #[cfg(test)]
            evaluated: 0,
        }
    }

    /// Take the sample at time `t` (s) whose load at the root is `root` and at the vehicle
    /// joint `joint` (force, moment). Returns `false` when a magnitude is not finite (the sample
    /// is taken all the same, as the direct evaluation takes it).
    #[inline]
    pub(crate) fn add(&mut self, t: f64, root: &Vector6, joint: &Vector6) -> bool {
        let ((f2, m2), (fj2, mj2)) = (squares(root), squares(joint));
        // (the root of a square is finite exactly when the square is)
        let finite = f2.is_finite() && m2.is_finite() && fj2.is_finite() && mj2.is_finite();
        if f2 > self.peak_force_square {
            let f = f2.sqrt();
            if f > self.peak_force {
                (self.peak_force, self.peak_force_square, self.time_of_peak_force) = (f, f2, t);
            }
        }
        raise(&mut self.peak_moment_square, m2);
        raise(&mut self.joint_peak_force_square, fj2);
        raise(&mut self.joint_peak_moment_square, mj2);
        for (end, (f2, m2)) in [(ArmEnd::Root, (f2, m2)), (ArmEnd::Joint, (fj2, mj2))] {
            if let (Some((w, _, _)), Some((a, b))) = (self.worst, self.inverse)
                && w >= LEAST_WORST
                && 2.0 * (f2 * a * a + m2 * b * b) * (1.0 + MARGIN) < w * w
            {
                continue;
            }
            #[cfg(test)]
            {
                self.evaluated += 1;
            }
            if let Some(u) = interaction(f2.sqrt(), m2.sqrt(), self.rating)
                && self.worst.is_none_or(|w| u > w.0)
            {
                self.worst = Some((u, end, t));
            }
        }
        finite
    }

    /// The root's largest force magnitude (N) and its time (s).
    pub(crate) fn peak_force(&self) -> (f64, f64) {
        (self.peak_force, self.time_of_peak_force)
    }

    /// The largest moment magnitude at the root (N m), force and moment magnitudes at the joint.
    pub(crate) fn peak_moment_and_joint(&self) -> (f64, f64, f64) {
        (self.peak_moment_square.sqrt(), self.joint_peak_force_square.sqrt(), self.joint_peak_moment_square.sqrt())
    }

    /// (interaction, end, time) of the worst sample (`None` without ratings or samples).
    pub(crate) fn worst(&self) -> Option<(f64, ArmEnd, f64)> {
        self.worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct evaluation the accumulator replaces: every magnitude's root and every end's
    /// interaction at every sample.
    #[derive(Default)]
    struct Direct {
        peak_f: f64,
        t_peak_f: f64,
        peak_m: f64,
        joint_f: f64,
        joint_m: f64,
        worst: Option<(f64, ArmEnd, f64)>,
    }

    impl Direct {
        fn add(&mut self, rating: Rating, t: f64, w: &Vector6, j: &Vector6) -> bool {
            let mag = |w: &Vector6| {
                ((w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt(), (w[3] * w[3] + w[4] * w[4] + w[5] * w[5]).sqrt())
            };
            let ((f, m), (fj, mj)) = (mag(w), mag(j));
            if f > self.peak_f {
                (self.peak_f, self.t_peak_f) = (f, t);
            }
            raise(&mut self.peak_m, m);
            raise(&mut self.joint_f, fj);
            raise(&mut self.joint_m, mj);
            for (end, (ff, mm)) in [(ArmEnd::Root, (f, m)), (ArmEnd::Joint, (fj, mj))] {
                if let Some(u) = interaction(ff, mm, rating)
                    && self.worst.is_none_or(|w| u > w.0)
                {
                    self.worst = Some((u, end, t));
                }
            }
            f.is_finite() && m.is_finite() && fj.is_finite() && mj.is_finite()
        }
    }

    fn bits(w: Option<(f64, ArmEnd, f64)>) -> Option<(u64, ArmEnd, u64)> {
        w.map(|(u, e, t)| (u.to_bits(), e, t.to_bits()))
    }

    #[test]
    fn the_peaks_are_bit_for_bit_the_direct_evaluations() {
        let mut rng = crate::base::test_lcg::Lcg::new(0x2545_F491_4F6C_DD1D_u64);
        let mut unit = || rng.unit();
        let ratings = [
            Rating { force: Some(1500.0), moment: Some(600.0) },
            Rating { force: Some(1500.0), moment: None },
            Rating { force: None, moment: Some(0.25) },
            Rating { force: None, moment: None },
            Rating { force: Some(1e-120), moment: Some(3.0) },
            Rating { force: Some(f64::INFINITY), moment: Some(7.0) },
        ];
        let (mut evaluated, mut samples) = (0, 0);
        for (h, &rating) in ratings.iter().cycle().take(120).enumerate() {
            // a load history of one scale (tiny to huge), slowly varying with jumps, so that
            // the worst is raised early and rarely later (most ends are bounded away)
            let scale = 10f64.powi((h % 12) as i32 * 30 - 170);
            let (mut acc, mut direct) = (ConnectionPeaks::new(rating), Direct::default());
            let mut level = [0.0f64; 12];
            for k in 0..400 {
                for l in level.iter_mut() {
                    *l = if unit() < 0.02 { 2.0 * unit() - 1.0 } else { *l + 0.05 * (unit() - 0.5) };
                }
                let mut w = Vector6::from_fn(|i, _| scale * level[i]);
                let mut j = Vector6::from_fn(|i, _| scale * level[6 + i] * 0.7);
                match (h + k) % 97 {
                    0 => w[1] = f64::NAN,
                    1 => j[4] = f64::INFINITY,
                    2 => w = Vector6::zeros(),
                    3 => j = -w,
                    _ => {}
                }
                let t = 0.01 * k as f64;
                assert_eq!(acc.add(t, &w, &j), direct.add(rating, t, &w, &j), "history {h}, sample {k}");
                samples += 1;
                let (f, tf) = acc.peak_force();
                let (m, fj, mj) = acc.peak_moment_and_joint();
                assert_eq!(
                    [f, tf, m, fj, mj].map(f64::to_bits),
                    [direct.peak_f, direct.t_peak_f, direct.peak_m, direct.joint_f, direct.joint_m].map(f64::to_bits),
                    "history {h} ({rating:?}, scale {scale:e}), sample {k}"
                );
                assert_eq!(
                    bits(acc.worst()),
                    bits(direct.worst),
                    "history {h} ({rating:?}, scale {scale:e}), sample {k}"
                );
            }
            evaluated += acc.evaluated;
        }
        // the bound kept ends out (each sample has two)
        assert!(samples == 48_000 && evaluated < 3 * samples / 2, "{evaluated} ends of {samples} samples evaluated");
    }

    #[test]
    fn after_its_peak_a_load_well_below_it_takes_no_interaction() {
        let rating = Rating { force: Some(1500.0), moment: Some(600.0) };
        let mut acc = ConnectionPeaks::new(rating);
        let load = |s: f64| Vector6::new(300.0 * s, -20.0, 5.0, 10.0 * s, 40.0 * s, -3.0);
        acc.add(0.0, &load(1.0), &load(0.8));
        // (the joint's end, below the root's just taken, is already bounded away)
        let worst = acc.worst();
        assert_eq!(acc.evaluated, 1);
        for k in 1..1000 {
            // at most 0.6 of the peak's interaction: the bound (at most sqrt(2) times it) stays below
            acc.add(0.01 * k as f64, &load(0.6 - 0.3 * (k as f64 * 0.1).sin().abs()), &load(0.4));
        }
        assert_eq!(acc.evaluated, 1);
        assert_eq!(bits(acc.worst()), bits(worst));
        // a sample near the peak is evaluated (and raises the worst)
        acc.add(10.0, &load(1.01), &load(0.1));
        assert_eq!(acc.evaluated, 2);
        assert_eq!(acc.worst().map(|w| (w.1, w.2)), Some((ArmEnd::Root, 10.0)));
    }
}
