//! `[navigation]` and `[communication]` of a scenario, and the `sensors` tables of the parameter
//! file's vehicle models: every check, with the file and the key at fault, and the conversion
//! into [`NavigationSettings`], [`CommunicationSettings`] and [`SensorSpec`]s.
//!
//! The keys, their units and defaults are listed in [`crate::scenario`]. A sensor table of a
//! parameter file is written like every other value there, each value bare or a record:
//! ```toml
//! [[vehicle_models.minerva.sensors]]
//! kind = "dvl"                      # depth | ahrs | dvl | usbl | gnss
//! mounting.position = { value = [0.30, 0.0, 0.25], unit = "m", status = "assumed", source = "..." }
//! rate_hz = { value = 7.0, unit = "Hz", status = "found-2nd", source = "..." }
//! ```
//! The records are stripped to their values (each logged with its provenance in the
//! [`ParamLog`], like every parameter), then the spec is deserialized (missing keys take the
//! sensor's datasheet default, unknown keys are refused) and checked ([`SensorSpec::check`]).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::base::error::ConfigError;
use crate::comms::{CommunicationSettings, LinkPreset, LinkSpec};
use crate::navigation::ekf::{Gate, ProcessNoise};
use crate::navigation::{EkfTuning, Mounting, NavigationMode, NavigationSettings, SensorSpec};
use crate::scenario::Control;
use crate::scenario::check::Checker;
use crate::scenario::file::{CommunicationFile, GateFile, LinkFile, NavigationFile, NavigationModeFile};
use crate::scenario::param::{Param, ParamLog};

/// The values of a sensor table's `kind`.
pub const SENSOR_KINDS: [&str; 5] = ["depth", "ahrs", "dvl", "usbl", "gnss"];

/// Most sensors one vehicle model may carry (every sensor is polled every step; a real vehicle
/// carries a handful).
pub const MAX_SENSORS_PER_MODEL: usize = 64;

/// One vehicle of the fleet as navigation sees it: its name, its model, the file defining the
/// model and the model's sensors.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FleetSensors {
    /// Vehicle name (`V1`).
    pub(crate) name: String,
    /// Model name in `vehicle_models`.
    pub(crate) model: String,
    /// The parameter file defining the model.
    pub(crate) model_file: PathBuf,
    /// The model's sensors.
    pub(crate) sensors: Vec<SensorSpec>,
}

/// The sensor specs of the `sensors` tables at `key` (`vehicle_models.<m>.sensors`), in order.
/// Every record is logged in `log` under `key[i].<field>`; errors name `key[i].<field>` with the
/// reason (from [`SensorSpec::check`] for values out of range). A mounting angle above 2 pi is
/// accepted with a warning ("did you mean degrees?").
pub fn sensor_specs(
    c: &Checker,
    key: &str,
    tables: &[toml::Table],
    log: &mut ParamLog,
) -> Result<Vec<SensorSpec>, ConfigError> {
    if tables.len() > MAX_SENSORS_PER_MODEL {
        return Err(c.error(
            key,
            format!("{} sensors, more than the {MAX_SENSORS_PER_MODEL} a vehicle model may carry", tables.len()),
        ));
    }
    tables.iter().enumerate().map(|(i, t)| sensor_spec(c, &format!("{key}[{i}]"), t, log)).collect()
}

fn sensor_spec(c: &Checker, key: &str, table: &toml::Table, log: &mut ParamLog) -> Result<SensorSpec, ConfigError> {
    let kinds = SENSOR_KINDS.map(|k| format!("\"{k}\"")).join(", ");
    let kind_key = format!("{key}.kind");
    let kind = match table.get("kind") {
        Some(toml::Value::String(k)) if SENSOR_KINDS.contains(&k.as_str()) => k.clone(),
        Some(toml::Value::String(k)) => {
            let shown: String = k.chars().take(40).collect();
            return Err(c.error(&kind_key, format!("`{shown}` is not a sensor kind (expected one of {kinds})")));
        }
        Some(other) => {
            return Err(c.error(&kind_key, format!("must be a string, one of {kinds}; got {}", other.type_str())));
        }
        None => return Err(c.error(&kind_key, format!("missing: every sensor table needs `kind` ({kinds})"))),
    };
    let mut stripped = toml::Table::new();
    for (k, v) in table {
        let value = if k == "kind" { v.clone() } else { strip(c, &format!("{key}.{k}"), v, log)? };
        stripped.insert(k.clone(), value);
    }
    let spec = SensorSpec::deserialize(toml::Value::Table(stripped.clone()))
        .map_err(|e| locate(c, key, &kind, &stripped, e.message()))?;
    spec.check().map_err(|why| c.error(&check_key(key, &kind, &why), why))?;
    for (j, v) in mounting(&spec).rpy.iter().enumerate() {
        c.radians(&format!("{key}.mounting.rpy[{j}]"), *v)?;
    }
    Ok(spec)
}

