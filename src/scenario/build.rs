//! Scenario file -> domain values: every check, with the file and the key at fault.
//!
//! `build` parses the TOML into [`crate::scenario::file`] types and converts each section in its
//! own function: simulation clock, mission, initial state, body and fleet, allocation, control.

use std::path::Path;

use crate::base::dof::eta_from_axes;
use crate::base::error::ConfigError;
use crate::base::math::Vector12;
use crate::fleet::Fleet;
use crate::guidance::mission::Mission;
use crate::propulsion::AllocationSettings;
use crate::scenario::body::BodyConfig;
use crate::scenario::check::{Checker, propulsion_error, toml_error};
use crate::scenario::file::{
    ClosedLoopFile, ControlFile, CurrentEstimateFile, PropulsionFile, ReferenceKind, ScenarioFile,
};
use crate::scenario::navigation::FleetSensors;
use crate::scenario::overrides::{Overrides, SET_OPTION, Target};
use crate::scenario::param::ParamLog;
use crate::scenario::{Body, ClosedLoopConfig, Control, CurrentEstimate, MAX_STEPS, Origin, Scenario, read};

fn vec_checked<const N: usize>(c: &Checker, key: &str, v: [f64; N]) -> Result<nalgebra::SVector<f64, N>, ConfigError> {
    c.all_finite(key, &v)?;
    Ok(nalgebra::SVector::<f64, N>::from(v))
}

/// Parse and check the scenario `text` read from `path`, with `overrides` applied.
pub(crate) fn build(
    path: &Path,
    text: &str,
    origin: Origin<'_>,
    overrides: &Overrides,
) -> Result<Scenario, ConfigError> {
    build_unnamed(path, text, origin, overrides).map_err(|e| name_override(e, path, overrides))
}

/// An error about a key an override set names the override (and drops the line number, which
/// would point into the re-serialised text).
fn name_override(mut e: ConfigError, scenario: &Path, overrides: &Overrides) -> ConfigError {
    if e.file.as_path() == Path::new(SET_OPTION) || overrides.is_empty() {
        return e;
    }
    let target = if e.file.as_path() == scenario { Target::Scenario } else { Target::Params };
    if overrides.touches(target) {
        e.line = None;
    }
    let named = overrides.naming(target, &e.key);
    if !named.is_empty() {
        let keys: Vec<String> = named.iter().map(|o| format!("--set {}", o.key)).collect();
        e.reason = format!("{} (set by {})", e.reason, keys.join(", "));
    } else if overrides.touches(target) {
        let keys: Vec<String> = overrides.texts().iter().map(|t| format!("--set {t}")).collect();
        e.reason = format!("{} (in the file as changed by {})", e.reason, keys.join(", "));
    }
    e
}

/// The scenario file `text` (from `path`) with the scenario's overrides applied. With overrides,
/// the values are read from the overridden table directly (what the overridden text, written
/// and parsed again, would give); a table that does not read is read again from that text, for
/// the error with its line.
fn scenario_file(path: &Path, text: &str, overrides: &Overrides) -> Result<ScenarioFile, ConfigError> {
    if !overrides.touches(Target::Scenario) {
        return toml::from_str(text).map_err(|e| toml_error(path, text, &e));
    }
    let table = overrides.apply_to_table(Target::Scenario, path, text)?;
    match toml::Value::Table(table).try_into::<ScenarioFile>() {
        Ok(raw) => Ok(raw),
        Err(_) => {
            let applied = overrides.apply(Target::Scenario, path, text)?;
            toml::from_str(&applied).map_err(|e| toml_error(path, &applied, &e))
        }
    }
}

