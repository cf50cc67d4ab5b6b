//! The `[navigation]` and `[communication]` keys on the shipped scenarios: every scenario loads
//! in truth mode with an ideal link as before, every closed-loop one loads in EKF mode
//! (`--set navigation.mode=ekf`) with the parameter file's sensor suite on every vehicle, and
//! `--set params.vehicle_models.minerva.sensors[i].<field>` reaches one sensor's spec.

use std::path::{Path, PathBuf};

use hauv::comms::{CommunicationSettings, LinkPreset, LinkSpec};
use hauv::navigation::{NavigationMode, SensorKind, SensorSpec};
use hauv::scenario::{Overrides, load_with};

fn scenarios() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "{v:?}");
    v
}

fn set(args: &[&str]) -> Overrides {
    Overrides::parse(args).unwrap()
}

/// The Minerva suite's kinds and mountings (params/minerva.toml), vehicle axes, m.
const SUITE: [(SensorKind, [f64; 3]); 5] = [
    (SensorKind::Depth, [0.0, 0.0, -0.15]),
    (SensorKind::Ahrs, [0.0, 0.0, 0.0]),
    (SensorKind::Dvl, [0.30, 0.0, 0.25]),
    (SensorKind::Usbl, [-0.40, 0.0, -0.55]),
    (SensorKind::Gnss, [0.40, 0.0, -0.55]),
];

fn position(s: &SensorSpec) -> [f64; 3] {
    match s {
        SensorSpec::Depth(s) => s.mounting.position,
        SensorSpec::Ahrs(s) => s.mounting.position,
        SensorSpec::Dvl(s) => s.mounting.position,
        SensorSpec::Usbl(s) => s.mounting.position,
        SensorSpec::Gnss(s) => s.mounting.position,
    }
}

#[test]
fn every_shipped_scenario_loads_in_truth_mode_with_an_ideal_link_by_default() {
    let mut navigated = Vec::new();
    for path in scenarios() {
        let s = load_with(&path, &Overrides::default()).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("[navigation]") {
            // the scenarios that ask for sensors say so; everything else keeps the defaults
            assert_eq!(s.navigation.mode, NavigationMode::Ekf, "{}", path.display());
            navigated.push((s.name.clone(), s.communication.preset.name()));
            continue;
        }
        assert_eq!(s.navigation.mode, NavigationMode::Truth, "{}", path.display());
        assert_eq!(s.communication, CommunicationSettings::default(), "{}", path.display());
        let vehicles = s.fleet().map_or(0, |f| f.vehicles.len());
        assert_eq!(s.navigation.sensors.len(), vehicles, "{}", path.display());
    }
    navigated.sort();
    assert_eq!(
        navigated,
        [("paper-trajectory-acoustic".to_string(), "acoustic"), ("paper-trajectory-realistic".to_string(), "tether")]
    );
}

#[test]
fn every_closed_loop_scenario_runs_the_ekf_with_sensors_on_every_vehicle() {
    let (mut ekf, mut refused) = (0, 0);
    for path in scenarios() {
        let closed = load_with(&path, &Overrides::default()).unwrap().closed_loop().is_some();
        match load_with(&path, &set(&["navigation.mode=ekf"])) {
            Ok(s) => {
                assert!(closed, "{} is open loop and was accepted in EKF mode", path.display());
                assert_eq!(s.navigation.mode, NavigationMode::Ekf);
                let f = s.fleet().unwrap();
                assert!(f.vehicles.len() >= 2, "{}", path.display());
                assert_eq!(s.navigation.sensors.len(), f.vehicles.len(), "{}", path.display());
                for (v, sensors) in f.vehicles.iter().zip(&s.navigation.sensors) {
                    let got: Vec<_> = sensors.iter().map(|x| (x.kind(), position(x))).collect();
                    assert_eq!(got, SUITE, "{} vehicle {}", path.display(), v.name);
                    for x in sensors {
                        x.check().unwrap();
                    }
                }
                ekf += 1;
            }
            Err(e) => {
                assert!(!closed, "{}: {e}", path.display());
                assert_eq!(e.key, "navigation.mode", "{e}");
                assert!(e.reason.contains("closed_loop") && e.reason.contains("--set navigation.mode"), "{e}");
                refused += 1;
            }
        }
    }
    eprintln!("EKF mode: {ekf} closed-loop scenarios loaded, {refused} open-loop ones refused");
    assert_eq!((ekf, refused), (12, 3));
}

