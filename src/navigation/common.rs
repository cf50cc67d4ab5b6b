//! What every sensor shares: the vehicle's true state, the mounting, the sensor kinds, the
//! per-instance random seed, the sample clock and the spec checks.

use serde::Deserialize;

use crate::base::math::{Matrix3, Vector3, Vector6};
use crate::environment::fast_math::sin_cos as fast_sin_cos;
use crate::model::kinematics::{rzyx, rzyx_sc};
use crate::model::member_state::MemberState;

/// The true state of one vehicle at one instant, the input of every sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleTruth {
    /// Time, s.
    pub t: f64,
    /// Pose of the vehicle origin: `[x, y, z, phi, theta, psi]`, NED position (m, `z` down)
    /// and zyx Euler angles of the vehicle axes (rad).
    pub eta: Vector6,
    /// Velocity over ground `[u, v, w, p, q, r]` in the vehicle's own axes, m/s and rad/s.
    pub nu: Vector6,
    /// Time derivative of `nu` (Fossen's `nu_dot`, the derivative of the body-axis components),
    /// m/s^2 and rad/s^2. The inertial acceleration of the origin in vehicle axes is
    /// `nu_dot[0..3] + omega x v`; [`VehicleTruth::from_member_state`] converts from it.
    pub nu_dot: Vector6,
    /// Depth of the seabed below `z = 0`, m (positive down). `f64::INFINITY` for no bottom.
    pub water_depth: f64,
    /// Surface elevation above the vehicle's horizontal position, m, positive **up** (a crest):
    /// the water surface there lies at `z = -surface_elevation`.
    pub surface_elevation: f64,
}

impl VehicleTruth {
    /// A vehicle at rest at NED position `(x, y, z)` with level attitude and heading 0, over
    /// a seabed at `water_depth` (m) and a calm surface.
    pub fn at_rest(t: f64, x: f64, y: f64, z: f64, water_depth: f64) -> Self {
        Self {
            t,
            eta: Vector6::new(x, y, z, 0.0, 0.0, 0.0),
            nu: Vector6::zeros(),
            nu_dot: Vector6::zeros(),
            water_depth,
            surface_elevation: 0.0,
        }
    }

    /// The truth of a member (vehicle) from [`crate::model::member_state::member_state`], whose
    /// `acceleration` is the **inertial** acceleration of the member origin in its own axes:
    /// `nu_dot = a - omega x v` for the linear part, the angular part unchanged.
    pub fn from_member_state(t: f64, m: &MemberState, water_depth: f64, surface_elevation: f64) -> Self {
        let v = Vector3::new(m.nu[0], m.nu[1], m.nu[2]);
        let w = Vector3::new(m.nu[3], m.nu[4], m.nu[5]);
        let a = Vector3::new(m.acceleration[0], m.acceleration[1], m.acceleration[2]);
        let vd = a - w.cross(&v);
        let mut nu_dot = m.acceleration;
        nu_dot[0] = vd.x;
        nu_dot[1] = vd.y;
        nu_dot[2] = vd.z;
        Self { t, eta: m.eta, nu: m.nu, nu_dot, water_depth, surface_elevation }
    }