fn build_unnamed(path: &Path, text: &str, origin: Origin<'_>, overrides: &Overrides) -> Result<Scenario, ConfigError> {
    let raw = scenario_file(path, text, overrides)?;
    let c = Checker::new(path);
    let (duration, dt) = clock(&c, raw.simulation.duration, raw.simulation.dt)?;
    let mission = mission(&c, &raw, dt)?;
    let initial = initial_state(&c, &raw)?;
    let environment = crate::scenario::environment::environment(&c, &raw.environment, duration)?;
    let mut params = ParamLog::default();
    let (body, fleet, thruster_keys, parameter_text, fleet_sensors) =
        body_and_fleet(&c, path, &raw.body, raw.propulsion.as_ref(), origin, overrides, &mut params)?;
    if raw.environment.free_surface
        && let Body::Composed { body, file } = &body
    {
        // every part needs a hull for the free surface: say which does not, before any run
        crate::model::composition::free_surface_at(&body.parts, &body.parts_at_o, body.coupling).map_err(|r| {
            ConfigError::new(
                file,
                "vehicle_models",
                format!("{r} (environment.free_surface is on in {})", path.display()),
            )
        })?;
    }
    let free_surface = raw.environment.free_surface && matches!(body, Body::Composed { .. });
    if let Body::Composed { body, .. } = &body {
        crate::scenario::environment::check_against_body(&c, &environment, &body.parts, &initial, mission.as_ref());
    }
    if let Some(f) = &fleet {
        step_resolves_motor_lag(&c, dt, f)?;
    }
    // the parameter file's units were checked with it; what is left is the scenario's own
    if let Some((key, why)) = params.unit_slip() {
        return Err(c.error(&key, why));
    }
    let allocation = allocation(&c, path, &raw, fleet.as_ref(), &body, &thruster_keys)?;
    let control = control(&c, path, raw.control, fleet.as_ref(), &body, mission.is_some(), dt)?;
    let navigation = crate::scenario::navigation::navigation(&c, path, &raw.navigation, &fleet_sensors, &control, dt)?;
    let names: Vec<String> = fleet_sensors.iter().map(|v| v.name.clone()).collect();
    let communication = crate::scenario::navigation::communication(&c, &raw.communication, &names)?;
    let name = raw.name.unwrap_or_else(|| {
        path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into())
    });
    // the name titles every figure and names the results folder: short, printable
    if name.is_empty() || name.chars().count() > crate::fleet::MAX_NAME_LEN || name.chars().any(|ch| ch.is_control()) {
        let shown: String = name.chars().take(40).collect();
        return Err(
            c.error("name", format!("`{shown}` must be 1 to {} printable characters", crate::fleet::MAX_NAME_LEN))
        );
    }
    Ok(Scenario {
        name,
        description: raw.description,
        source: path.to_path_buf(),
        text: text.to_string(),
        parameter_text,
        overrides: overrides.texts(),
        warnings: c.take_warnings(),
        duration,
        dt,
        body,
        fleet,
        initial,
        environment,
        free_surface,
        control,
        navigation,
        communication,
        allocation,
        mission,
        params,
        thruster_keys,
        plant_parts: None,
    })
}

/// Deepest start accepted without a warning, m (the Challenger Deep is about 10 935 m).
const MAX_PLAUSIBLE_DEPTH: f64 = 11_000.0;

/// The step must resolve the fastest time constant the model knows: a motor lag of `tau_m` is
/// refused for `dt >= tau_m` (the thrust would jump to its command within one step and the
/// lag, part of the model, would not be simulated).
fn step_resolves_motor_lag(c: &Checker, dt: f64, fleet: &Fleet) -> Result<(), ConfigError> {
    let fastest = fleet
        .propulsion
        .thrusters()
        .iter()
        .filter(|t| t.model.motor_time_constant > 0.0)
        .min_by(|a, b| a.model.motor_time_constant.total_cmp(&b.model.motor_time_constant));
    if let Some(t) = fastest
        && dt >= t.model.motor_time_constant
    {
        return Err(c.error(
            "simulation.dt",
            format!(
                "{dt} s is not smaller than the motor time constant {} s of thruster {} (the fastest time constant of the model): use a step of at most {} s",
                t.model.motor_time_constant,
                t.name,
                t.model.motor_time_constant / 4.0
            ),
        ));
    }
    if let Some(t) = fastest
        && dt > t.model.motor_time_constant / 4.0
    {
        c.warn(
            "simulation.dt",
            format!(
                "{dt} s resolves the motor time constant {} s of thruster {} in fewer than 4 steps: the lag is simulated coarsely (at most {} s resolves it)",
                t.model.motor_time_constant,
                t.name,
                t.model.motor_time_constant / 4.0
            ),
        );
    }
    Ok(())
}

