//! Scenario files (TOML): what to simulate, for how long, with which body and which inputs.
//!
//! ```toml
//! name = "open-loop surge"          # optional
//! [simulation]
//! duration = 10.0                   # s (> 0)
//! dt = 0.01                         # s (> 0, default 0.01)
//! [body]
//! kind = "composed"                 # or "explicit" (see [`body::ExplicitBody`])
//! file = "../params/minerva.toml"   # relative to this file
//! coupling = "diagonal"             # "full" (default) or "diagonal"
//! [initial]
//! eta = [0, 0, 0, 0, 0, 0]          # m, rad (default zeros)
//! nu = [0, 0, 0, 0, 0, 0]           # m/s, rad/s (default zeros)
//! [environment]
//! current_ned = [0.0, 0.0, 0.0]     # constant irrotational current, NED, m/s (default none)
//! [control]
//! mode = "open_loop"
//! tau = [100.0, 0, 0, 0, 0, 0]      # X Y Z (N) K M N (N m), body axes about O
//! ```
//! Unknown keys are errors. Every error names the file, the key and the reason.

pub mod assembly;
pub mod body;
pub mod check;
pub mod param;
pub mod thrusters;

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::control::{DerivativeSource, Feedforward, GainsConfig};
use crate::error::ConfigError;
use crate::guidance::mission::{Mission, MissionConfig};
use crate::math::{Vector3, Vector6, Vector12};
use crate::model::composition::{ComposedBody, compose};
use crate::model::dynamics::BodyModel;
use crate::propulsion::{AllocationConfig, Propulsion, ThrusterCommandConfig};
use crate::scenario::assembly::{Assembly, parse_assembly_with};
use crate::scenario::body::BodyConfig;
use crate::scenario::check::{Checker, toml_error};
use crate::scenario::param::{Param, ParamLog};

/// Most integration steps a scenario may ask for (10 million: 28 h at dt = 0.01 s); the time series
/// of a run is held in memory.
pub const MAX_STEPS: usize = 10_000_000;

/// Name under which the built-in default scenario reports errors.
pub const BUILTIN_NAME: &str = "<built-in paper-trajectory>";

/// Built-in files: the default scenario and the parameter files it may name.
const BUILTIN_FILES: &[(&str, &str)] = &[
    ("scenarios/paper-trajectory.toml", include_str!("../../scenarios/paper-trajectory.toml")),
    ("params/minerva.toml", include_str!("../../params/minerva.toml")),
    ("params/three-minerva-box.toml", include_str!("../../params/three-minerva-box.toml")),
];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    simulation: SimulationFile,
    body: BodyConfig,
    #[serde(default)]
    initial: InitialFile,
    #[serde(default)]
    environment: EnvironmentFile,
    control: ControlFile,
    #[serde(default)]
    trajectory: Option<MissionConfig>,
    #[serde(default)]
    allocation: Option<AllocationConfig>,
    #[serde(default)]
    propulsion: Option<PropulsionFile>,
}

/// `[propulsion]`: scenario-level changes to the thrusters of the parameter file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PropulsionFile {
    /// Replace every thruster's shaft-speed limit `n_max`, rev/s (with its provenance).
    #[serde(default)]
    max_shaft_speed: Option<Param<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulationFile {
    duration: f64,
    #[serde(default = "default_dt")]
    dt: f64,
}