    /// `Ok` when every field is finite (`water_depth` may be `+inf`), else an error naming the
    /// field. The sensors' `poll` does not check (hot path): a non-finite truth gives
    /// non-finite values, never a substituted number.
    pub fn check(&self) -> Result<(), String> {
        if !self.t.is_finite() {
            return Err(format!("truth.t must be finite, got {} s", self.t));
        }
        for (name, v) in [("eta", &self.eta), ("nu", &self.nu), ("nu_dot", &self.nu_dot)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("truth.{name}[{i}] must be finite, got {}", v[i]));
            }
        }
        if self.water_depth.is_nan() || self.water_depth == f64::NEG_INFINITY {
            return Err(format!("truth.water_depth must be a number or +inf, got {} m", self.water_depth));
        }
        if !self.surface_elevation.is_finite() {
            return Err(format!("truth.surface_elevation must be finite, got {} m", self.surface_elevation));
        }
        Ok(())
    }

    /// Rotation vehicle axes -> NED (the sines and cosines of every pose:
    /// [`crate::model::kinematics::angle_sin_cos`]).
    #[inline]
    pub(crate) fn rotation(&self) -> Matrix3 {
        use crate::model::kinematics::angle_sin_cos;
        rzyx_sc(angle_sin_cos(self.eta[3]), angle_sin_cos(self.eta[4]), angle_sin_cos(self.eta[5]))
    }

    /// NED position of the vehicle origin, m.
    #[inline]
    pub(crate) fn position(&self) -> Vector3 {
        Vector3::new(self.eta[0], self.eta[1], self.eta[2])
    }

    /// Linear velocity of the origin, vehicle axes, m/s.
    #[inline]
    pub(crate) fn velocity(&self) -> Vector3 {
        Vector3::new(self.nu[0], self.nu[1], self.nu[2])
    }

    /// Angular velocity, vehicle axes, rad/s.
    #[inline]
    pub(crate) fn omega(&self) -> Vector3 {
        Vector3::new(self.nu[3], self.nu[4], self.nu[5])
    }

    /// Velocity over ground of the vehicle-fixed point `r` (vehicle axes, m), in vehicle axes:
    /// `v + omega x r`.
    #[inline]
    pub(crate) fn point_velocity(&self, r: &Vector3) -> Vector3 {
        self.velocity() + self.omega().cross(r)
    }

    /// Inertial acceleration of the vehicle-fixed point `r` (vehicle axes, m), in vehicle axes:
    /// `v_dot + omega x v + omega_dot x r + omega x (omega x r)` (a body-fixed point of a rigid
    /// body, as in [`crate::model::member_state::member_state`]).
    #[inline]
    pub(crate) fn point_acceleration(&self, r: &Vector3) -> Vector3 {
        let v = self.velocity();
        let w = self.omega();
        let vd = Vector3::new(self.nu_dot[0], self.nu_dot[1], self.nu_dot[2]);
        let wd = Vector3::new(self.nu_dot[3], self.nu_dot[4], self.nu_dot[5]);
        vd + w.cross(&v) + wd.cross(r) + w.cross(&w.cross(r))
    }
}

/// Where a sensor sits on its vehicle, as written in a spec.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mounting {
    /// Position of the sensor's reference point in vehicle axes (forward, starboard, down), m.
    pub position: [f64; 3],
    /// zyx Euler angles `[roll, pitch, yaw]` of the sensor axes relative to the vehicle axes,
    /// rad: the rotation sensor -> vehicle is `rzyx(roll, pitch, yaw)`.
    pub rpy: [f64; 3],
}

impl Mounting {
    /// A sensor at `position` (vehicle axes, m) with its axes along the vehicle's.
    pub const fn at(position: [f64; 3]) -> Self {
        Self { position, rpy: [0.0; 3] }
    }

    /// The checked, built mounting; `who` names the sensor in the error (e.g. `"dvl"`).
    pub(crate) fn build(&self, who: &str) -> Result<Mount, String> {
        for (i, v) in self.position.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!("{who}.mounting.position[{i}] must be finite, got {v} m"));
            }
        }
        for (i, v) in self.rpy.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!("{who}.mounting.rpy[{i}] must be finite, got {v} rad"));
            }
        }
        let r = rzyx(self.rpy[0], self.rpy[1], self.rpy[2]);
        Ok(Mount {
            lever: Vector3::new(self.position[0], self.position[1], self.position[2]),
            rotation: r,
            rotation_t: r.transpose(),
        })
    }
}

/// A built mounting: the lever and the rotation sensor -> vehicle with its transpose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mount {
    /// Sensor point in vehicle axes, m.
    pub lever: Vector3,
    /// Rotation sensor axes -> vehicle axes.
    pub rotation: Matrix3,
    /// Rotation vehicle axes -> sensor axes.
    pub rotation_t: Matrix3,
}

impl Mount {
    /// NED position of the sensor point, m.
    #[inline]
    pub fn position_ned(&self, truth: &VehicleTruth, r_v: &Matrix3) -> Vector3 {
        truth.position() + r_v * self.lever
    }
}

/// The kinds of sensor; also the third input of [`stream_seed`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// Pressure depth sensor.
    Depth,
    /// Attitude and heading reference system with its inertial measurement unit.
    Ahrs,
    /// Doppler velocity log (bottom track).
    Dvl,
    /// Ultra-short-baseline acoustic position fix.
    Usbl,
    /// Satellite position fix, only at the surface.
    Gnss,
}

impl SensorKind {
    /// Every kind, in the order of [`SensorKind::code`].
    pub const ALL: [SensorKind; 5] =
        [SensorKind::Depth, SensorKind::Ahrs, SensorKind::Dvl, SensorKind::Usbl, SensorKind::Gnss];