/// A heading hold band, rad: the wrapped heading error is at most pi, so a band of pi or more
/// could never be left (5 rad is almost always 5 deg meant).
fn heading_band(c: &Checker, v: f64) -> Result<f64, ConfigError> {
    let key = "control.hold_tolerance_rad";
    let v = c.positive(key, v)?;
    if v >= std::f64::consts::PI {
        return Err(c.error(
            key,
            format!(
                "{v} rad is half a turn or more, and a wrapped heading error never exceeds pi: the band could never be left; did you mean {v} deg = {:.4} rad?",
                v.to_radians()
            ),
        ));
    }
    Ok(v)
}

fn clock(c: &Checker, duration: f64, dt: f64) -> Result<(f64, f64), ConfigError> {
    let duration = c.positive("simulation.duration", duration)?;
    let dt = c.positive("simulation.dt", dt)?;
    if dt > duration {
        return Err(c.error("simulation.dt", format!("step {dt} s is longer than the duration {duration} s")));
    }
    if duration / dt > MAX_STEPS as f64 {
        return Err(c.error(
            "simulation.duration",
            format!(
                "{duration:e} s in steps of {dt:e} s is {:.3e} steps, more than the {MAX_STEPS} a run may take",
                duration / dt
            ),
        ));
    }
    // the run takes round(duration / dt) steps: a step that does not divide the duration would
    // silently end the run early or late
    let steps = (duration / dt).round();
    if (steps * dt - duration).abs() > 1e-9 * duration {
        return Err(c.error(
            "simulation.dt",
            format!(
                "{dt} s does not divide the duration {duration} s ({steps} steps end at {} s); choose a step that does",
                steps * dt
            ),
        ));
    }
    Ok((duration, dt))
}

fn mission(c: &Checker, raw: &ScenarioFile, dt: f64) -> Result<Option<Mission>, ConfigError> {
    let Some(cfg) = &raw.trajectory else { return Ok(None) };
    for (k, v) in cfg.start.iter().enumerate() {
        if k < 3 {
            c.position(&format!("trajectory.start[{k}]"), *v)?;
        } else {
            c.radians("trajectory.start[3]", *v)?;
        }
    }
    for (i, w) in cfg.waypoints.iter().enumerate() {
        for (k, v) in w.position.iter().enumerate() {
            c.position(&format!("trajectory.waypoints[{i}].position[{k}]"), *v)?;
        }
        if let Some(psi) = w.psi {
            c.radians(&format!("trajectory.waypoints[{i}].psi"), psi)?;
        }
    }
    let m = cfg.build().map_err(|e| c.error("trajectory", e.to_string()))?;
    // the controller samples the mission every dt: a shorter piece would go unseen
    let times = m.trajectory().times();
    if let Some(i) = (1..times.len()).find(|&i| times[i] - times[i - 1] < dt * (1.0 - 1e-9)) {
        return Err(c.error(
            "trajectory.waypoints",
            format!("the interval from {} s to {} s is shorter than the step dt = {dt} s", times[i - 1], times[i]),
        ));
    }
    Ok(Some(m))
}

fn initial_state(c: &Checker, raw: &ScenarioFile) -> Result<Vector12, ConfigError> {
    let eta0: [f64; 6] = match (raw.initial.eta, &raw.trajectory) {
        (Some(e), _) => e,
        (None, Some(m)) => eta_from_axes(m.start).into(),
        (None, None) => [0.0; 6],
    };
    let eta = vec_checked(c, "initial.eta", eta0)?;
    if eta[2] > MAX_PLAUSIBLE_DEPTH {
        c.warn(
            "initial.eta[2]",
            format!("a depth of {} m is below the deepest ocean (about {MAX_PLAUSIBLE_DEPTH} m)", eta[2]),
        );
    }
    // a pose taken from trajectory.start was checked there
    if raw.initial.eta.is_some() {
        for k in 3..6 {
            c.radians(&format!("initial.eta[{k}]"), eta[k])?;
        }
    }
    let nu = vec_checked(c, "initial.nu", raw.initial.nu)?;
    if crate::model::kinematics::euler_singular(eta[4]) {
        return Err(c.error("initial.eta[4]", "pitch at +-90 deg: zyx Euler angles are singular there"));
    }
    // a state the simulation would call diverged at its first step is an input error, said so
    let b = crate::sim::step::DivergenceBounds::default();
    if let Some(i) = (0..3).find(|&i| eta[i].abs() > b.position) {
        return Err(c.error(
            &format!("initial.eta[{i}]"),
            format!("{:e} m is beyond the {:e} m a run may reach", eta[i], b.position),
        ));
    }
    if let Some(i) = (0..6).find(|&i| nu[i].abs() > b.velocity) {
        return Err(c.error(
            &format!("initial.nu[{i}]"),
            format!("{:e} is beyond the {:e} m/s (rad/s) a run may reach", nu[i], b.velocity),
        ));
    }
    let mut initial = Vector12::zeros();
    initial.fixed_rows_mut::<6>(0).copy_from(&eta);
    initial.fixed_rows_mut::<6>(6).copy_from(&nu);
    Ok(initial)
}