/// A value with its records replaced by their values, each logged under its key.
fn strip(c: &Checker, key: &str, v: &toml::Value, log: &mut ParamLog) -> Result<toml::Value, ConfigError> {
    match v {
        toml::Value::Table(t) if t.contains_key("value") => {
            let p = Param::<toml::Value>::deserialize(v.clone()).map_err(|e| {
                c.error(key, format!("a parameter record {{ value, unit, status, source, note }}: {}", e.message()))
            })?;
            if p.value.is_table() {
                return Err(c.error(&format!("{key}.value"), "must be a number or an array of numbers, not a table"));
            }
            log.push(key, p.value.to_string(), p.provenance.clone());
            Ok(p.value)
        }
        toml::Value::Table(t) => {
            let mut out = toml::Table::new();
            for (k, inner) in t {
                out.insert(k.clone(), strip(c, &format!("{key}.{k}"), inner, log)?);
            }
            Ok(toml::Value::Table(out))
        }
        other => {
            log.push(key, other.to_string(), None);
            Ok(other.clone())
        }
    }
}

/// The key a deserialization error of a sensor table is about: the first field that fails on
/// its own (a wrong type, an unknown key, an unknown key inside `mounting`).
fn locate(c: &Checker, key: &str, kind: &str, stripped: &toml::Table, whole: &str) -> ConfigError {
    for (k, v) in stripped.iter().filter(|(k, _)| k.as_str() != "kind") {
        let mut one = toml::Table::new();
        one.insert("kind".into(), toml::Value::String(kind.to_string()));
        one.insert(k.clone(), v.clone());
        if let Err(e) = SensorSpec::deserialize(toml::Value::Table(one)) {
            let msg = e.message().to_string();
            let inner = if v.is_table() {
                msg.strip_prefix("unknown field `").and_then(|r| r.split('`').next()).map(|n| format!(".{n}"))
            } else {
                None
            };
            return c.error(&format!("{key}.{k}{}", inner.unwrap_or_default()), format!("{kind} sensor: {msg}"));
        }
    }
    c.error(key, format!("{kind} sensor: {whole}"))
}

/// `key.<field>` for a check message `"<kind>.<field> must ..."`, else `key`.
fn check_key(key: &str, kind: &str, why: &str) -> String {
    match why.strip_prefix(kind).and_then(|r| r.strip_prefix('.')).and_then(|r| r.split(' ').next()) {
        Some(field) if !field.is_empty() => format!("{key}.{field}"),
        _ => key.to_string(),
    }
}

fn mounting(spec: &SensorSpec) -> &Mounting {
    match spec {
        SensorSpec::Depth(s) => &s.mounting,
        SensorSpec::Ahrs(s) => &s.mounting,
        SensorSpec::Dvl(s) => &s.mounting,
        SensorSpec::Usbl(s) => &s.mounting,
        SensorSpec::Gnss(s) => &s.mounting,
    }
}

