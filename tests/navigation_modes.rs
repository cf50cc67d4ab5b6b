//! Navigation and communication modes end to end: the truth mode (the default) is bit-identical
//! to the runs before navigation existed; EKF and link runs are deterministic and report what
//! they did.

use std::path::Path;

#[path = "common/cli.rs"]
mod cli;
use cli::{hauv, tmp};

fn scen(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name).display().to_string()
}

/// FNV-1a, 64 bit: a fingerprint of a file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// `timeseries.csv` of shipped scenarios as written by the release before navigation and
/// links existed (commit 416faa6), fingerprint and length in bytes. Truth mode with the ideal
/// link must reproduce them bit for bit. A change that moves the physics on purpose changes
/// them too: regenerate them and say so in the commit. Regenerated once: when every pose's
/// sines and cosines moved from the platform libm to `kinematics::angle_sin_cos` (within
/// 1.3e-15 of it), which moved the time series by round-off only (physically zero quantities of
/// the symmetric fleets at 1e-15 and below, a heading of exactly 180 deg written as -pi or pi).
const BEFORE_NAVIGATION: &[(&str, u64, usize)] = &[
    ("paper-trajectory", 0x53e0_f7dd_689d_6872, 9_790_796),
    ("failure-trajectory", 0xa998_16b6_f59f_c359, 9_728_579),
    ("three-vehicles-box", 0x3828_5c6a_fce3_c011, 13_147_774),
    ("paper-trajectory-sea-state-4", 0x5629_e1c7_a8af_b13f, 9_620_816),
];

#[test]
fn truth_mode_is_bit_identical_to_the_runs_before_navigation() {
    let d = tmp("truth");
    for (name, hash, len) in BEFORE_NAVIGATION {
        let out = d.join(name);
        let (code, _, err) = hauv(&["run", &scen(&format!("{name}.toml")), "--out", out.to_str().unwrap(), "-q"], &d);
        assert_eq!(code, 0, "{name}: {err}");
        let csv = std::fs::read(out.join("timeseries.csv")).unwrap();
        assert_eq!((fnv1a(&csv), csv.len()), (*hash, *len), "{name}: the truth-mode time series moved");
    }
}

use hauv::app::{RunOptions, run_scenario};
use hauv::navigation::{NavigationMode, SensorSpec};
use hauv::record::{Recorder, StepRecord};
use hauv::scenario::{Control, Scenario};

/// Largest |x_hat - x| per state component over a run (angles wrapped).
#[derive(Default)]
struct EstimateError {
    max: [f64; 12],
    steps: usize,
}

impl Recorder for EstimateError {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), hauv::base::error::Error> {
        let n = r.navigation.expect("an EKF run records the estimate at every step");
        let e = hauv::navigation::ekf::estimation_error(&n.estimate, r.state);
        for (m, v) in self.max.iter_mut().zip(e.iter()) {
            *m = m.max(v.abs());
        }
        self.steps += 1;
        Ok(())
    }
}

fn load(name: &str) -> Scenario {
    hauv::scenario::load(Path::new(&scen(name))).unwrap()
}

/// Every sensor without noise, bias, dropout or latency (a 1-sigma of 1e-9 in its units, which
/// the filter needs positive), the USBL at 100 Hz.
fn noise_free(s: &mut Scenario) {
    for suite in &mut s.navigation.sensors {
        for spec in suite.iter_mut() {
            match spec {
                SensorSpec::Depth(d) => {
                    d.noise_std = 1e-9;
                    d.bias = Some(0.0);
                    d.resolution = 0.0;
                    d.latency = 0.0;
                }
                SensorSpec::Ahrs(a) => {
                    a.roll_pitch_std = 1e-9;
                    a.heading_std = 1e-9;
                    a.gyro_arw = 1e-10;
                    a.gyro_bias_std = 0.0;
                    a.gyro_bias_walk = 0.0;
                    a.latency = 0.0;
                }
                SensorSpec::Dvl(d) => {
                    d.proportional = 0.0;
                    d.floor = 1e-9;
                    d.dropout_probability = 0.0;
                    d.latency = 0.0;
                }
                SensorSpec::Usbl(u) => {
                    u.rate_hz = 100.0;
                    u.horizontal_fraction = 0.0;
                    u.vertical_fraction = 0.0;
                    u.horizontal_floor = 1e-9;
                    u.vertical_floor = 1e-9;
                    u.processing_delay = 0.0;
                    u.sound_speed = 1e15;
                }
                SensorSpec::Gnss(_) => {}
            }
        }
    }
}

#[test]
fn with_noise_free_instant_sensors_the_ekf_tracks_the_truth_to_1e_6() {
    let mut s = load("paper-trajectory-realistic.toml");
    s.communication = hauv::comms::CommunicationSettings::default();
    noise_free(&mut s);
    s.navigation.tuning.initial_std = [1e-6; 12];
    s.navigation.tuning.process_noise = hauv::navigation::ekf::ProcessNoise::new(1e-10, 1e-10).unwrap();
    // the filter predicts with the plant's own model
    if let Control::ClosedLoop(c) = &mut s.control {
        c.model_coupling = None;
    }
    let mut e = EstimateError::default();
    run_scenario(&s, &RunOptions::default(), &mut e).unwrap();
    assert_eq!(e.steps, s.steps() + 1);
    let worst = e.max.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 1e-6, "largest estimation error {worst:e} (per component {:?})", e.max);
}