/// The body, its fleet (if it has thrusters), the thruster-table keys, the parameter file's
/// text as read (composed bodies) and the fleet's vehicles with their sensors (fleet order;
/// empty without a fleet).
type BodyAndFleet = (Body, Option<Fleet>, Vec<String>, Option<String>, Vec<FleetSensors>);

fn body_and_fleet(
    c: &Checker,
    path: &Path,
    cfg: &BodyConfig,
    propulsion: Option<&PropulsionFile>,
    origin: Origin<'_>,
    overrides: &Overrides,
    params: &mut ParamLog,
) -> Result<BodyAndFleet, ConfigError> {
    let cfg = match cfg {
        BodyConfig::Explicit(_) if overrides.touches(Target::Params) => {
            return Err(ConfigError::new(
                SET_OPTION,
                "params",
                format!("{} has an explicit body and no parameter file for `params.` overrides", path.display()),
            ));
        }
        BodyConfig::Explicit(e) => {
            return Ok((Body::Explicit(Box::new(e.build(c, params)?)), None, Vec::new(), None, Vec::new()));
        }
        BodyConfig::Composed(cfg) => cfg,
    };
    // relative to the scenario's folder; a leading `..` is kept (lexical normalisation only for
    // the built-in set, whose names are normalised)
    let file = path.parent().unwrap_or(Path::new("")).join(&cfg.file);
    let as_read = read(origin, &file, Some((path, "body.file")))?;
    let ptext = if overrides.touches(Target::Params) {
        overrides.apply(Target::Params, &file, &as_read)?
    } else {
        as_read.clone()
    };
    let reader = |p: &Path| read(origin, p, Some((file.as_path(), "models_from")));
    // (its units checked when it was parsed: a slip is refused there, with the file and key)
    // (the composition of its parts, a pure function of them, is remembered with it)
    let (mut assembly, composed) =
        crate::scenario::assembly_memo::remembered_assembly_composed(&file, &ptext, &reader, cfg.coupling)?;
    params.extend_checked(std::mem::take(&mut assembly.log));
    for w in assembly.warnings.drain(..) {
        c.warn_from(w);
    }
    if let Some(n) = propulsion.and_then(|p| p.max_shaft_speed.as_ref()) {
        let v = c.positive("propulsion.max_shaft_speed", params.take("propulsion.max_shaft_speed (override)", n))?;
        for veh in &mut assembly.vehicles {
            for t in &mut veh.thrusters {
                t.max_shaft_speed = n.clone();
                t.max_shaft_speed.value = v;
            }
        }
    }
    let composed = composed.map_err(|e| ConfigError::new(&file, "", format!("the composed body is refused: {e}")))?;
    let overridden = propulsion.is_some_and(|p| p.max_shaft_speed.is_some());
    let fleet = assembly.fleet(&file).map_err(|e| {
        // a limit set by the scenario's override is the scenario's error, not the parameter file's
        if overridden && e.key.ends_with(".max_shaft_speed") {
            ConfigError::new(
                path,
                "propulsion.max_shaft_speed",
                format!("overrides every thruster's limit: {}", e.reason),
            )
        } else {
            e
        }
    })?;
    // the fleet's vehicles are the assembly's, in its order (Assembly::fleet)
    let fleet_sensors = match &fleet {
        Some(_) => assembly
            .vehicles
            .iter()
            .map(|v| FleetSensors {
                name: v.name.clone(),
                model: v.model.clone(),
                model_file: v.model_file.clone(),
                sensors: v.sensors.clone(),
            })
            .collect(),
        None => Vec::new(),
    };
    Ok((
        Body::Composed { body: Box::new(composed), file },
        fleet,
        assembly.thruster_keys(),
        Some(as_read),
        fleet_sensors,
    ))
}