/// The `[navigation]` settings. `vehicles` is the fleet (empty without one), `control` the
/// checked control and `dt` the step: `mode = "ekf"` needs the closed loop, a fleet and sensors
/// on every vehicle (an error naming the model's `sensors` key in its parameter file otherwise),
/// and a `window_s` of at least one control period (`dt` times the controller's step ratio).
pub(crate) fn navigation(
    c: &Checker,
    scenario: &Path,
    raw: &NavigationFile,
    vehicles: &[FleetSensors],
    control: &Control,
    dt: f64,
) -> Result<NavigationSettings, ConfigError> {
    let q_lin = match raw.q_lin {
        Some(v) => c.non_negative("navigation.q_lin", v)?,
        None => EkfTuning::DEFAULT_Q_LIN,
    };
    let q_ang = match raw.q_ang {
        Some(v) => c.non_negative("navigation.q_ang", v)?,
        None => EkfTuning::DEFAULT_Q_ANG,
    };
    let process_noise = ProcessNoise::new(q_lin, q_ang).map_err(|r| c.error("navigation.q_lin", r))?;
    let period = match control {
        Control::ClosedLoop(cl) => cl.ctrl_every as f64 * dt,
        _ => dt,
    };
    let window_s = match raw.window_s {
        Some(w) => c.positive("navigation.window_s", w)?,
        None => EkfTuning::DEFAULT_WINDOW_S,
    };
    let mut initial_std = EkfTuning::DEFAULT_INITIAL_STD;
    if let Some(v) = raw.initial_std {
        for (i, s) in v.iter().enumerate() {
            let k = format!("navigation.initial_std[{i}]");
            c.positive(&k, *s)
                .map_err(|e| c.error(&k, format!("{} (a 1-sigma of P0 = diag(initial_std^2))", e.reason)))?;
        }
        initial_std = v;
    }
    let mut initial_error = [0.0; 12];
    if let Some(v) = raw.initial_error {
        c.all_finite("navigation.initial_error", &v)?;
        initial_error = v;
    }
    let gate = match raw.gate {
        GateFile::Off => None,
        GateFile::Chi2 => Some(Gate::chi2_999()),
        GateFile::Given(t) => {
            let n1 = c.positive("navigation.gate.nis_1dof", t.nis_1dof)?;
            let n3 = c.positive("navigation.gate.nis_3dof", t.nis_3dof)?;
            Some(Gate::new(n1, n3).map_err(|r| c.error("navigation.gate", r))?)
        }
    };
    let mode = match raw.mode {
        NavigationModeFile::Truth => NavigationMode::Truth,
        NavigationModeFile::Ekf => NavigationMode::Ekf,
    };
    if mode == NavigationMode::Ekf {
        if window_s < period * (1.0 - 1e-9) {
            return Err(c.error(
                "navigation.window_s",
                format!("{window_s} s is shorter than one filter step, the control period {period} s"),
            ));
        }
        if !matches!(control, Control::ClosedLoop(_)) {
            return Err(c.error(
                "navigation.mode",
                "\"ekf\" needs [control] mode = \"closed_loop\": the estimate is what the controller sees, and this scenario's control is open loop",
            ));
        }
        if vehicles.is_empty() {
            return Err(
                c.error("navigation.mode", "\"ekf\" needs a fleet: a composed body whose vehicles have thrusters")
            );
        }
        if let Some(v) = vehicles.iter().find(|v| v.sensors.is_empty()) {
            return Err(ConfigError::new(
                &v.model_file,
                format!("vehicle_models.{}.sensors", v.model),
                format!(
                    "missing: navigation.mode = \"ekf\" in {} needs sensors on every vehicle, and vehicle `{}` (model `{}`) has none; add [[vehicle_models.{}.sensors]] tables",
                    scenario.display(),
                    v.name,
                    v.model,
                    v.model
                ),
            ));
        }
    }
    Ok(NavigationSettings {
        mode,
        seed: raw.seed,
        sensors: vehicles.iter().map(|v| v.sensors.clone()).collect(),
        tuning: EkfTuning { process_noise, window_s, initial_std, initial_error, gate },
    })
}

