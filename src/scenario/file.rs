//! The scenario file's serde types (what a scenario TOML may contain), nothing else: every
//! check and every conversion into domain values is in [`crate::scenario::build`].

use serde::Deserialize;

use crate::control::{DerivativeSource, Feedforward, Gains};
use crate::guidance::mission::MissionConfig;
use crate::model::composition::Coupling;
use crate::propulsion::ThrustMap;
use crate::scenario::body::BodyConfig;
use crate::scenario::param::Param;
use crate::scenario::propulsion_file::{AllocationConfig, ThrusterCommandConfig};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    #[serde(default)]
    pub(crate) name: Option<String>,
    #[serde(default)]
    pub(crate) description: Option<String>,
    pub(crate) simulation: SimulationFile,
    pub(crate) body: BodyConfig,
    #[serde(default)]
    pub(crate) initial: InitialFile,
    #[serde(default)]
    pub(crate) environment: EnvironmentFile,
    pub(crate) control: ControlFile,
    #[serde(default)]
    pub(crate) trajectory: Option<MissionConfig>,
    #[serde(default)]
    pub(crate) allocation: Option<AllocationConfig>,
    #[serde(default)]
    pub(crate) propulsion: Option<PropulsionFile>,
    #[serde(default)]
    pub(crate) navigation: NavigationFile,
    #[serde(default)]
    pub(crate) communication: CommunicationFile,
}

/// `[navigation]`: where the controller's state comes from and the EKF's tuning (checked and
/// converted in [`crate::scenario::navigation`]; the keys are documented in [`crate::scenario`]).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NavigationFile {
    #[serde(default)]
    pub(crate) mode: NavigationModeFile,
    #[serde(default)]
    pub(crate) seed: u64,
    #[serde(default)]
    pub(crate) q_lin: Option<f64>,
    #[serde(default)]
    pub(crate) q_ang: Option<f64>,
    #[serde(default)]
    pub(crate) window_s: Option<f64>,
    #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
    pub(crate) initial_std: Option<[f64; 12]>,
    #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
    pub(crate) initial_error: Option<[f64; 12]>,
    #[serde(default)]
    pub(crate) gate: GateFile,
}

/// `navigation.mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum NavigationModeFile {
    #[default]
    Truth,
    Ekf,
}

/// `navigation.gate = false | true | { nis_1dof = .., nis_3dof = .. }`. Deserialized by looking
/// at what is written (not `untagged`), so that an error inside the table is reported as itself.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) enum GateFile {
    /// `false` (the default): every measurement is applied.
    #[default]
    Off,
    /// `true`: the chi-square 99.9 % gate.
    Chi2,
    /// Given thresholds.
    Given(GateTable),
}

/// `navigation.gate = { nis_1dof, nis_3dof }`: NIS thresholds of 1- and 3-component observations.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GateTable {
    pub(crate) nis_1dof: f64,
    pub(crate) nis_3dof: f64,
}