fn allocation(
    c: &Checker,
    path: &Path,
    raw: &ScenarioFile,
    fleet: Option<&Fleet>,
    body: &Body,
    thruster_keys: &[String],
) -> Result<AllocationSettings, ConfigError> {
    let Some(f) = fleet else {
        if raw.allocation.is_some() {
            return Err(c.error("allocation", "this body has no thrusters to allocate to"));
        }
        return Ok(AllocationSettings::default());
    };
    let settings = match &raw.allocation {
        Some(a) => a.resolve(&f.propulsion).map_err(|e| propulsion_error(e, path, "allocation"))?,
        None => AllocationSettings::default(),
    };
    if let Err(e) = f.propulsion.allocator(&settings) {
        // A layout that cannot span the controlled DOFs is a fault of the thruster tables when
        // T_a itself is rank-deficient; otherwise of the [allocation] settings.
        if let (Err(rank), Body::Composed { file, .. }) = (f.propulsion.check_full_rank(), body) {
            return Err(ConfigError::new(file, thruster_keys.join(", "), format!("{rank}; {e}")));
        }
        return Err(propulsion_error(e, path, "allocation"));
    }
    Ok(settings)
}

fn control(
    c: &Checker,
    path: &Path,
    raw: ControlFile,
    fleet: Option<&Fleet>,
    body: &Body,
    has_mission: bool,
    dt: f64,
) -> Result<Control, ConfigError> {
    let needs_thrusters = |what: &str| -> Result<&Fleet, ConfigError> {
        fleet.ok_or_else(|| {
            c.error(
                "control.mode",
                format!("{what} needs thrusters: use a composed body whose vehicles have thrusters"),
            )
        })
    };
    Ok(match raw {
        ControlFile::OpenLoop { tau: Some(_), thrusters: Some(_) } => {
            return Err(c.error("control.thrusters", "give either `tau` or `thrusters`, not both"));
        }
        ControlFile::OpenLoop { tau: Some(tau), thrusters: None } => {
            Control::OpenLoop { tau: vec_checked(c, "control.tau", tau)? }
        }
        ControlFile::OpenLoop { tau: None, thrusters: Some(t) } => {
            let f = needs_thrusters("`control.thrusters`")?;
            Control::Thrusters(t.resolve(&f.propulsion).map_err(|e| propulsion_error(e, path, "control.thrusters"))?)
        }
        ControlFile::OpenLoop { tau: None, thrusters: None } => {
            return Err(
                c.error("control.tau", "missing: give `tau = [X, Y, Z, K, M, N]` or a `[control.thrusters]` table")
            );
        }
        ControlFile::ClosedLoop(cl) => {
            needs_thrusters("`mode = \"closed_loop\"`")?;
            Control::ClosedLoop(Box::new(closed_loop(c, *cl, body, has_mission, dt)?))
        }
    })
}