#[test]
fn three_vehicles_take_their_sensors_from_the_imported_model() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/three-vehicles-box.toml");
    let s = load_with(&path, &set(&["navigation.mode=ekf", "communication.master=V3"])).unwrap();
    assert_eq!(s.navigation.sensors.len(), 3);
    assert!(s.navigation.sensors.iter().all(|v| v.len() == 5));
    assert_eq!(s.communication.master, 2);
    // the records of the imported model are logged once, under its own keys
    let n = s.params.records().filter(|r| r.key.starts_with("vehicle_models.minerva.sensors[")).count();
    assert_eq!(n, 7 + 13 + 9 + 10 + 6);
}

#[test]
fn params_overrides_reach_one_sensor_of_every_vehicle_and_name_the_override() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-trajectory.toml");
    let s = load_with(
        &path,
        &set(&[
            "params.vehicle_models.minerva.sensors[2].rate_hz=5",
            "params.vehicle_models.minerva.sensors[3].mounting.position=[0.0, 0.1, -0.5]",
        ]),
    )
    .unwrap();
    for sensors in &s.navigation.sensors {
        let SensorSpec::Dvl(d) = sensors[2] else { panic!("{:?}", sensors[2]) };
        assert_eq!(d.rate_hz, 5.0);
        assert_eq!(position(&sensors[3]), [0.0, 0.1, -0.5]);
        // the other sensors keep the file's values
        let SensorSpec::Gnss(g) = sensors[4] else { panic!() };
        assert_eq!(g.rate_hz, 4.0);
    }
    let r = s.params.records().find(|r| r.key == "vehicle_models.minerva.sensors[2].rate_hz").unwrap();
    assert_eq!(r.value, "5");
    assert_eq!(r.provenance.note.as_deref(), Some("set by --set (the file has 7.0)"));
    assert_eq!(r.provenance.unit.as_deref(), Some("Hz"));
    // a bad value set from the command line names the key and the override
    let e = load_with(&path, &set(&["params.vehicle_models.minerva.sensors[2].rate_hz=0"])).unwrap_err();
    assert_eq!(e.key, "vehicle_models.minerva.sensors[2].rate_hz", "{e}");
    assert!(e.reason.contains("dvl.rate_hz must be positive"), "{e}");
    assert!(e.reason.contains("--set params.vehicle_models.minerva.sensors[2].rate_hz"), "{e}");
    // an index past the suite is refused by the override itself
    let e = load_with(&path, &set(&["params.vehicle_models.minerva.sensors[5].rate_hz=1"])).unwrap_err();
    assert!(e.to_string().contains("index 5 past the end"), "{e}");
}

#[test]
fn communication_keys_from_the_command_line() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-trajectory.toml");
    let s = load_with(
        &path,
        &set(&[
            "communication.link=acoustic",
            "communication.master=V2",
            "communication.rate=inf",
            "communication.seed=9",
        ]),
    )
    .unwrap();
    assert_eq!(s.communication.preset, LinkPreset::Acoustic);
    assert_eq!(s.communication.master, 1);
    assert_eq!(s.communication.spec, LinkSpec { rate: f64::INFINITY, seed: 9, ..LinkSpec::acoustic() });
    assert!(s.warnings.iter().all(|w| !w.key.starts_with("communication")), "{:?}", s.warnings);
}
