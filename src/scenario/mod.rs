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

use crate::error::ConfigError;
use crate::math::{Vector3, Vector6, Vector12};
use crate::model::composition::{ComposedBody, compose};
use crate::model::dynamics::BodyModel;
use crate::scenario::assembly::{Assembly, parse_assembly_with};
use crate::scenario::body::BodyConfig;
use crate::scenario::check::{Checker, toml_error};
use crate::scenario::param::ParamLog;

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
    eta: [f64; 6],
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
    OpenLoop { tau: [f64; 6] },
}

/// How the body is driven.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// A constant generalized force `tau` (body axes, about `O`).
    OpenLoop {
        /// `[X, Y, Z, K, M, N]`, N and N m.
        tau: Vector6,
    },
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
    let eta = vec_checked(&c, "initial.eta", raw.initial.eta)?;
    let nu = vec_checked(&c, "initial.nu", raw.initial.nu)?;
    if crate::model::kinematics::euler_singular(eta[4]) {
        return Err(c.error("initial.eta[4]", "pitch at +-90 deg: zyx Euler angles are singular there"));
    }
    let mut initial = Vector12::zeros();
    initial.fixed_rows_mut::<6>(0).copy_from(&eta);
    initial.fixed_rows_mut::<6>(6).copy_from(&nu);
    let current_ned = vec_checked(&c, "environment.current_ned", raw.environment.current_ned)?;
    let mut params = ParamLog::default();
    let body = match &raw.body {
        BodyConfig::Explicit(e) => Body::Explicit(Box::new(e.build(&c, &mut params)?)),
        BodyConfig::Composed(cfg) => {
            let file = path.parent().unwrap_or(Path::new("")).join(&cfg.file);
            let ptext = read(origin, &file, Some((path, "body.file")))?;
            let reader = |p: &Path| read(origin, p, Some((file.as_path(), "models_from")));
            let assembly = parse_assembly_with(&file, &ptext, &reader)?;
            params.records.extend(assembly.log.records.iter().cloned());
            let composed = compose(assembly.parts.clone(), cfg.coupling)
                .map_err(|e| ConfigError::new(&file, "", format!("the composed body is refused: {e}")))?;
            Body::Composed { body: Box::new(composed), assembly: Box::new(assembly), file }
        }
    };
    let control = match raw.control {
        ControlFile::OpenLoop { tau } => Control::OpenLoop { tau: vec_checked(&c, "control.tau", tau)? },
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
    })
}