fn closed_loop(
    c: &Checker,
    cl: ClosedLoopFile,
    body: &Body,
    has_mission: bool,
    dt: f64,
) -> Result<ClosedLoopConfig, ConfigError> {
    for (name, g) in [
        ("x", Some(&cl.gains.x)),
        ("y", Some(&cl.gains.y)),
        ("z", Some(&cl.gains.z)),
        ("psi", Some(&cl.gains.psi)),
        ("roll", cl.gains.roll.as_ref()),
        ("pitch", cl.gains.pitch.as_ref()),
    ] {
        if let Some(g) = g {
            g.validate().map_err(|r| c.error(&format!("control.gains.{name}"), r))?;
        }
    }
    let setpoint = match (cl.reference, cl.setpoint) {
        (ReferenceKind::Setpoint, Some(sp)) => {
            for (k, v) in sp.iter().enumerate().take(3) {
                c.position(&format!("control.setpoint[{k}]"), *v)?;
            }
            c.radians("control.setpoint[3]", sp[3])?;
            sp
        }
        (ReferenceKind::Setpoint, None) => {
            return Err(
                c.error("control.setpoint", "missing: `reference = \"setpoint\"` needs `setpoint = [x, y, z, psi]`")
            );
        }
        (ReferenceKind::Trajectory, Some(_)) => {
            return Err(c.error("control.setpoint", "only used with `reference = \"setpoint\"`"));
        }
        (ReferenceKind::Trajectory, None) => {
            if !has_mission {
                return Err(c.error("trajectory", "missing: `reference = \"trajectory\"` needs a [trajectory] table"));
            }
            [0.0; 4]
        }
    };
    let ctrl_every = match cl.rate {
        None => 1,
        Some(r) => {
            let r = c.positive("control.rate", r)?;
            let k = (1.0 / (r * dt)).round();
            if k < 1.0 || ((1.0 / r) - k * dt).abs() > 1e-9 * (1.0 / r) {
                return Err(
                    c.error("control.rate", format!("{r} Hz is not 1/dt divided by a whole number (dt = {dt} s)"))
                );
            }
            k as usize
        }
    };
    if cl.model_coupling.is_some() && matches!(body, Body::Explicit(_)) {
        return Err(c.error("control.model_coupling", "needs a composed body"));
    }
    Ok(ClosedLoopConfig {
        reference: cl.reference,
        setpoint,
        ctrl_every,
        derivative: cl.derivative,
        feedforward: cl.feedforward,
        gains: cl.gains,
        tolerance: c.fraction("control.tolerance", cl.tolerance)?,
        attitude_limit_deg: c
            .positive("control.attitude_limit_deg", cl.attitude_limit_deg)
            .and_then(|v| c.degrees("control.attitude_limit_deg", v))?,
        thrust_map: cl.thrust_map,
        model_coupling: cl.model_coupling,
        hold_tolerance_m: cl.hold_tolerance_m.map(|v| c.positive("control.hold_tolerance_m", v)).transpose()?,
        hold_tolerance_rad: cl.hold_tolerance_rad.map(|v| heading_band(c, v)).transpose()?,
        current_estimate: match cl.current_estimate {
            CurrentEstimateFile::Unset => CurrentEstimate::None,
            CurrentEstimateFile::Named(n) if n == "none" => CurrentEstimate::None,
            CurrentEstimateFile::Named(n) if n == "true" => CurrentEstimate::True,
            CurrentEstimateFile::Named(n) => {
                return Err(c.error(
                    "control.current_estimate",
                    format!(
                        "`{}`: expected \"none\", \"true\" or a vector [n, e, d] in m/s",
                        n.chars().take(40).collect::<String>()
                    ),
                ));
            }
            CurrentEstimateFile::Vector(v) => CurrentEstimate::Given(vec_checked(c, "control.current_estimate", v)?),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_overridden_scenario_reads_from_its_table_as_from_its_text() {
        // every shipped scenario under overrides of each kind (a float, an integer into a float
        // field, a new key, an array element, a string, a whole table, an unknown key, a wrong
        // type): the table read gives the text read's values, or its error, exactly
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let sets: [&[&str]; 8] = [
            &["simulation.duration=12.5"],
            &["simulation.dt=1"],
            &["environment.current.speed=0.25", "environment.current.direction_deg=30"],
            &["trajectory.waypoints[1].position=[1.5, -2.0, 3.25]"],
            &["control.mode=\"open_loop\""],
            &["body.perturbation={ added_mass = 1.1 }"],
            &["simulation.no_such_key=1"],
            &["simulation.duration=\"long\""],
        ];
        let mut read = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            for set in sets {
                let overrides = Overrides::parse(set).unwrap();
                let from_table = scenario_file(&path, &text, &overrides);
                let from_text = overrides
                    .apply(Target::Scenario, &path, &text)
                    .and_then(|t| toml::from_str::<ScenarioFile>(&t).map_err(|e| toml_error(&path, &t, &e)));
                match (&from_table, &from_text) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{} {set:?}", path.display());
                        read += 1;
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{} {set:?}", path.display()),
                    _ => panic!("{} {set:?}: {from_table:?} against {from_text:?}", path.display()),
                }
            }
        }
        assert!(read > 40, "only {read} overridden scenarios read");
    }
}