#[test]
fn ekf_runs_are_deterministic_and_seeded() {
    let run = |seed: u64| {
        let mut s = load("paper-trajectory-realistic.toml");
        s.navigation.seed = seed;
        assert_eq!(s.navigation.mode, NavigationMode::Ekf);
        let mut e = EstimateError::default();
        run_scenario(&s, &RunOptions::default(), &mut e).unwrap();
        e.max
    };
    assert_eq!(run(1), run(1), "the same seed gives the same run");
    assert_ne!(run(1), run(2), "another seed draws other noise");
}

#[test]
fn remote_thrusters_hold_the_last_command_and_stop_when_the_link_times_out() {
    use hauv::comms::{CommunicationSettings, LinkPreset, LinkSpec};
    use hauv::record::EventKind;
    use hauv::sim::CommandLinks;
    let s = load("paper-trajectory.toml");
    let fleet = s.fleet().unwrap();
    let n = fleet.propulsion.len();
    let v2 = fleet.vehicles[1].thrusters.clone();
    // 0.5 s latency, a 0.3 s timeout, no jitter or loss: V2 hears its first command at 0.5 s
    let spec = LinkSpec { latency: 0.5, jitter: 0.0, loss: 0.0, rate: f64::INFINITY, timeout: 0.3, seed: 3 };
    let comm = CommunicationSettings { preset: LinkPreset::Tether, spec, master: 0 };
    let mut links = CommandLinks::new(fleet, &comm).unwrap();
    let f_cmd: Vec<f64> = (0..n).map(|i| 10.0 + i as f64).collect();
    let mut held = vec![0.0; n];
    let mut events = Vec::new();
    let dt = 0.01;
    let at = |k: usize, send: bool, links: &mut CommandLinks, held: &mut [f64], ev: &mut Vec<_>| {
        let t = k as f64 * dt;
        if send {
            links.send(t, &f_cmd);
        }
        links.deliver(t, &f_cmd, held, &mut |e| ev.push(e)).unwrap();
    };
    // the master sends once at t = 0 and then falls silent
    at(0, true, &mut links, &mut held, &mut events);
    // V1's thrusters take the command at once, V2's wait
    for c in 0..n {
        assert_eq!(held[c], if v2.contains(&c) { 0.0 } else { f_cmd[c] }, "column {c} at t = 0");
    }
    for k in 1..=50 {
        at(k, false, &mut links, &mut held, &mut events);
    }
    // silence for 0.3 s: V2 in the safe state at t = 0.30 s, then the command lands at 0.50 s
    assert_eq!(events.len(), 2, "{events:?}");
    assert!((events[0].time - 0.30).abs() < 1e-9 && events[0].kind == EventKind::CommandLinkLost { vehicle: 1 });
    assert!((events[1].time - 0.50).abs() < 1e-9 && events[1].kind == EventKind::CommandLinkRestored { vehicle: 1 });
    for c in v2.clone() {
        assert_eq!(held[c], f_cmd[c], "V2 column {c} holds the command that arrived");
    }
    // held until the next arrives, and lost again 0.3 s after the last arrival
    for k in 51..=81 {
        at(k, false, &mut links, &mut held, &mut events);
    }
    assert_eq!(events.len(), 3);
    assert!((events[2].time - 0.80).abs() < 1e-9, "{:?}", events[2]);
    assert!(v2.clone().all(|c| held[c] == 0.0), "the safe state is zero thrust");
    assert!((links.safe_state_time(0.81) - (0.20 + 0.01)).abs() < 1e-9);
    let ch = links.channels();
    assert_eq!(ch.len(), 1);
    assert_eq!((ch[0].from, ch[0].to, ch[0].stats.delivered), (0, 1, 1));
}

#[test]
fn a_link_timeout_within_one_control_period_is_refused_and_three_vehicles_navigate() {
    let d = tmp("timeout");
    let out = d.join("a");
    let (code, _, err) = hauv(
        &[
            "run",
            &scen("paper-trajectory-realistic.toml"),
            "--set",
            "communication.timeout=0.005",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        &d,
    );
    assert_ne!(code, 0);
    assert!(err.contains("communication.timeout") && err.contains("controller's period"), "{err}");
    // three vehicles, 15 sensors: every clock fires at t = 0 (more observations than the
    // filter's default 16 per step)
    let out = d.join("b");
    let (code, _, err) = hauv(
        &[
            "run",
            &scen("three-vehicles-box.toml"),
            "--set",
            "navigation.mode=ekf",
            "--set",
            "communication.link=tether",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let nav = &summary["navigation"];
    assert_eq!(nav["mode"], "ekf");
    assert_eq!(nav["channels"].as_array().unwrap().len(), 2 * 5 + 2, "V2, V3 sensors and commands");
    assert!(nav["error"]["x"]["rms"].as_f64().unwrap() < 0.05, "{}", nav["error"]);
}