fn default_dt() -> f64 {
    0.01
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialFile {
    #[serde(default)]
    eta: Option<[f64; 6]>,
    #[serde(default)]
    nu: [f64; 6],
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentFile {
    #[serde(default)]
    current_ned: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
enum ControlFile {
    OpenLoop {
        #[serde(default)]
        tau: Option<[f64; 6]>,
        #[serde(default)]
        thrusters: Option<ThrusterCommandConfig>,
    },
    ClosedLoop(Box<ClosedLoopFile>),
}

/// What the closed loop tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// The `[trajectory]` mission (minimum snap).
    #[default]
    Trajectory,
    /// A fixed target `setpoint` from the start (the paper's Figure 4).
    Setpoint,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClosedLoopFile {
    #[serde(default)]
    reference: ReferenceKind,
    #[serde(default)]
    setpoint: Option<[f64; 4]>,
    #[serde(default)]
    rate: Option<f64>,
    #[serde(default)]
    derivative: DerivativeSource,
    #[serde(default)]
    feedforward: Feedforward,
    gains: GainsConfig,
    #[serde(default = "default_tolerance")]
    tolerance: f64,
    #[serde(default = "default_attitude_limit")]
    attitude_limit_deg: f64,
    #[serde(default)]
    thrust_map: ThrustMap,
    #[serde(default)]
    model_coupling: Option<crate::model::composition::Coupling>,
    #[serde(default)]
    hold_tolerance_m: Option<f64>,
    #[serde(default)]
    hold_tolerance_rad: Option<f64>,
}

/// How the controller turns a thrust demand into a shaft-speed command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustMap {
    /// The static bollard curve `n = sign(f) sqrt(|f| / (theta K_T(0) rho D^4))`, as a DP system's
    /// thrust-to-rpm map: the plant's thrust then falls off with the advance ratio, a real
    /// disturbance the feedback must handle.
    #[default]
    Bollard,
    /// The exact inverse of eq. 1.7 at the thruster's current advance speed (an ideal thruster
    /// controller that knows `V_a`).
    Advance,
}

fn default_tolerance() -> f64 {
    0.05
}

fn default_attitude_limit() -> f64 {
    10.0
}

/// The closed-loop settings of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopConfig {
    /// Trajectory or set-point tracking.
    pub reference: ReferenceKind,
    /// Set-point `[x, y, z, psi]` (m, rad) for [`ReferenceKind::Setpoint`].
    pub setpoint: [f64; 4],
    /// Controller updates per integration step: the controller runs every `ctrl_every` steps
    /// (zero-order hold in between).
    pub ctrl_every: usize,
    /// Where the derivative term comes from.
    pub derivative: DerivativeSource,
    /// Feedforward switches.
    pub feedforward: Feedforward,
    /// PID gains.
    pub gains: GainsConfig,
    /// Tracking tolerance as a fraction of each axis's travel (0.05 = the paper's +-5%).
    pub tolerance: f64,
    /// Largest |roll| and |pitch| accepted as "attitude stable", deg.
    pub attitude_limit_deg: f64,
    /// Thrust-to-shaft-speed map of the thruster controllers.
    pub thrust_map: ThrustMap,
    /// Couplings of the controller's nominal model (feedforward), composed from the same parts
    /// as the plant; `None`: the plant's own model.
    pub model_coupling: Option<crate::model::composition::Coupling>,
    /// Hold band of the translational axes that do not move, m (default: the smallest band of
    /// the moving ones).
    pub hold_tolerance_m: Option<f64>,
    /// Hold band of the heading when it does not move, rad (default 5 deg).
    pub hold_tolerance_rad: Option<f64>,
}

/// How the body is driven.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// A constant generalized force `tau` (body axes, about `O`).
    OpenLoop {
        /// `[X, Y, Z, K, M, N]`, N and N m.
        tau: Vector6,
    },
    /// Constant per-thruster commands (force, shaft speed or voltage), through the thruster model.
    Thrusters(ThrusterCommandConfig),
    /// The centralized tracking controller.
    ClosedLoop(Box<ClosedLoopConfig>),
}

/// The body a scenario simulates, with its provenance.
#[derive(Debug, Clone)]
pub enum Body {
    /// Given coefficient by coefficient.
    Explicit(Box<BodyModel>),
    /// Composed from parts; keeps the assembly (vehicles, thrusters, connections).
    Composed {
        /// The composed model.
        body: Box<ComposedBody>,
        /// What it was built from.
        assembly: Box<Assembly>,
        /// The parameter file.
        file: PathBuf,
    },
}

impl Body {
    /// The model the simulation integrates.
    pub fn model(&self) -> &BodyModel {
        match self {
            Body::Explicit(m) => m.as_ref(),
            Body::Composed { body, .. } => &body.model,
        }
    }
}

/// A checked, ready-to-run scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Display name.
    pub name: String,
    /// Free description.
    pub description: Option<String>,
    /// Where it was read from (or [`BUILTIN_NAME`]).
    pub source: PathBuf,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// The body.
    pub body: Body,
    /// Initial state `[eta; nu]`.
    pub initial: Vector12,
    /// Constant current, NED, m/s.
    pub current_ned: Vector3,
    /// Inputs.
    pub control: Control,
    /// Provenance of every parameter read.
    pub params: ParamLog,
    /// Thrusters and `T_a` (composed bodies with thrusters).
    pub propulsion: Option<Propulsion>,
    /// `[allocation]` (defaults: the paper's pseudo-inverse).
    pub allocation: AllocationConfig,
    /// The `[trajectory]` mission, if any.
    pub mission: Option<Mission>,
    /// The scenario file's text (for the report).
    pub text: String,
}

impl Scenario {
    /// Number of integration steps, `round(duration / dt)`.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }
}

/// Where files come from: the disk, or the built-in set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    Disk,
    Builtin,
}

fn read(origin: Origin, path: &Path, referenced_from: Option<(&Path, &str)>) -> Result<String, ConfigError> {
    match origin {
        Origin::Disk => std::fs::read_to_string(path).map_err(|e| match referenced_from {
            Some((file, key)) => ConfigError::new(file, key, format!("cannot read `{}`: {e}", path.display())),
            None => ConfigError::new(path, "", format!("cannot read the file: {e}")),
        }),
        Origin::Builtin => {
            let wanted = normalize(path);
            BUILTIN_FILES
                .iter()
                .find(|(name, _)| Path::new(name) == wanted)
                .map(|(_, text)| text.to_string())
                .ok_or_else(|| ConfigError::new(BUILTIN_NAME, "", format!("no built-in file `{}`", path.display())))
        }
    }
}

