//! The sensors of one vehicle together: built from a list of specs, polled in one call into a
//! caller-provided buffer.

use serde::Deserialize;

use crate::navigation::common::{Mounting, SensorKind, VehicleTruth};
use crate::navigation::measurement::Measurement;
use crate::navigation::sensors::{
    AhrsSensor, AhrsSpec, DepthSensor, DepthSpec, DvlSensor, DvlSpec, GnssSensor, GnssSpec, UsblSensor, UsblSpec,
};

/// The spec of any one sensor, tagged by `kind` (`"depth"`, `"ahrs"`, `"dvl"`, `"usbl"`,
/// `"gnss"`) when deserialized, e.g. `{ "kind": "dvl", "rate_hz": 5.0 }`; missing keys take
/// that sensor's datasheet defaults, unknown keys are refused.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SensorSpec {
    /// A pressure depth sensor.
    Depth(DepthSpec),
    /// An AHRS/IMU.
    Ahrs(AhrsSpec),
    /// A DVL.
    Dvl(DvlSpec),
    /// A USBL transponder.
    Usbl(UsblSpec),
    /// A GNSS receiver.
    Gnss(GnssSpec),
}

impl SensorSpec {
    /// Which kind of sensor this spec describes.
    pub fn kind(&self) -> SensorKind {
        match self {
            SensorSpec::Depth(_) => SensorKind::Depth,
            SensorSpec::Ahrs(_) => SensorKind::Ahrs,
            SensorSpec::Dvl(_) => SensorKind::Dvl,
            SensorSpec::Usbl(_) => SensorKind::Usbl,
            SensorSpec::Gnss(_) => SensorKind::Gnss,
        }
    }

    /// Where the sensor sits on its vehicle.
    pub fn mounting(&self) -> &Mounting {
        match self {
            SensorSpec::Depth(s) => &s.mounting,
            SensorSpec::Ahrs(s) => &s.mounting,
            SensorSpec::Dvl(s) => &s.mounting,
            SensorSpec::Usbl(s) => &s.mounting,
            SensorSpec::Gnss(s) => &s.mounting,
        }
    }

    /// `Ok` when the spec is usable, else an error naming the field (`<kind>.<field>`).
    pub fn check(&self) -> Result<(), String> {
        match self {
            SensorSpec::Depth(s) => s.check(),
            SensorSpec::Ahrs(s) => s.check(),
            SensorSpec::Dvl(s) => s.check(),
            SensorSpec::Usbl(s) => s.check(),
            SensorSpec::Gnss(s) => s.check(),
        }
    }
}

/// One built sensor of any kind.
#[derive(Debug, Clone)]
pub enum Sensor {
    /// A pressure depth sensor.
    Depth(DepthSensor),
    /// An AHRS/IMU.
    Ahrs(AhrsSensor),
    /// A DVL.
    Dvl(DvlSensor),
    /// A USBL transponder.
    Usbl(UsblSensor),
    /// A GNSS receiver.
    Gnss(GnssSensor),
}

impl Sensor {
    /// The sensor `instance` of its kind on `vehicle`, its random stream from
    /// [`crate::navigation::stream_seed`]`(scenario_seed, vehicle, kind, instance)`.
    pub fn new(spec: &SensorSpec, vehicle: usize, instance: usize, scenario_seed: u64) -> Result<Self, String> {
        Ok(match spec {
            SensorSpec::Depth(s) => Sensor::Depth(DepthSensor::new(s, vehicle, instance, scenario_seed)?),
            SensorSpec::Ahrs(s) => Sensor::Ahrs(AhrsSensor::new(s, vehicle, instance, scenario_seed)?),
            SensorSpec::Dvl(s) => Sensor::Dvl(DvlSensor::new(s, vehicle, instance, scenario_seed)?),
            SensorSpec::Usbl(s) => Sensor::Usbl(UsblSensor::new(s, vehicle, instance, scenario_seed)?),
            SensorSpec::Gnss(s) => Sensor::Gnss(GnssSensor::new(s, vehicle, instance, scenario_seed)?),
        })
    }

    /// Which kind of sensor it is.
    pub fn kind(&self) -> SensorKind {
        match self {
            Sensor::Depth(_) => SensorKind::Depth,
            Sensor::Ahrs(_) => SensorKind::Ahrs,
            Sensor::Dvl(_) => SensorKind::Dvl,
            Sensor::Usbl(_) => SensorKind::Usbl,
            Sensor::Gnss(_) => SensorKind::Gnss,
        }
    }