    /// Short lower-case name (`"depth"`, `"ahrs"`, `"dvl"`, `"usbl"`, `"gnss"`), as in a spec's
    /// `kind` key.
    pub const fn name(self) -> &'static str {
        match self {
            SensorKind::Depth => "depth",
            SensorKind::Ahrs => "ahrs",
            SensorKind::Dvl => "dvl",
            SensorKind::Usbl => "usbl",
            SensorKind::Gnss => "gnss",
        }
    }

    /// A fixed number per kind (1..=5), mixed into the seed.
    pub const fn code(self) -> u64 {
        match self {
            SensorKind::Depth => 1,
            SensorKind::Ahrs => 2,
            SensorKind::Dvl => 3,
            SensorKind::Usbl => 4,
            SensorKind::Gnss => 5,
        }
    }
}

impl std::fmt::Display for SensorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The SplitMix64 output function (Steele, Lea & Flood 2014, "Fast splittable pseudorandom
/// number generators", OOPSLA, the `mix64` finalizer) applied after one golden-ratio step.
#[inline]
fn mix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of one sensor instance's random stream: the scenario seed, the vehicle index, the
/// sensor kind and the instance number (0 for the first sensor of that kind on that vehicle)
/// folded in one after another through the SplitMix64 finalizer, so that neighbouring inputs
/// give unrelated 64-bit seeds and no two instances share (or shift into) one stream.
pub fn stream_seed(scenario_seed: u64, vehicle: usize, kind: SensorKind, instance: usize) -> u64 {
    // "navsens" tag keeps these streams apart from other users of the scenario seed
    let mut z = mix64(scenario_seed ^ 0x6E61_7673_656E_7300);
    z = mix64(z ^ vehicle as u64);
    z = mix64(z ^ kind.code());
    mix64(z ^ instance as u64)
}

/// Highest sample rate a spec may ask for, Hz (keeps the clock tolerance far below a period).
pub const MAX_RATE_HZ: f64 = 10_000.0;

/// One sample that has come due.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Due {
    /// Sample index: the sample time is `k / rate`.
    pub k: u64,
    /// Sample time `k / rate`, s.
    pub t: f64,
    /// Sample times passed over without a measurement since the last one returned.
    pub skipped: u64,
    /// Sample intervals since the last returned sample (or since `t = 0` for the first), for
    /// the random walks: the bias walks over the skipped intervals too.
    pub intervals: u64,
}

/// Sample clock of one sensor: sample `k` is due at exactly `t_k = k / rate`, independent of
/// the simulation step. A poll at time `t` returns the **latest** due sample not yet returned
/// (index `floor(t * rate)`, with a tolerance of a few ulps of `t` plus 1 ns so that
/// `t = n dt` rounded just below `t_k` still counts), and counts the earlier ones it passed
/// over in `skipped`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SampleClock {
    rate: f64,
    next: u64,
    last: Option<u64>,
}

impl SampleClock {
    /// A clock at `rate` Hz (checked by the spec) whose first sample is at `t = 0`.
    pub fn new(rate: f64) -> Self {
        Self { rate, next: 0, last: None }
    }

    /// The sample due at `t`, if any. Non-finite or negative `t`, or `t` earlier than a sample
    /// already returned, gives `None`.
    #[inline]
    pub fn due(&mut self, t: f64) -> Option<Due> {
        if !t.is_finite() {
            return None;
        }
        let tol = 1e-9 + 8.0 * f64::EPSILON * t.abs();
        let kf = floor_positive((t + tol) * self.rate);
        // beyond 2^53 samples the index is no longer exact
        if !(0.0..9.0e15).contains(&kf) {
            return None;
        }
        let k = kf as u64;
        if k < self.next {
            return None;
        }
        let skipped = k - self.next;
        let intervals = k - self.last.unwrap_or(0);
        self.next = k + 1;
        self.last = Some(k);
        Some(Due { k, t: k as f64 / self.rate, skipped, intervals })
    }
}

/// `Ok` when `v` is positive and finite, else an error naming `who.field`.
pub(crate) fn positive(who: &str, field: &str, v: f64, unit: &str) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{who}.{field} must be positive and finite, got {v} {unit}"))
    }
}

/// `Ok` when `v` is zero or positive and finite, else an error naming `who.field`.
pub(crate) fn non_negative(who: &str, field: &str, v: f64, unit: &str) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(format!("{who}.{field} must be zero or positive and finite, got {v} {unit}"))
    }
}

/// `Ok` when `rate` is a usable sample rate, else an error naming `who.rate_hz`.
pub(crate) fn check_rate(who: &str, rate: f64) -> Result<(), String> {
    if rate.is_finite() && rate > 0.0 && rate <= MAX_RATE_HZ {
        Ok(())
    } else {
        Err(format!("{who}.rate_hz must be positive, finite and at most {MAX_RATE_HZ} Hz, got {rate} Hz"))
    }
}