impl<'de> Deserialize<'de> for GateFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = GateFile;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("false, true (the chi-square 99.9 % gate) or a table { nis_1dof, nis_3dof }")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
                Ok(if v { GateFile::Chi2 } else { GateFile::Off })
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                GateTable::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(GateFile::Given)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[communication]`: the master vehicle and the link to the others (checked and converted in
/// [`crate::scenario::navigation`]).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CommunicationFile {
    #[serde(default)]
    pub(crate) link: LinkFile,
    #[serde(default)]
    pub(crate) master: Option<String>,
    #[serde(default)]
    pub(crate) latency: Option<f64>,
    #[serde(default)]
    pub(crate) jitter: Option<f64>,
    #[serde(default)]
    pub(crate) loss: Option<f64>,
    #[serde(default)]
    pub(crate) rate: Option<f64>,
    #[serde(default)]
    pub(crate) timeout: Option<f64>,
    #[serde(default)]
    pub(crate) seed: Option<u64>,
}

/// `communication.link`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum LinkFile {
    #[default]
    Ideal,
    Tether,
    Acoustic,
}

/// `[propulsion]`: scenario-level changes to the thrusters of the parameter file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PropulsionFile {
    /// Replace every thruster's shaft-speed limit `n_max`, rev/s (with its provenance).
    #[serde(default)]
    pub(crate) max_shaft_speed: Option<Param<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimulationFile {
    pub(crate) duration: f64,
    #[serde(default = "default_dt")]
    pub(crate) dt: f64,
}

pub(crate) fn default_dt() -> f64 {
    0.01
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialFile {
    #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
    pub(crate) eta: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "crate::base::exact::array")]
    pub(crate) nu: [f64; 6],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EnvironmentFile {
    #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
    pub(crate) current_ned: Option<[f64; 3]>,
    #[serde(default = "default_free_surface")]
    pub(crate) free_surface: bool,
    #[serde(default)]
    pub(crate) water_depth: Option<f64>,
    /// One current (`[environment.current]`) or several summed (`[[environment.current]]`).
    #[serde(default)]
    pub(crate) current: Option<OneOrMany<CurrentFile>>,
    #[serde(default)]
    pub(crate) waves: Option<WavesFile>,
}

/// A table or an array of tables. Deserialized by looking at which it is (not `untagged`), so
/// that an error inside the table (a missing key, an unknown `kind`) is reported as itself.
#[derive(Debug)]
pub(crate) enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table or an array of tables")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(OneOrMany::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<T>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq)).map(OneOrMany::Many)
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

impl<T> OneOrMany<T> {
    /// Whether the file wrote an array of tables (keys are then indexed `current[i]`).
    pub(crate) fn is_many(&self) -> bool {
        matches!(self, OneOrMany::Many(_))
    }
}

/// `[environment.current]`: `kind = "constant" | "gauss_markov" | "profile"`.
#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum CurrentFile {
    Constant {
        #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
        velocity_ned: Option<[f64; 3]>,
        #[serde(default)]
        speed: Option<f64>,
        #[serde(default)]
        direction_deg: Option<f64>,
    },
    GaussMarkov {
        speed: f64,
        direction_deg: f64,
        sigma: f64,
        mu: f64,
        #[serde(default)]
        direction_sigma_deg: Option<f64>,
        #[serde(default)]
        direction_mu: Option<f64>,
        #[serde(default)]
        speed_min: Option<f64>,
        #[serde(default)]
        speed_max: Option<f64>,
        #[serde(default)]
        seed: Option<u64>,
    },
    Profile {
        #[serde(default)]
        speed: Option<f64>,
        #[serde(default)]
        direction_deg: Option<f64>,
        #[serde(default)]
        exponent: Option<f64>,
        #[serde(default)]
        depths: Option<Vec<f64>>,
        #[serde(default)]
        velocities_ned: Option<Vec<[f64; 3]>>,
    },
}

/// `[environment.waves]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WavesFile {
    pub(crate) spectrum: SpectrumKind,
    pub(crate) hs: f64,
    pub(crate) tp: f64,
    #[serde(default)]
    pub(crate) gamma: Option<f64>,
    #[serde(default)]
    pub(crate) direction_deg: f64,
    #[serde(default)]
    pub(crate) spreading: f64,
    #[serde(default)]
    pub(crate) components: Option<usize>,
    #[serde(default)]
    pub(crate) seed: Option<u64>,
    #[serde(default)]
    pub(crate) water_depth: Option<f64>,
}

/// `environment.waves.spectrum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SpectrumKind {
    Jonswap,
    PiersonMoskowitz,
    Regular,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum ControlFile {
    OpenLoop {
        #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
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
pub(crate) struct ClosedLoopFile {
    #[serde(default)]
    pub(crate) reference: ReferenceKind,
    #[serde(default, deserialize_with = "crate::base::exact::array_opt")]
    pub(crate) setpoint: Option<[f64; 4]>,
    #[serde(default)]
    pub(crate) rate: Option<f64>,
    #[serde(default)]
    pub(crate) derivative: DerivativeSource,
    #[serde(default)]
    pub(crate) feedforward: Feedforward,
    pub(crate) gains: Gains,
    #[serde(default = "default_tolerance")]
    pub(crate) tolerance: f64,
    #[serde(default = "default_attitude_limit")]
    pub(crate) attitude_limit_deg: f64,
    #[serde(default)]
    pub(crate) thrust_map: ThrustMap,
    #[serde(default)]
    pub(crate) model_coupling: Option<Coupling>,
    #[serde(default)]
    pub(crate) hold_tolerance_m: Option<f64>,
    #[serde(default)]
    pub(crate) hold_tolerance_rad: Option<f64>,
    #[serde(default)]
    pub(crate) current_estimate: CurrentEstimateFile,
}

/// `current_estimate = "none" | "true" | [n, e, d]`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(untagged)]
pub(crate) enum CurrentEstimateFile {
    #[default]
    #[serde(skip)]
    Unset,
    Named(String),
    Vector([f64; 3]),
}

pub(crate) fn default_free_surface() -> bool {
    true
}

impl Default for EnvironmentFile {
    fn default() -> Self {
        Self { current_ned: None, free_surface: default_free_surface(), water_depth: None, current: None, waves: None }
    }
}

pub(crate) fn default_tolerance() -> f64 {
    0.05
}

pub(crate) fn default_attitude_limit() -> f64 {
    10.0
}