    /// The measurement due at `truth.t`, if any (see each sensor's `poll`). No allocation.
    #[inline]
    pub fn poll(&mut self, truth: &VehicleTruth) -> Option<Measurement> {
        match self {
            Sensor::Depth(s) => s.poll(truth),
            Sensor::Ahrs(s) => s.poll(truth),
            Sensor::Dvl(s) => s.poll(truth),
            Sensor::Usbl(s) => s.poll(truth),
            Sensor::Gnss(s) => s.poll(truth),
        }
    }
}

/// The datasheet-default suite of one vehicle: one each of depth (Keller-class, `assumed`
/// figures), AHRS (Xsens MTi-300), DVL (Workhorse Navigator 600), USBL (HiPAP-class) and
/// GNSS, all at the vehicle origin with their axes along the vehicle's. See each spec's
/// `Default` for the figures and their sources.
pub fn default_specs() -> [SensorSpec; 5] {
    [
        SensorSpec::Depth(DepthSpec::default()),
        SensorSpec::Ahrs(AhrsSpec::default()),
        SensorSpec::Dvl(DvlSpec::default()),
        SensorSpec::Usbl(UsblSpec::default()),
        SensorSpec::Gnss(GnssSpec::default()),
    ]
}

/// All the sensors of one vehicle.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    vehicle: usize,
    sensors: Vec<Sensor>,
}

