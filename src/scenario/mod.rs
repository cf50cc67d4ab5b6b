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
//! water_depth = 100.0               # m, seabed (default 100)
//! [environment.current]             # or [[environment.current]] tables that add up
//! kind = "gauss_markov"             # "constant" | "gauss_markov" | "profile"
//! speed = 0.3                       # m/s, mean
//! direction_deg = 45.0              # toward which it flows, from north
//! sigma = 0.01                      # m/s per sqrt(s)
//! mu = 0.05                         # 1/s
//! [environment.waves]
//! spectrum = "jonswap"              # "jonswap" | "pierson_moskowitz" | "regular"
//! hs = 1.9                          # m
//! tp = 8.8                          # s
//! [control]
//! mode = "open_loop"
//! tau = [100.0, 0, 0, 0, 0, 0]      # X Y Z (N) K M N (N m), body axes about O
//! [navigation]                      # optional; [default] at the end of each line
//! mode = "truth"                    # "truth": the controller sees the true state | "ekf": the EKF's
//!                                   # estimate (needs mode = "closed_loop" and sensors on every vehicle) [truth]
//! seed = 0                          # seed of every sensor's random stream, integer >= 0 [0]
//! q_lin = 1e-3                      # EKF process noise, surge/sway/heave accelerations, m^2/s^3 (>= 0) [1e-3]
//! q_ang = 1e-4                      # EKF process noise, roll/pitch/yaw accelerations, rad^2/s^3 (>= 0) [1e-4]
//! window_s = 3.0                    # history for late measurements, s (> 0; ekf: >= one control period) [3.0]
//! initial_std = [0.5, 0.5, 0.5, 0.02, 0.02, 0.02, 0.05, 0.05, 0.05, 0.01, 0.01, 0.01]
//!                                   # 1-sigma of the initial estimate, [x y z phi theta psi u v w p q r]:
//!                                   # m, rad, m/s, rad/s (> 0); P0 = diag(initial_std^2) [these]
//! initial_error = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
//!                                   # x_hat(0) - x(0), same units (finite) [zeros]
//! gate = false                      # innovation gate: false (none) | true (chi-square 99.9 %: NIS 10.828 for
//!                                   # 1 component, 16.266 for 3) | { nis_1dof = 9.0, nis_3dof = 12.0 } [false]
//! [communication]                   # optional; the keys after `master` replace the preset's values
//! link = "ideal"                    # "ideal" | "tether" | "acoustic" (comms::LinkSpec presets) [ideal]
//! master = "V1"                     # name of the vehicle running the controller and the filter [first vehicle]
//! latency = 1.0                     # fixed delay, s (finite, >= 0) [preset: 0 | 0.010 | 1.00667]
//! jitter = 0.2                      # mean (= std) of the exponential extra delay, s (>= 0) [0 | 0.001 | 0.2]
//! loss = 0.15                       # probability a message is lost, in [0, 1) [0 | 0 | 0.15]
//! rate = 0.5                        # most messages per second, Hz (> 0; inf: no limit) [inf | 1000 | 0.5]
//! timeout = 10.0                    # silence until the link counts as lost, s (> 1/rate; inf: never) [inf | 0.1 | 10]
//! seed = 0                          # seed of the link's losses and jitter, integer >= 0 [0]
//! ```
//! Unknown keys are errors. Every error names the file, the key and the reason. `inf` is TOML's
//! own infinity (`rate = inf`, `--set communication.rate=inf`). A link other than ideal with a
//! single vehicle is accepted with a warning (nothing crosses it). Each vehicle's sensors are
//! its model's `[[vehicle_models.<model>.sensors]]` tables in the parameter file (see
//! [`navigation`]; `params/minerva.toml` carries the datasheet suite).

pub mod assembly;
mod assembly_memo;
pub mod body;
pub mod build;
pub mod check;
pub mod environment;
pub mod file;
mod held_files;
pub mod navigation;
pub mod overrides;
pub mod param;
pub mod propulsion_file;
pub mod thrusters;

use std::path::{Path, PathBuf};

use crate::base::error::{ConfigError, MAX_CONFIG_BYTES, read_input};
use crate::base::math::{Vector3, Vector6, Vector12};
use crate::control::{DerivativeSource, Feedforward, Gains};
use crate::fleet::Fleet;
use crate::guidance::mission::Mission;
use crate::model::composition::{ComposedBody, Coupling};
use crate::model::dynamics::BodyModel;
use crate::propulsion::{AllocationSettings, Propulsion, ThrustMap, ThrusterCommand};
use crate::scenario::param::ParamLog;

pub use file::ReferenceKind;
pub use held_files::HeldFiles;
pub use overrides::Overrides;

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