/// A standard-normal 3-vector from `rng`: x and y from one Box-Muller pair, z from a second
/// (Box & Muller 1958: `r = sqrt(-2 ln u1)`, `t = 2 pi u2`; four `u64`, two logarithms). The
/// same draws as `SplitMix64::normal_pair` then `SplitMix64::normal`, with the sines and
/// cosines from the branch-free `fast_math::sin_cos` (1.3e-15 relative): the sensors draw five
/// of these per AHRS sample.
#[inline]
pub(crate) fn normal3(rng: &mut crate::base::random::SplitMix64) -> Vector3 {
    let mut polar = || {
        let u1 = 1.0 - rng.uniform();
        let u2 = rng.uniform();
        ((-2.0 * u1.ln()).sqrt(), fast_sin_cos(std::f64::consts::TAU * u2))
    };
    let (r1, (s1, c1)) = polar();
    let (r2, (_, c2)) = polar();
    Vector3::new(r1 * c1, r1 * s1, r2 * c2)
}

/// `v.floor()`, exactly, without the library call for `0 < v < 2^52` (there the truncation
/// `v as i64` is the floor and converts back exactly); the library's floor otherwise (zero,
/// negative, large or not finite).
#[inline(always)]
pub(crate) fn floor_positive(v: f64) -> f64 {
    if v > 0.0 && v < 4_503_599_627_370_496.0 { (v as i64) as f64 } else { v.floor() }
}