impl SensorSuite {
    /// The sensors of `vehicle` from `specs`, in that order. The `n`-th spec of a kind becomes
    /// instance `n` of that kind, so two DVLs on one vehicle draw from different streams.
    /// Errors name the spec's index and the field, e.g.
    /// `"sensor 2: dvl.rate_hz must be positive, finite and at most 10000 Hz, got 0 Hz"`.
    pub fn new(vehicle: usize, scenario_seed: u64, specs: &[SensorSpec]) -> Result<Self, String> {
        let mut counts = [0usize; SensorKind::ALL.len()];
        let mut sensors = Vec::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            let slot = (spec.kind().code() - 1) as usize;
            let instance = counts[slot];
            counts[slot] += 1;
            sensors.push(Sensor::new(spec, vehicle, instance, scenario_seed).map_err(|e| format!("sensor {i}: {e}"))?);
        }
        Ok(Self { vehicle, sensors })
    }

    /// [`SensorSuite::new`] with [`default_specs`].
    pub fn default_suite(vehicle: usize, scenario_seed: u64) -> Result<Self, String> {
        Self::new(vehicle, scenario_seed, &default_specs())
    }

    /// Index of the vehicle carrying the suite.
    pub fn vehicle(&self) -> usize {
        self.vehicle
    }

    /// The sensors, in spec order.
    pub fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.sensors.len()
    }

    /// `true` when the suite has no sensor.
    pub fn is_empty(&self) -> bool {
        self.sensors.is_empty()
    }

    /// Polls every sensor at `truth` and **appends** the measurements that came due to `out`
    /// (in sensor order), returning how many. `out` is not cleared, so one buffer can collect
    /// several vehicles; with `out.capacity() - out.len()` at least [`SensorSuite::len`] there is
    /// no allocation.
    pub fn poll_all(&mut self, truth: &VehicleTruth, out: &mut Vec<Measurement>) -> usize {
        let before = out.len();
        for s in &mut self.sensors {
            if let Some(m) = s.poll(truth) {
                out.push(m);
            }
        }
        out.len() - before
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Vector6;
    use crate::navigation::measurement::MeasurementValue;
    use crate::navigation::sensors::stats::correlation;

    /// A vehicle swimming a slow circle at 5 m depth, surfaced from 60 s on (the switch sits
    /// half a step early so that `t = 6000 * 0.01`, rounded either way, is surfaced).
    fn truth_at(t: f64) -> VehicleTruth {
        let z = if t < 59.995 { 5.0 } else { -0.5 };
        let mut truth = VehicleTruth::at_rest(t, 20.0 * (0.05 * t).sin(), 20.0 * (1.0 - (0.05 * t).cos()), z, 40.0);
        truth.eta[5] = 0.05 * t;
        truth.nu = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.05);
        truth
    }

    fn run(suite: &mut SensorSuite, t_end: f64, dt: f64) -> Vec<Measurement> {
        let mut out = Vec::new();
        let steps = (t_end / dt).round() as u32;
        for n in 0..=steps {
            suite.poll_all(&truth_at(n as f64 * dt), &mut out);
        }
        out
    }

    #[test]
    fn same_seed_same_measurements_other_seed_other_ones() {
        let a = run(&mut SensorSuite::default_suite(0, 42).unwrap(), 90.0, 0.01);
        let b = run(&mut SensorSuite::default_suite(0, 42).unwrap(), 90.0, 0.01);
        assert_eq!(a, b);
        let c = run(&mut SensorSuite::default_suite(0, 43).unwrap(), 90.0, 0.01);
        assert_ne!(a, c);
        // another vehicle with the same scenario seed also gets other draws
        let d = run(&mut SensorSuite::default_suite(1, 42).unwrap(), 90.0, 0.01);
        assert_ne!(a.iter().map(|m| m.value).collect::<Vec<_>>(), d.iter().map(|m| m.value).collect::<Vec<_>>());
    }

    #[test]
    fn every_sensor_samples_at_its_own_rate_and_gnss_only_at_the_surface() {
        let mut suite = SensorSuite::default_suite(3, 1).unwrap();
        let out = run(&mut suite, 90.0, 0.01);
        let count = |k: SensorKind| out.iter().filter(|m| m.sensor == k).count();
        assert_eq!(count(SensorKind::Depth), 901); // 10 Hz, t = 0..=90
        assert_eq!(count(SensorKind::Ahrs), 9001); // 100 Hz
        assert_eq!(count(SensorKind::Usbl), 91); // 1 Hz
        // DVL at 7 Hz: 631 ping times in [0, 90] less the 2 % dropouts (the altitude, 35 m
        // submerged and 40.5 m surfaced, stays inside the window)
        let dvl = count(SensorKind::Dvl);
        assert!((600..=631).contains(&dvl), "dvl {dvl}");
        // GNSS at 4 Hz only once surfaced (t >= 60 s): 4 * 30 + 1
        assert_eq!(count(SensorKind::Gnss), 121);
        assert!(out.iter().filter(|m| m.sensor == SensorKind::Gnss).all(|m| m.t_valid >= 60.0));
        assert!(out.iter().all(|m| m.vehicle == 3 && m.skipped == 0 && m.instance == 0));
        // t_valid is always k / rate exactly
        for m in &out {
            let rate = match m.sensor {
                SensorKind::Depth => 10.0,
                SensorKind::Ahrs => 100.0,
                SensorKind::Dvl => 7.0,
                SensorKind::Usbl => 1.0,
                SensorKind::Gnss => 4.0,
            };
            let k = (m.t_valid * rate).round();
            assert_eq!(m.t_valid, k / rate, "{:?} at {}", m.sensor, m.t_valid);
        }
    }

    #[test]
    fn a_coarse_step_gives_the_same_sample_times_thinned_to_the_latest() {
        // with a 0.05 s step the 100 Hz AHRS returns every fifth sample, t_valid still k / 100
        let mut suite = SensorSuite::new(0, 5, &[SensorSpec::Ahrs(AhrsSpec::default())]).unwrap();
        let out = run(&mut suite, 10.0, 0.05);
        assert_eq!(out.len(), 201);
        for (i, m) in out.iter().enumerate() {
            assert_eq!(m.t_valid, (5 * i) as f64 / 100.0);
            assert_eq!(m.skipped, if i == 0 { 0 } else { 4 });
        }
    }

    #[test]
    fn different_sensors_draw_independent_streams() {
        // noise sequences of: the depth sensor of vehicles 0 and 1, and two depth sensors on one
        // vehicle (instances 0 and 1), all with the same scenario seed; their cross-correlation at
        // small lags must be that of independent series, |rho| < 4 / sqrt(n)
        let spec = DepthSpec { resolution: 0.0, bias: Some(0.0), noise_std: 1.0, ..DepthSpec::default() };
        let n = 20_000;
        let series = |vehicle: usize, specs: &[SensorSpec], pick: usize| -> Vec<f64> {
            let mut s = SensorSuite::new(vehicle, 2024, specs).unwrap();
            let mut out = Vec::new();
            let mut x = Vec::new();
            for k in 0..n {
                out.clear();
                s.poll_all(&VehicleTruth::at_rest(k as f64 * 0.1, 0.0, 0.0, 0.0, 50.0), &mut out);
                if let MeasurementValue::Depth(d) = out[pick].value {
                    x.push(d);
                }
            }
            x
        };
        let one = [SensorSpec::Depth(spec)];
        let two = [SensorSpec::Depth(spec), SensorSpec::Depth(spec)];
        let v0 = series(0, &one, 0);
        let v1 = series(1, &one, 0);
        let i1 = series(0, &two, 1);
        assert_eq!(series(0, &two, 0), v0); // instance 0 is the same sensor whatever follows it
        // another kind on the same vehicle: the north noise of a USBL fix (unit sigma, 10 Hz)
        let usbl = UsblSpec { rate_hz: 10.0, horizontal_fraction: 0.0, horizontal_floor: 1.0, ..UsblSpec::default() };
        let mut u = SensorSuite::new(0, 2024, &[SensorSpec::Usbl(usbl)]).unwrap();
        let mut out = Vec::new();
        let mut k0 = Vec::new();
        for k in 0..n {
            out.clear();
            u.poll_all(&VehicleTruth::at_rest(k as f64 * 0.1, 0.0, 0.0, 0.0, 50.0), &mut out);
            if let MeasurementValue::Position(p) = out[0].value {
                k0.push(p.x);
            }
        }
        let bound = 4.0 / (n as f64).sqrt();
        for lag in 0..5 {
            for (name, a, b) in [
                ("vehicle 0 vs 1", &v0, &v1),
                ("instance 0 vs 1", &v0, &i1),
                ("vehicle 1 vs instance 1", &v1, &i1),
                ("depth vs usbl", &v0, &k0),
            ] {
                for (x, y) in [(a, b), (b, a)] {
                    let r = correlation(x, y, lag);
                    if lag == 0 && std::ptr::eq(x, a) {
                        eprintln!("independence {name}, lag 0: correlation {r:+.5} (bound {bound:.4})");
                    }
                    assert!(r.abs() < bound, "{name}, lag {lag}: correlation {r}");
                }
            }
        }
    }

    #[test]
    fn poll_all_appends_and_reuses_the_buffer() {
        let mut suite = SensorSuite::default_suite(0, 9).unwrap();
        let mut out = Vec::with_capacity(2 * suite.len());
        let cap = out.capacity();
        for k in 0..1000 {
            out.clear();
            let got = suite.poll_all(&truth_at(k as f64 * 0.01), &mut out);
            assert_eq!(got, out.len());
        }
        assert_eq!(out.capacity(), cap);
        // appends: a second vehicle's measurements follow the first's
        let mut other = SensorSuite::default_suite(1, 9).unwrap();
        out.clear();
        let a = suite.poll_all(&truth_at(10.0), &mut out);
        let b = other.poll_all(&truth_at(10.0), &mut out);
        assert_eq!(out.len(), a + b);
        assert!(out[..a].iter().all(|m| m.vehicle == 0) && out[a..].iter().all(|m| m.vehicle == 1));
    }

    #[test]
    fn bad_specs_name_the_sensor_and_the_field() {
        let bad = [
            SensorSpec::Depth(DepthSpec::default()),
            SensorSpec::Dvl(DvlSpec { min_altitude: 5.0, max_altitude: 2.0, ..DvlSpec::default() }),
        ];
        let e = SensorSuite::new(0, 0, &bad).unwrap_err();
        assert!(e.starts_with("sensor 1: dvl.max_altitude"), "{e}");
        let e =
            SensorSuite::new(0, 0, &[SensorSpec::Ahrs(AhrsSpec { rate_hz: 0.0, ..AhrsSpec::default() })]).unwrap_err();
        assert!(e.contains("sensor 0: ahrs.rate_hz"), "{e}");
        assert!(SensorSuite::new(0, 0, &[]).is_ok_and(|s| s.is_empty()));
    }

    #[test]
    fn specs_deserialize_with_datasheet_defaults_and_refuse_unknown_keys() {
        let s: SensorSpec = serde_json::from_str(r#"{ "kind": "dvl", "rate_hz": 5.0 }"#).unwrap();
        assert_eq!(s, SensorSpec::Dvl(DvlSpec { rate_hz: 5.0, ..DvlSpec::default() }));
        let s: SensorSpec =
            serde_json::from_str(r#"{ "kind": "usbl", "mounting": { "position": [0.1, 0.0, -0.3] } }"#).unwrap();
        let SensorSpec::Usbl(u) = s else { panic!("{s:?}") };
        assert_eq!(u.mounting.position, [0.1, 0.0, -0.3]);
        assert_eq!(u.sound_speed, 1500.0);
        let list: Vec<SensorSpec> =
            serde_json::from_str(r#"[{ "kind": "depth" }, { "kind": "ahrs" }, { "kind": "gnss", "rate_hz": 1 }]"#)
                .unwrap();
        assert_eq!(list.len(), 3);
        assert!(serde_json::from_str::<SensorSpec>(r#"{ "kind": "dvl", "rate": 5.0 }"#).is_err());
        assert!(serde_json::from_str::<SensorSpec>(r#"{ "kind": "sonar" }"#).is_err());
        assert!(
            serde_json::from_str::<SensorSpec>(r#"{ "kind": "depth", "mounting": { "pos": [0, 0, 0] } }"#).is_err()
        );
    }
}