/// The closed-loop settings of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopConfig {
    /// Trajectory or set-point tracking.
    pub reference: ReferenceKind,
    /// Set-point `[x, y, z, psi]` (m, rad) for [`ReferenceKind::Setpoint`].
    pub setpoint: [f64; 4],
    /// The controller runs once every `ctrl_every` integration steps and holds its output in
    /// between (zero-order hold): `ctrl_every = 1 / (rate dt)`.
    pub ctrl_every: usize,
    /// Where the derivative term comes from.
    pub derivative: DerivativeSource,
    /// Feedforward switches.
    pub feedforward: Feedforward,
    /// PID gains per channel (N/m, N/(m s), N s/m; N m/rad ... for angles).
    pub gains: Gains,
    /// Tracking tolerance as a fraction of each axis's travel (0.05 = the paper's +-5%).
    pub tolerance: f64,
    /// Largest |roll| and |pitch| accepted as "attitude stable", deg.
    pub attitude_limit_deg: f64,
    /// Thrust-to-shaft-speed map of the thruster controllers.
    pub thrust_map: ThrustMap,
    /// Couplings of the controller's nominal model (feedforward), composed from the same parts
    /// as the plant; `None`: the plant's own model.
    pub model_coupling: Option<Coupling>,
    /// Hold band of the translational axes that do not move, m (default: the smallest band of
    /// the moving ones).
    pub hold_tolerance_m: Option<f64>,
    /// Hold band of the heading when it does not move, rad (default 5 deg).
    pub hold_tolerance_rad: Option<f64>,
    /// What the controller's model feedforward assumes about the current.
    pub current_estimate: CurrentEstimate,
}

/// The current the controller's model feedforward assumes (the plant always feels the real one).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum CurrentEstimate {
    /// No current known (default): the feedforward takes the water at rest; the integrators
    /// must find the current's drag.
    #[default]
    None,
    /// The true current of the scenario (an ideal current sensor).
    True,
    /// A given estimate, NED, m/s.
    Given(Vector3),
}

impl CurrentEstimate {
    /// The current the controller assumes, given the true one.
    pub fn value(&self, truth: &Vector3) -> Vector3 {
        match self {
            CurrentEstimate::None => Vector3::zeros(),
            CurrentEstimate::True => *truth,
            CurrentEstimate::Given(v) => *v,
        }
    }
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
    Thrusters(ThrusterCommand),
    /// The centralized tracking controller.
    ClosedLoop(Box<ClosedLoopConfig>),
}

/// The body a scenario simulates.
#[derive(Debug, Clone)]
pub enum Body {
    /// Given coefficient by coefficient.
    Explicit(Box<BodyModel>),
    /// Composed from parts.
    Composed {
        /// The composed model and its parts.
        body: Box<ComposedBody>,
        /// The parameter file it was read from.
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

/// A checked, ready-to-run scenario: domain values only (the file's raw tables are gone).
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Display name.
    pub name: String,
    /// Free description.
    pub description: Option<String>,
    /// Where it was read from (or [`BUILTIN_NAME`]).
    pub source: PathBuf,
    /// The scenario file's text as read (shown in the report; [`Self::overrides`] were applied
    /// on top of it).
    pub text: String,
    /// The parameter file's text as read (composed bodies; `--set params.` overrides were applied
    /// on top of it), for its hash in the run's provenance.
    pub parameter_text: Option<String>,
    /// The command-line overrides applied (`KEY=VALUE`, in order; empty without `--set`).
    pub overrides: Vec<String>,
    /// Values accepted but implausible (a radian key above 2 pi: "did you mean degrees?"), each
    /// with its file and key; printed as `warning:` lines by every command.
    pub warnings: Vec<ConfigError>,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// The body.
    pub body: Body,
    /// Vehicles, thrusters and connections (composed bodies with thrusters).
    pub fleet: Option<Fleet>,
    /// Initial state `[eta; nu]`.
    pub initial: Vector12,
    /// The water: currents, waves and the seabed depth (`[environment]`).
    pub environment: crate::environment::Environment,
    /// Whether the plant has a free surface at `z = 0` (`[environment] free_surface`, default
    /// true); a body without geometry (explicit) is always deeply submerged.
    pub free_surface: bool,
    /// How the body is driven: a constant force, thruster commands or the closed loop.
    pub control: Control,
    /// `[navigation]`: truth or EKF, the sensor seed, each vehicle's sensors, the filter tuning.
    pub navigation: crate::navigation::NavigationSettings,
    /// `[communication]`: the master vehicle and the link to the others.
    pub communication: crate::comms::CommunicationSettings,
    /// Allocation settings (default: the paper's pseudo-inverse).
    pub allocation: AllocationSettings,
    /// The `[trajectory]` mission, if any.
    pub mission: Option<Mission>,
    /// Provenance of every parameter read.
    pub params: ParamLog,
    /// Parameter-file keys of the vehicle models' thruster tables (`vehicle_models.<m>.thrusters`),
    /// named by errors about the thruster layout.
    pub thruster_keys: Vec<String>,
    /// The plant's parts when they differ from the body's (a campaign run's dispersed
    /// hydrodynamic coefficients, payload mass or CG): the plant is composed from them, the
    /// controller keeps [`Self::body`]. `None` (every file): the plant is the body.
    pub plant_parts: Option<Vec<crate::model::part::Part>>,
}

impl Scenario {
    /// Number of integration steps, `round(duration / dt)`.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The fleet, if the body has thrusters.
    pub fn fleet(&self) -> Option<&Fleet> {
        self.fleet.as_ref()
    }

