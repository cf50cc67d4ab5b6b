//! What a scenario says about navigation: whether the controller sees the true state or an
//! EKF estimate, the seed of every sensor stream, the sensors of each vehicle and the filter's
//! tuning. Domain values only (the scenario layer reads and checks the file).

use crate::navigation::ekf::{Gate, ProcessNoise};
use crate::navigation::suite::{SensorSpec, default_specs};

/// Where the controller's state comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NavigationMode {
    /// The true state of the combined body, shared instantly (the paper; the default).
    #[default]
    Truth,
    /// The centralized EKF's estimate from the vehicles' sensors.
    Ekf,
}

impl NavigationMode {
    /// The key value (`"truth"`, `"ekf"`).
    pub fn name(&self) -> &'static str {
        match self {
            NavigationMode::Truth => "truth",
            NavigationMode::Ekf => "ekf",
        }
    }
}

/// The EKF's tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EkfTuning {
    /// White-acceleration process noise.
    pub process_noise: ProcessNoise,
    /// How far back a late measurement may be valid, s (the history window).
    pub window_s: f64,
    /// 1-sigma of the initial estimate, per state component `[x y z phi theta psi u v w p q r]`
    /// (m, rad, m/s, rad/s; positive): `P0 = diag(initial_std^2)`.
    pub initial_std: [f64; 12],
    /// Error of the initial estimate, `x_hat(0) - x(0)`, same units (default zero).
    pub initial_error: [f64; 12],
    /// Innovation gate, `None`: every measurement is applied.
    pub gate: Option<Gate>,
}

/// The `[navigation]` settings of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationSettings {
    /// Truth or EKF.
    pub mode: NavigationMode,
    /// Seed of the sensor streams (each sensor draws from its own stream of this seed, see
    /// [`crate::navigation::stream_seed`]).
    pub seed: u64,
    /// The sensors of each vehicle, in fleet order (from the parameter file's vehicle models).
    pub sensors: Vec<Vec<SensorSpec>>,
    /// The filter's tuning.
    pub tuning: EkfTuning,
}

impl EkfTuning {
    /// Default process noise, m^2/s^3 (surge, sway, heave accelerations).
    pub const DEFAULT_Q_LIN: f64 = 1e-3;
    /// Default process noise, rad^2/s^3 (roll, pitch, yaw accelerations).
    pub const DEFAULT_Q_ANG: f64 = 1e-4;
    /// Default history window, s: a USBL fix at 1000 m slant range is 0.67 s old, plus its
    /// processing and an acoustic link's second.
    pub const DEFAULT_WINDOW_S: f64 = 3.0;
    /// Default initial 1-sigma: 0.5 m, 0.02 rad (1.1 deg), 0.05 m/s, 0.01 rad/s.
    pub const DEFAULT_INITIAL_STD: [f64; 12] = [0.5, 0.5, 0.5, 0.02, 0.02, 0.02, 0.05, 0.05, 0.05, 0.01, 0.01, 0.01];
}

impl Default for EkfTuning {
    fn default() -> Self {
        Self {
            process_noise: ProcessNoise::from_trusted(Self::DEFAULT_Q_LIN, Self::DEFAULT_Q_ANG),
            window_s: Self::DEFAULT_WINDOW_S,
            initial_std: Self::DEFAULT_INITIAL_STD,
            initial_error: [0.0; 12],
            gate: None,
        }
    }
}

impl NavigationSettings {
    /// Truth mode for `vehicles` vehicles, each carrying the datasheet-default suite
    /// ([`default_specs`]), seed 0, the default tuning.
    pub fn truth(vehicles: usize) -> Self {
        Self {
            mode: NavigationMode::Truth,
            seed: 0,
            sensors: vec![default_specs().to_vec(); vehicles],
            tuning: EkfTuning::default(),
        }
    }
}