/// Lexically normalise `a/b/../c` to `a/c` (built-in lookups only).
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// Load and check a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ConfigError> {
    let text = read(Origin::Disk, path, None)?;
    parse(path, &text, Origin::Disk)
}

/// The built-in default scenario (the paper's trajectory mission).
pub fn builtin_default() -> Result<Scenario, ConfigError> {
    let path = Path::new(BUILTIN_FILES[0].0);
    let text = read(Origin::Builtin, path, None)?;
    parse(path, &text, Origin::Builtin).map_err(|mut e| {
        if e.file == path {
            e.file = PathBuf::from(BUILTIN_NAME);
        }
        e
    })
}

/// Load `path`, or the built-in default when `None`.
pub fn load_or_default(path: Option<&Path>) -> Result<Scenario, ConfigError> {
    match path {
        Some(p) => load(p),
        None => builtin_default(),
    }
}

fn vec_checked<const N: usize>(c: &Checker, key: &str, v: [f64; N]) -> Result<nalgebra::SVector<f64, N>, ConfigError> {
    c.all_finite(key, &v)?;
    Ok(nalgebra::SVector::<f64, N>::from(v))
}

fn parse(path: &Path, text: &str, origin: Origin) -> Result<Scenario, ConfigError> {
    let raw: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(path, text, &e))?;
    let c = Checker::new(path);
    let duration = c.positive("simulation.duration", raw.simulation.duration)?;
    let dt = c.positive("simulation.dt", raw.simulation.dt)?;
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
    let mission = match &raw.trajectory {
        Some(m) => Some(m.build().map_err(|e| c.error("trajectory", e.to_string()))?),
        None => None,
    };
    if let Some(m) = &mission {
        // the controller samples the mission every dt: a shorter piece would go unseen
        let times = m.trajectory().times();
        if let Some(i) = (1..times.len()).find(|&i| times[i] - times[i - 1] < dt * (1.0 - 1e-9)) {
            return Err(c.error(
                "trajectory.waypoints",
                format!("the interval from {} s to {} s is shorter than the step dt = {dt} s", times[i - 1], times[i]),
            ));
        }
    }
    let eta0 = match (raw.initial.eta, &raw.trajectory) {
        (Some(e), _) => e,
        (None, Some(m)) => [m.start[0], m.start[1], m.start[2], 0.0, 0.0, m.start[3]],
        (None, None) => [0.0; 6],
    };
    let eta = vec_checked(&c, "initial.eta", eta0)?;
    let nu = vec_checked(&c, "initial.nu", raw.initial.nu)?;
    if crate::model::kinematics::euler_singular(eta[4]) {
        return Err(c.error("initial.eta[4]", "pitch at +-90 deg: zyx Euler angles are singular there"));
    }
    let mut initial = Vector12::zeros();
    initial.fixed_rows_mut::<6>(0).copy_from(&eta);
    initial.fixed_rows_mut::<6>(6).copy_from(&nu);
    let current_ned = vec_checked(&c, "environment.current_ned", raw.environment.current_ned)?;
    let mut params = ParamLog::default();
    let (body, propulsion) = match &raw.body {
        BodyConfig::Explicit(e) => (Body::Explicit(Box::new(e.build(&c, &mut params)?)), None),
        BodyConfig::Composed(cfg) => {
            let file = normalize(&path.parent().unwrap_or(Path::new("")).join(&cfg.file));
            let ptext = read(origin, &file, Some((path, "body.file")))?;
            let reader = |p: &Path| read(origin, p, Some((file.as_path(), "models_from")));
            let mut assembly = parse_assembly_with(&file, &ptext, &reader)?;
            params.records.extend(assembly.log.records.iter().cloned());
            if let Some(n) = raw.propulsion.as_ref().and_then(|p| p.max_shaft_speed.as_ref()) {
                let v =
                    c.positive("propulsion.max_shaft_speed", params.take("propulsion.max_shaft_speed (override)", n))?;
                for veh in &mut assembly.vehicles {
                    for t in &mut veh.thrusters {
                        t.max_shaft_speed = n.clone();
                        t.max_shaft_speed.value = v;
                    }
                }
            }
            let composed = compose(assembly.parts.clone(), cfg.coupling)
                .map_err(|e| ConfigError::new(&file, "", format!("the composed body is refused: {e}")))?;
            let propulsion = if assembly.vehicles.iter().any(|v| !v.thrusters.is_empty()) {
                Some(Propulsion::from_assembly(&assembly, assembly.environment.rho).map_err(|e| {
                    let key = e.key();
                    ConfigError::new(&file, key, e.to_string())
                })?)
            } else {
                None
            };
            (Body::Composed { body: Box::new(composed), assembly: Box::new(assembly), file }, propulsion)
        }
    };
    let allocation = raw.allocation.clone().unwrap_or_default();
    let needs_thrusters = |what: &str| -> Result<&Propulsion, ConfigError> {
        propulsion.as_ref().ok_or_else(|| {
            c.error(
                "control.mode",
                format!("{what} needs thrusters: use a composed body whose vehicles have thrusters"),
            )
        })
    };
    if let Some(p) = &propulsion {
        if let Err(e) = p.allocator(&allocation) {
            // A layout that cannot span the controlled DOFs is a fault of the thruster tables
            // when T_a itself is rank-deficient; otherwise of the [allocation] settings.
            if let (Err(rank), Body::Composed { file, assembly, .. }) = (p.check_full_rank(), &body) {
                let mut keys: Vec<String> =
                    assembly.vehicles.iter().map(|v| format!("vehicle_models.{}.thrusters", v.model)).collect();
                keys.dedup();
                return Err(ConfigError::new(file, keys.join(", "), format!("{rank}; {e}")));
            }
            return Err(e.into_config_error(path, "allocation"));
        }
    } else if raw.allocation.is_some() {
        return Err(c.error("allocation", "this body has no thrusters to allocate to"));
    }
    let control = match raw.control {
        ControlFile::OpenLoop { tau: Some(_), thrusters: Some(_) } => {
            return Err(c.error("control.thrusters", "give either `tau` or `thrusters`, not both"));
        }
        ControlFile::OpenLoop { tau: Some(tau), thrusters: None } => {
            Control::OpenLoop { tau: vec_checked(&c, "control.tau", tau)? }
        }
        ControlFile::OpenLoop { tau: None, thrusters: Some(t) } => {
            needs_thrusters("`control.thrusters`")?
                .commands(&t)
                .map_err(|e| e.into_config_error(path, "control.thrusters"))?;
            Control::Thrusters(t)
        }
        ControlFile::OpenLoop { tau: None, thrusters: None } => {
            return Err(
                c.error("control.tau", "missing: give `tau = [X, Y, Z, K, M, N]` or a `[control.thrusters]` table")
            );
        }
        ControlFile::ClosedLoop(cl) => {
            needs_thrusters("`mode = \"closed_loop\"`")?;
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
                    c.all_finite("control.setpoint", &sp)?;
                    sp
                }
                (ReferenceKind::Setpoint, None) => {
                    return Err(c.error(
                        "control.setpoint",
                        "missing: `reference = \"setpoint\"` needs `setpoint = [x, y, z, psi]`",
                    ));
                }
                (ReferenceKind::Trajectory, Some(_)) => {
                    return Err(c.error("control.setpoint", "only used with `reference = \"setpoint\"`"));
                }
                (ReferenceKind::Trajectory, None) => {
                    if mission.is_none() {
                        return Err(
                            c.error("trajectory", "missing: `reference = \"trajectory\"` needs a [trajectory] table")
                        );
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
                        return Err(c.error(
                            "control.rate",
                            format!("{r} Hz is not 1/dt divided by a whole number (dt = {dt} s)"),
                        ));
                    }
                    k as usize
                }
            };
            let tolerance = c.positive("control.tolerance", cl.tolerance)?;
            let attitude_limit_deg = c.positive("control.attitude_limit_deg", cl.attitude_limit_deg)?;
            Control::ClosedLoop(Box::new(ClosedLoopConfig {
                reference: cl.reference,
                setpoint,
                ctrl_every,
                derivative: cl.derivative,
                feedforward: cl.feedforward,
                gains: cl.gains,
                tolerance,
                attitude_limit_deg,
                thrust_map: cl.thrust_map,
                model_coupling: match (cl.model_coupling, &body) {
                    (Some(_), Body::Explicit(_)) => {
                        return Err(c.error("control.model_coupling", "needs a composed body"));
                    }
                    (m, _) => m,
                },
                hold_tolerance_m: cl.hold_tolerance_m.map(|v| c.positive("control.hold_tolerance_m", v)).transpose()?,
                hold_tolerance_rad: cl
                    .hold_tolerance_rad
                    .map(|v| c.positive("control.hold_tolerance_rad", v))
                    .transpose()?,
            }))
        }
    };
    let name = raw.name.unwrap_or_else(|| {
        path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into())
    });
    Ok(Scenario {
        name,
        description: raw.description,
        source: path.to_path_buf(),
        duration,
        dt,
        body,
        initial,
        current_ned,
        control,
        params,
        propulsion,
        allocation,
        mission,
        text: text.to_string(),
    })
}