    /// The thrusters, if any.
    pub fn propulsion(&self) -> Option<&Propulsion> {
        self.fleet.as_ref().map(|f| &f.propulsion)
    }

    /// The closed-loop settings, if the scenario is closed-loop.
    pub fn closed_loop(&self) -> Option<&ClosedLoopConfig> {
        match &self.control {
            Control::ClosedLoop(c) => Some(c),
            _ => None,
        }
    }

    /// The file a thruster or body error should name: the parameter file of a composed body, else
    /// the scenario.
    pub fn body_file(&self) -> &Path {
        match &self.body {
            Body::Composed { file, .. } => file,
            Body::Explicit(_) => &self.source,
        }
    }
}

/// Where files come from: the disk, the built-in set, texts in memory or files held once read.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Origin<'a> {
    Disk,
    Builtin,
    /// Texts held in memory by path (a generated scenario and its parameter file).
    Memory(&'a [(PathBuf, String)]),
    /// Each file read from disk at its first ask and held for the later ones (a campaign's).
    Held(&'a HeldFiles),
}

pub(crate) fn read(
    origin: Origin<'_>,
    path: &Path,
    referenced_from: Option<(&Path, &str)>,
) -> Result<String, ConfigError> {
    match origin {
        Origin::Disk | Origin::Held(_) => {
            let text = match origin {
                Origin::Held(held) => held.text(path),
                _ => read_input(path, MAX_CONFIG_BYTES),
            };
            text.map_err(|e| match referenced_from {
                Some((file, key)) => ConfigError::new(file, key, format!("cannot read `{}`: {e}", path.display())),
                None => ConfigError::new(path, "", format!("cannot read the file: {e}")),
            })
        }
        Origin::Builtin => {
            let wanted = normalize(path);
            BUILTIN_FILES
                .iter()
                .find(|(name, _)| Path::new(name) == wanted)
                .map(|(_, text)| text.to_string())
                .ok_or_else(|| ConfigError::new(BUILTIN_NAME, "", format!("no built-in file `{}`", path.display())))
        }
        Origin::Memory(files) => files.iter().find(|(p, _)| p == path).map(|(_, t)| t.clone()).ok_or_else(|| {
            let (file, key) = referenced_from.unwrap_or((path, ""));
            ConfigError::new(file, key, format!("no file `{}` among the generated ones", path.display()))
        }),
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
    load_with(path, &Overrides::default())
}

/// Load and check a scenario file with command-line overrides applied (see [`overrides`]).
pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Scenario, ConfigError> {
    let text = read(Origin::Disk, path, None)?;
    build::build(path, &text, Origin::Disk, overrides)
}

/// [`load_with`] reading each file through `held`: the text its first ask read (see
/// [`HeldFiles`]; a campaign's runs).
pub fn load_held(path: &Path, overrides: &Overrides, held: &HeldFiles) -> Result<Scenario, ConfigError> {
    let text = read(Origin::Held(held), path, None)?;
    build::build(path, &text, Origin::Held(held), overrides)
}

/// Check a scenario held in memory: `text` as if read from `path`, every file it names (its
/// parameter file) looked up by path in `files` (never on disk). Used by the fleet design, which
/// generates both files.
pub fn load_from_texts(path: &Path, text: &str, files: &[(PathBuf, String)]) -> Result<Scenario, ConfigError> {
    build::build(path, text, Origin::Memory(files), &Overrides::default())
}

/// The built-in parameter file `params/<name>` (e.g. `minerva.toml`), if there is one.
pub fn builtin_params(name: &str) -> Option<&'static str> {
    let wanted = Path::new("params").join(name);
    BUILTIN_FILES.iter().find(|(p, _)| Path::new(p) == wanted).map(|(_, t)| *t)
}

/// The built-in default scenario (the paper's trajectory mission).
pub fn builtin_default() -> Result<Scenario, ConfigError> {
    builtin_default_with(&Overrides::default())
}

/// The built-in default scenario with overrides applied.
pub fn builtin_default_with(overrides: &Overrides) -> Result<Scenario, ConfigError> {
    let path = Path::new(BUILTIN_FILES[0].0);
    let text = read(Origin::Builtin, path, None)?;
    build::build(path, &text, Origin::Builtin, overrides).map_err(|mut e| {
        if e.file == path {
            e.file = PathBuf::from(BUILTIN_NAME);
        }
        e
    })
}

/// Load `path`, or the built-in default when `None`.
pub fn load_or_default(path: Option<&Path>) -> Result<Scenario, ConfigError> {
    load_or_default_with(path, &Overrides::default())
}

/// Load `path`, or the built-in default when `None`, with overrides applied.
pub fn load_or_default_with(path: Option<&Path>, overrides: &Overrides) -> Result<Scenario, ConfigError> {
    match path {
        Some(p) => load_with(p, overrides),
        None => builtin_default_with(overrides),
    }
}