/// `a` wrapped into `(-pi, pi]`, rad.
#[inline]
pub(crate) fn wrap_pi(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * floor_positive((a + std::f64::consts::PI) / tau);
    // floor puts a = pi at -pi; keep pi
    if w <= -std::f64::consts::PI { w + tau } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::member_state::member_state;
    use crate::model::part::Pose;

    #[test]
    fn samples_are_at_k_over_rate_whatever_the_step() {
        // 10 Hz sampled with a 30 ms step (not a divisor of 0.1 s): every k once, t_valid = k / 10
        let mut c = SampleClock::new(10.0);
        let mut got = Vec::new();
        for n in 0..=1000 {
            let t = n as f64 * 0.03;
            if let Some(d) = c.due(t) {
                assert_eq!(d.t, d.k as f64 / 10.0);
                assert!(d.t <= t + 1e-9 && t - d.t < 0.03 + 1e-9, "sample {} at t {t}", d.t);
                assert_eq!(d.skipped, 0);
                got.push(d.k);
            }
        }
        assert_eq!(got, (0..=300).collect::<Vec<u64>>());
    }

    #[test]
    fn a_step_that_divides_the_period_hits_every_sample_despite_rounding() {
        // t = n * 0.01 is often a hair below k / 10 in floating point (0.7 -> 0.7000000000000001,
        // 0.3 from 30 * 0.01 = 0.3 exactly, 0.6 from 60 * 0.01 = 0.6 ...): the tolerance keeps
        // the sample at the step that represents it
        let mut c = SampleClock::new(10.0);
        for n in 0..100_000u64 {
            let t = n as f64 * 0.01;
            let d = c.due(t);
            if n % 10 == 0 {
                let d = d.unwrap_or_else(|| panic!("no sample at step {n}, t = {t}"));
                assert_eq!(d.k, n / 10);
                assert_eq!(d.skipped, 0);
            } else {
                assert!(d.is_none(), "sample at step {n}");
            }
        }
    }

    #[test]
    fn a_long_step_returns_only_the_latest_sample_and_counts_the_skipped() {
        let mut c = SampleClock::new(10.0);
        assert_eq!(c.due(0.0).map(|d| (d.k, d.skipped, d.intervals)), Some((0, 0, 0)));
        // 0.25 s later: samples 1 and 2 are due, only 2 is returned
        assert_eq!(c.due(0.25).map(|d| (d.k, d.skipped, d.intervals)), Some((2, 1, 2)));
        assert_eq!(c.due(0.29), None);
        assert_eq!(c.due(0.30).map(|d| (d.k, d.skipped, d.intervals)), Some((3, 0, 1)));
        // going back in time or a NaN time gives nothing
        assert_eq!(c.due(0.1), None);
        assert_eq!(c.due(f64::NAN), None);
        assert_eq!(c.due(-1.0), None);
        assert_eq!(c.due(f64::INFINITY), None);
        // a first poll late counts the intervals from t = 0
        let mut c = SampleClock::new(2.0);
        assert_eq!(c.due(3.2).map(|d| (d.k, d.skipped, d.intervals, d.t)), Some((6, 6, 6, 3.0)));
    }

    #[test]
    fn seeds_differ_for_every_vehicle_kind_and_instance() {
        let mut seen = std::collections::BTreeSet::new();
        for scenario in [0u64, 1, 2, u64::MAX] {
            for vehicle in 0..8 {
                for kind in SensorKind::ALL {
                    for instance in 0..3 {
                        assert!(seen.insert(stream_seed(scenario, vehicle, kind, instance)));
                    }
                }
            }
        }
        // and do not depend on anything else
        assert_eq!(stream_seed(7, 1, SensorKind::Dvl, 0), stream_seed(7, 1, SensorKind::Dvl, 0));
    }

    #[test]
    fn member_state_conversion_removes_the_coriolis_term() {
        // a member 2 m ahead of a body turning at r = 0.5 rad/s in place: the member moves at
        // v = omega x r = (0, 1, 0) m/s and accelerates toward the centre, a = (-0.5, 0, 0) m/s^2
        // in inertial terms; in its own axes its velocity components are constant, so nu_dot = 0
        let off = Pose { position: Vector3::new(2.0, 0.0, 0.0), rotation: Matrix3::identity() };
        let nu = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.5);
        let m = member_state(&off, &Vector6::zeros(), &nu, &Vector6::zeros());
        assert!((m.acceleration[0] + 0.5).abs() < 1e-12);
        let t = VehicleTruth::from_member_state(1.0, &m, 50.0, 0.0);
        assert!(t.nu_dot.norm() < 1e-12, "nu_dot {:?}", t.nu_dot);
        // and back: the point acceleration at the member origin is the member's inertial one
        let a = t.point_acceleration(&Vector3::zeros());
        assert!((a - Vector3::new(-0.5, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn truth_check_names_the_field() {
        let mut t = VehicleTruth::at_rest(0.0, 0.0, 0.0, 5.0, 50.0);
        assert!(t.check().is_ok());
        t.water_depth = f64::INFINITY;
        assert!(t.check().is_ok());
        t.nu[4] = f64::NAN;
        assert!(t.check().unwrap_err().contains("truth.nu[4]"));
        t.nu[4] = 0.0;
        t.surface_elevation = f64::INFINITY;
        assert!(t.check().unwrap_err().contains("surface_elevation"));
    }

    #[test]
    fn mounting_checks_and_rotation() {
        let m = Mounting { position: [1.0, 0.0, 0.0], rpy: [0.0, 0.0, std::f64::consts::FRAC_PI_2] };
        let b = m.build("x").unwrap();
        // sensor x axis points along vehicle y
        assert!((b.rotation * Vector3::x() - Vector3::y()).norm() < 1e-15);
        assert!((b.rotation_t * b.rotation - Matrix3::identity()).norm() < 1e-15);
        let bad = Mounting { position: [0.0, f64::NAN, 0.0], rpy: [0.0; 3] };
        assert!(bad.build("dvl").unwrap_err().contains("dvl.mounting.position[1]"));
        let bad = Mounting { position: [0.0; 3], rpy: [0.0, 0.0, f64::INFINITY] };
        assert!(bad.build("usbl").unwrap_err().contains("usbl.mounting.rpy[2]"));
    }

    #[test]
    fn floor_positive_is_the_floor_bit_for_bit() {
        let mut rng = crate::base::random::SplitMix64::new(5);
        let mut cases = vec![0.0, -0.0, 0.5, 1.0, -1.0, -0.5, 4_503_599_627_370_495.5, 4.5e15, 1e300, -1e300];
        cases.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0]);
        for _ in 0..10_000 {
            let e = rng.range(-20.0, 60.0);
            cases.push(rng.range(-1.0, 1.0) * 2f64.powf(e));
        }
        for v in cases {
            assert_eq!(floor_positive(v).to_bits(), v.floor().to_bits(), "{v}");
        }
    }

    #[test]
    fn wrap_keeps_angles_in_the_half_open_circle() {
        use std::f64::consts::PI;
        for (a, w) in [(0.0, 0.0), (PI, PI), (-PI, PI), (3.0 * PI, PI), (PI + 0.1, -PI + 0.1), (-PI - 0.1, PI - 0.1)] {
            assert!((wrap_pi(a) - w).abs() < 1e-12, "{a} -> {} not {w}", wrap_pi(a));
        }
    }
}