/// The `[communication]` settings for a fleet of vehicles named `names` (fleet order; empty
/// without a fleet). The overrides replace the preset's fields; the result must pass
/// [`LinkSpec::validate`] (the error names the field's key). A link that is not ideal with fewer
/// than two vehicles is accepted with a warning: nothing crosses it.
pub(crate) fn communication(
    c: &Checker,
    raw: &CommunicationFile,
    names: &[String],
) -> Result<CommunicationSettings, ConfigError> {
    let preset = match raw.link {
        LinkFile::Ideal => LinkPreset::Ideal,
        LinkFile::Tether => LinkPreset::Tether,
        LinkFile::Acoustic => LinkPreset::Acoustic,
    };
    let mut spec = preset.spec();
    for (field, value) in [
        (&mut spec.latency, raw.latency),
        (&mut spec.jitter, raw.jitter),
        (&mut spec.loss, raw.loss),
        (&mut spec.rate, raw.rate),
        (&mut spec.timeout, raw.timeout),
    ] {
        if let Some(v) = value {
            *field = v;
        }
    }
    if let Some(s) = raw.seed {
        spec.seed = s;
    }
    spec.validate().map_err(|why| {
        let field = why.split(' ').next().unwrap_or("");
        let key = match field {
            "latency" | "jitter" | "loss" | "rate" | "timeout" => format!("communication.{field}"),
            _ => "communication".to_string(),
        };
        c.error(&key, format!("{why} (link = \"{}\" with the keys given)", preset.name()))
    })?;
    let master = match &raw.master {
        None => 0,
        Some(n) => names.iter().position(|x| x == n).ok_or_else(|| {
            let shown: String = n.chars().take(40).collect();
            if names.is_empty() {
                c.error("communication.master", format!("`{shown}`: this body has no fleet (vehicles with thrusters)"))
            } else {
                c.error("communication.master", format!("no vehicle named `{shown}` (vehicles: {})", names.join(", ")))
            }
        })?,
    };
    if spec.with_seed(0) != LinkSpec::ideal() && names.len() < 2 {
        c.warn(
            "communication.link",
            format!(
                "a {} link with {} vehicle{} has no effect: no other vehicle's data or commands cross it",
                preset.name(),
                names.len(),
                if names.len() == 1 { "" } else { "s" }
            ),
        );
    }
    Ok(CommunicationSettings { preset, spec, master })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigation::{AhrsSpec, DepthSpec, DvlSpec, GnssSpec, UsblSpec, default_specs};

    fn checker() -> Checker {
        Checker::new(Path::new("p.toml"))
    }

    fn tables(text: &str) -> Vec<toml::Table> {
        #[derive(Deserialize)]
        struct F {
            sensors: Vec<toml::Table>,
        }
        toml::from_str::<F>(text).unwrap().sensors
    }

    fn specs(text: &str) -> Result<(Vec<SensorSpec>, ParamLog), ConfigError> {
        let mut log = ParamLog::default();
        sensor_specs(&checker(), "vehicle_models.m.sensors", &tables(text), &mut log).map(|s| (s, log))
    }

    #[test]
    fn records_are_stripped_to_values_and_logged_with_their_provenance() {
        let (s, log) = specs(
            r#"
            [[sensors]]
            kind = "dvl"
            rate_hz = { value = 5.0, unit = "Hz", status = "assumed", source = "test" }
            mounting.position = { value = [0.3, 0.0, 0.25], unit = "m", status = "assumed", source = "bottom" }
            floor = 0.002
            [[sensors]]
            kind = "depth"
            "#,
        )
        .unwrap();
        let want =
            DvlSpec { rate_hz: 5.0, floor: 0.002, mounting: Mounting::at([0.3, 0.0, 0.25]), ..DvlSpec::default() };
        assert_eq!(s, vec![SensorSpec::Dvl(want), SensorSpec::Depth(DepthSpec::default())]);
        let rec = |k: &str| log.records().find(|r| r.key == k).unwrap_or_else(|| panic!("{k}: {log:?}"));
        let r = rec("vehicle_models.m.sensors[0].rate_hz");
        assert_eq!(r.value, "5.0");
        assert_eq!(r.provenance.unit.as_deref(), Some("Hz"));
        assert_eq!(r.provenance.source.as_deref(), Some("test"));
        assert_eq!(rec("vehicle_models.m.sensors[0].mounting.position").value, "[0.3, 0.0, 0.25]");
        // a bare value is logged without provenance; `kind` is not a parameter
        assert_eq!(rec("vehicle_models.m.sensors[0].floor").provenance, Default::default());
        assert!(log.records().all(|r| !r.key.ends_with(".kind")));
        assert_eq!(log.len(), 3);
    }

    #[test]
    fn bad_tables_name_the_key_and_the_reason() {
        for (text, key, reason) in [
            (
                "kind = \"dvl\"\nrate_hz = { value = 0.0, unit = \"Hz\" }",
                "sensors[0].rate_hz",
                "dvl.rate_hz must be positive",
            ),
            ("kind = \"sonar\"", "sensors[0].kind", "`sonar` is not a sensor kind"),
            ("rate_hz = 1.0", "sensors[0].kind", "missing"),
            ("kind = 3", "sensors[0].kind", "must be a string"),
            ("kind = \"dvl\"\nrate = 5.0", "sensors[0].rate", "unknown field `rate`"),
            ("kind = \"gnss\"\nrate_hz = \"fast\"", "sensors[0].rate_hz", "invalid type"),
            ("kind = \"usbl\"\nmounting.pos = [0, 0, 0]", "sensors[0].mounting.pos", "unknown field `pos`"),
            (
                "kind = \"ahrs\"\ngyro_arw = { value = 1e-4, units = \"rad\" }",
                "sensors[0].gyro_arw",
                "unknown field `units`",
            ),
            (
                "kind = \"ahrs\"\ngyro_arw = { value = 1e-4, status = \"found-1st\" }",
                "sensors[0].gyro_arw",
                "found-1st",
            ),
            (
                "kind = \"dvl\"\nmin_altitude = 5.0\nmax_altitude = 2.0",
                "sensors[0].max_altitude",
                "exceed min_altitude",
            ),
            ("kind = \"usbl\"\nmounting.position = [0.0, nan, 0.0]", "sensors[0].mounting.position[1]", "finite"),
            (
                "kind = \"depth\"\nmounting = { value = { position = [0, 0, 0] } }",
                "sensors[0].mounting.value",
                "not a table",
            ),
        ] {
            let e = specs(&format!("[[sensors]]\n{text}\n")).unwrap_err();
            assert_eq!(e.file, Path::new("p.toml"), "{text}");
            assert_eq!(e.key, format!("vehicle_models.m.{key}"), "{text}: {e}");
            assert!(e.reason.contains(reason), "{text}: {e}");
        }
        // the second table's error names index 1
        let e =
            specs("[[sensors]]\nkind = \"depth\"\n[[sensors]]\nkind = \"gnss\"\nvertical_std = -1.0\n").unwrap_err();
        assert_eq!(e.key, "vehicle_models.m.sensors[1].vertical_std", "{e}");
        let many = "[[sensors]]\nkind = \"depth\"\n".repeat(MAX_SENSORS_PER_MODEL + 1);
        assert!(specs(&many).unwrap_err().reason.contains("more than the 64"));
    }

    #[test]
    fn a_mounting_angle_in_degrees_is_accepted_with_a_warning() {
        let c = checker();
        let mut log = ParamLog::default();
        let t = tables("[[sensors]]\nkind = \"ahrs\"\nmounting.rpy = [0.0, 0.0, 90.0]\n");
        sensor_specs(&c, "s", &t, &mut log).unwrap();
        let w = c.take_warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].key, "s[0].mounting.rpy[2]");
        assert!(w[0].reason.contains("did you mean degrees"), "{}", w[0].reason);
    }

    /// The shipped Minerva suite: the datasheet defaults of every spec but the mountings (on the
    /// hull box), the AHRS gravity (the file's 9.81 m/s^2) and the two biases a pre-dive
    /// calibration leaves (depth zeroed at the surface: 0.010 m; gyro bias estimated at rest:
    /// the in-run stability 10 deg/h), every value a full record.
    #[test]
    fn the_minerva_file_carries_the_default_suite_on_its_hull() {
        let text = include_str!("../../params/minerva.toml");
        let raw: toml::Table = toml::from_str(text).unwrap();
        let t: Vec<toml::Table> = raw["vehicle_models"]["minerva"]["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_table().unwrap().clone())
            .collect();
        let mut log = ParamLog::default();
        let got = sensor_specs(&checker(), "vehicle_models.minerva.sensors", &t, &mut log).unwrap();
        let kinds: Vec<_> = got.iter().map(|s| s.kind()).collect();
        assert_eq!(kinds, default_specs().map(|s| s.kind()));
        // hull box 1.44 x 0.82 x 0.80 m centred at z = -0.15 m
        let inside = |p: [f64; 3]| p[0].abs() <= 0.72 && p[1].abs() <= 0.41 && (-0.55..=0.25).contains(&p[2]);
        for (g, d) in got.iter().zip(default_specs()) {
            let m = *mounting(g);
            assert!(inside(m.position), "{g:?}");
            assert_eq!(m.rpy, [0.0; 3]);
            let same = match (*g, d) {
                (SensorSpec::Depth(a), SensorSpec::Depth(b)) => {
                    a == DepthSpec { mounting: m, bias_std: 0.01, ..b } && (b.bias_std - 0.0497).abs() < 1e-4
                }
                (SensorSpec::Ahrs(a), SensorSpec::Ahrs(b)) => {
                    let in_run = 10f64.to_radians() / 3600.0;
                    (a.gyro_bias_std - in_run).abs() < 1e-15
                        && a == AhrsSpec { mounting: m, gravity: 9.81, gyro_bias_std: a.gyro_bias_std, ..b }
                        && b.gravity == 9.80665
                        && b.gyro_bias_std > 100.0 * in_run
                }
                (SensorSpec::Dvl(a), SensorSpec::Dvl(b)) => a == DvlSpec { mounting: m, ..b },
                (SensorSpec::Usbl(a), SensorSpec::Usbl(b)) => a == UsblSpec { mounting: m, ..b },
                (SensorSpec::Gnss(a), SensorSpec::Gnss(b)) => a == GnssSpec { mounting: m, ..b },
                _ => false,
            };
            assert!(same, "{g:?} vs {d:?}");
        }
        // the DVL at the bottom face, the USBL and GNSS on top, depth and AHRS near the origin
        assert_eq!(mounting(&got[2]).position[2], 0.25);
        assert_eq!(mounting(&got[3]).position[2], -0.55);
        assert_eq!(mounting(&got[4]).position[2], -0.55);
        assert!(mounting(&got[0]).position.iter().chain(&mounting(&got[1]).position).all(|v| v.abs() <= 0.15));
        // every value a full record: value, unit, status and source
        let sensor_records: Vec<_> = log.records().filter(|r| r.key.contains(".sensors[")).collect();
        assert_eq!(sensor_records.len(), 7 + 13 + 9 + 10 + 6);
        for r in &sensor_records {
            let p = &r.provenance;
            assert!(p.unit.is_some() && p.status.is_some() && p.source.is_some(), "{r:?}");
        }
        assert_eq!(log.unit_slip(), None);
    }

    #[test]
    fn a_unit_that_contradicts_a_sensor_key_is_a_slip() {
        let (_, log) = specs("[[sensors]]\nkind = \"ahrs\"\nheading_std = { value = 1.0, unit = \"deg\" }\n").unwrap();
        let (key, why) = log.unit_slip().unwrap();
        assert_eq!(key, "vehicle_models.m.sensors[0].heading_std.unit");
        assert!(why.contains("read in, rad"), "{why}");
    }

    fn nav(text: &str) -> NavigationFile {
        toml::from_str(text).unwrap()
    }

    /// The built-in scenario's closed loop, run every 5 steps (a 0.05 s control period at 0.01 s).
    fn closed_loop() -> Control {
        let mut control = crate::scenario::builtin_default().unwrap().control;
        let Control::ClosedLoop(cl) = &mut control else { panic!("the built-in scenario is closed-loop") };
        cl.ctrl_every = 5;
        control
    }

    fn fleet(n: usize) -> Vec<FleetSensors> {
        (0..n)
            .map(|i| FleetSensors {
                name: format!("V{}", i + 1),
                model: "m".into(),
                model_file: PathBuf::from("p.toml"),
                sensors: default_specs().to_vec(),
            })
            .collect()
    }

    #[test]
    fn navigation_defaults_are_the_ekf_tuning_defaults_and_truth() {
        let s = navigation(&checker(), Path::new("s.toml"), &nav(""), &fleet(2), &closed_loop(), 0.01).unwrap();
        assert_eq!(s.mode, NavigationMode::Truth);
        assert_eq!(s.seed, 0);
        assert_eq!(s.tuning, EkfTuning::default());
        assert_eq!(s.sensors, vec![default_specs().to_vec(); 2]);
    }

    #[test]
    fn navigation_keys_reach_the_settings() {
        let text = "mode = \"ekf\"\nseed = 42\nq_lin = 2e-3\nq_ang = 0.0\nwindow_s = 1.5\n\
                    initial_std = [1, 1, 1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.05, 0.05, 0.05]\n\
                    initial_error = [0.5, 0, 0, 0, 0, 0.01, 0, 0, 0, 0, 0, 0]\ngate = { nis_1dof = 9.0, nis_3dof = 12.5 }\n";
        let s = navigation(&checker(), Path::new("s.toml"), &nav(text), &fleet(2), &closed_loop(), 0.01).unwrap();
        assert_eq!(s.mode, NavigationMode::Ekf);
        assert_eq!(s.seed, 42);
        assert_eq!((s.tuning.process_noise.q_lin(), s.tuning.process_noise.q_ang()), (2e-3, 0.0));
        assert_eq!(s.tuning.window_s, 1.5);
        assert_eq!(s.tuning.initial_std[3], 0.1);
        assert_eq!(s.tuning.initial_error[5], 0.01);
        let g = s.tuning.gate.unwrap();
        assert_eq!((g.threshold(1), g.threshold(3)), (9.0, 12.5));
        let on = navigation(&checker(), Path::new("s.toml"), &nav("gate = true"), &[], &closed_loop(), 0.01).unwrap();
        assert_eq!(on.tuning.gate, Some(Gate::chi2_999()));
        let off = navigation(&checker(), Path::new("s.toml"), &nav("gate = false"), &[], &closed_loop(), 0.01).unwrap();
        assert_eq!(off.tuning.gate, None);
    }

    #[test]
    fn bad_navigation_keys_are_named() {
        let open = Control::OpenLoop { tau: Default::default() };
        let twelve = |i: usize, v: f64| {
            let mut a = ["0.5"; 12].map(String::from);
            a[i] = v.to_string();
            format!("[{}]", a.join(", "))
        };
        for (text, control, key, reason) in [
            ("q_lin = -1e-3".to_string(), closed_loop(), "navigation.q_lin", "negative"),
            ("q_ang = nan".to_string(), closed_loop(), "navigation.q_ang", "finite"),
            ("window_s = 0.0".to_string(), closed_loop(), "navigation.window_s", "positive"),
            // the closed loop runs every 5 steps of 0.01 s: a window of 0.04 s is less than one
            (
                "mode = \"ekf\"\nwindow_s = 0.04".to_string(),
                closed_loop(),
                "navigation.window_s",
                "control period 0.05 s",
            ),
            (format!("initial_std = {}", twelve(7, 0.0)), closed_loop(), "navigation.initial_std[7]", "positive"),
            (
                format!("initial_error = {}", twelve(2, f64::INFINITY)),
                closed_loop(),
                "navigation.initial_error[2]",
                "finite",
            ),
            (
                "gate = { nis_1dof = 0.0, nis_3dof = 3.0 }".to_string(),
                closed_loop(),
                "navigation.gate.nis_1dof",
                "positive",
            ),
            ("mode = \"ekf\"".to_string(), open, "navigation.mode", "closed_loop"),
        ] {
            let e = navigation(&checker(), Path::new("s.toml"), &nav(&text), &fleet(2), &control, 0.01).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
            assert!(e.reason.contains(reason), "{text}: {e}");
        }
        // a vehicle without sensors: the error names its model's key in its parameter file
        let mut f = fleet(3);
        f[1].model = "bare".into();
        f[1].model_file = PathBuf::from("models.toml");
        f[1].sensors.clear();
        let e =
            navigation(&checker(), Path::new("s.toml"), &nav("mode = \"ekf\""), &f, &closed_loop(), 0.01).unwrap_err();
        assert_eq!((e.file.as_path(), e.key.as_str()), (Path::new("models.toml"), "vehicle_models.bare.sensors"));
        assert!(e.reason.contains("vehicle `V2`") && e.reason.contains("s.toml"), "{e}");
        // truth mode needs neither sensors nor a window covering the control period
        assert!(navigation(&checker(), Path::new("s.toml"), &nav("window_s = 0.04"), &f, &closed_loop(), 0.01).is_ok());
        let e =
            navigation(&checker(), Path::new("s.toml"), &nav("mode = \"ekf\""), &[], &closed_loop(), 0.01).unwrap_err();
        assert!(e.reason.contains("needs a fleet"), "{e}");
        // unknown keys and modes are refused by the parser
        assert!(toml::from_str::<NavigationFile>("mode = \"kalman\"").is_err());
        assert!(toml::from_str::<NavigationFile>("q = 1.0").is_err());
        assert!(toml::from_str::<NavigationFile>("gate = { nis_1dof = 1.0 }").is_err());
        assert!(toml::from_str::<NavigationFile>("gate = 1").is_err());
        assert!(
            toml::from_str::<NavigationFile>("initial_std = [1, 2, 3]").unwrap_err().to_string().contains("exactly 12")
        );
    }

    fn comm(text: &str) -> CommunicationFile {
        toml::from_str(text).unwrap()
    }

    fn names(n: usize) -> Vec<String> {
        fleet(n).into_iter().map(|v| v.name).collect()
    }

    #[test]
    fn communication_presets_overrides_and_master() {
        let c = checker();
        let s = communication(&c, &comm(""), &names(2)).unwrap();
        assert_eq!(s, CommunicationSettings::default());
        let s = communication(&c, &comm("link = \"acoustic\"\nmaster = \"V2\""), &names(3)).unwrap();
        assert_eq!((s.preset, s.spec, s.master), (LinkPreset::Acoustic, LinkSpec::acoustic(), 1));
        let s = communication(
            &c,
            &comm("link = \"tether\"\nlatency = 0.02\njitter = 0.0\nloss = 0.1\nrate = inf\ntimeout = 0.5\nseed = 7"),
            &names(2),
        )
        .unwrap();
        let want = LinkSpec { latency: 0.02, jitter: 0.0, loss: 0.1, rate: f64::INFINITY, timeout: 0.5, seed: 7 };
        assert_eq!((s.preset, s.spec), (LinkPreset::Tether, want));
        // `timeout = inf`: never times out
        let s = communication(&c, &comm("link = \"acoustic\"\ntimeout = inf"), &names(2)).unwrap();
        assert_eq!(s.spec.timeout, f64::INFINITY);
        assert!(c.take_warnings().is_empty());
    }

    #[test]
    fn bad_communication_keys_are_named() {
        for (text, key, reason) in [
            ("link = \"acoustic\"\nloss = 1.0", "communication.loss", "[0, 1)"),
            ("link = \"tether\"\nlatency = -0.1", "communication.latency", "finite and >= 0"),
            ("link = \"tether\"\njitter = inf", "communication.jitter", "finite and >= 0"),
            ("link = \"tether\"\nrate = 0.0", "communication.rate", "positive"),
            // the acoustic preset's 10 s timeout against a 0.05 Hz rate: one message every 20 s
            ("link = \"acoustic\"\nrate = 0.05", "communication.timeout", "transmit period 1/rate = 20 s"),
            ("rate = 2.0\ntimeout = 0.4", "communication.timeout", "1/rate = 0.5 s"),
            ("master = \"V9\"", "communication.master", "no vehicle named `V9` (vehicles: V1, V2)"),
        ] {
            let e = communication(&checker(), &comm(text), &names(2)).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
            assert!(e.reason.contains(reason), "{text}: {e}");
        }
        let e = communication(&checker(), &comm("master = \"V1\""), &[]).unwrap_err();
        assert!(e.reason.contains("no fleet"), "{e}");
        assert!(toml::from_str::<CommunicationFile>("link = \"radio\"").is_err());
        assert!(toml::from_str::<CommunicationFile>("delay = 1.0").is_err());
        assert!(toml::from_str::<CommunicationFile>("seed = -1").is_err());
    }

    #[test]
    fn a_real_link_with_one_vehicle_is_accepted_with_a_warning() {
        let c = checker();
        let s = communication(&c, &comm("link = \"acoustic\""), &names(1)).unwrap();
        assert_eq!(s.spec, LinkSpec::acoustic());
        let w = c.take_warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].key, "communication.link");
        assert!(w[0].reason.contains("no effect"), "{}", w[0].reason);
        // an ideal link with another seed is still ideal: no warning
        communication(&c, &comm("seed = 3"), &names(1)).unwrap();
        assert!(c.take_warnings().is_empty());
        // an ideal preset made slow by an override is a real link
        communication(&c, &comm("latency = 0.5"), &names(1)).unwrap();
        assert_eq!(c.take_warnings().len(), 1);
    }
}
