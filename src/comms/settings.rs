//! What a scenario says about communication: which vehicle runs the centralized controller and
//! the link every other vehicle's sensor data and thruster commands cross.

use crate::comms::spec::LinkSpec;

/// The preset a link spec started from (display; overrides may have changed fields).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LinkPreset {
    /// No link: instant and lossless (today's runs, the default).
    #[default]
    Ideal,
    /// A cable ([`LinkSpec::tether`]).
    Tether,
    /// An acoustic modem ([`LinkSpec::acoustic`]).
    Acoustic,
}

impl LinkPreset {
    /// The key value (`"ideal"`, `"tether"`, `"acoustic"`).
    pub fn name(&self) -> &'static str {
        match self {
            LinkPreset::Ideal => "ideal",
            LinkPreset::Tether => "tether",
            LinkPreset::Acoustic => "acoustic",
        }
    }

    /// The preset's spec (seed 0).
    pub fn spec(&self) -> LinkSpec {
        match self {
            LinkPreset::Ideal => LinkSpec::ideal(),
            LinkPreset::Tether => LinkSpec::tether(),
            LinkPreset::Acoustic => LinkSpec::acoustic(),
        }
    }
}

/// The `[communication]` settings of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommunicationSettings {
    /// The preset named by `link`.
    pub preset: LinkPreset,
    /// The spec of every channel (the preset with the scenario's overrides); each channel draws
    /// from its own stream derived from `spec.seed` and the channel's index.
    pub spec: LinkSpec,
    /// Index (fleet order) of the vehicle that runs the centralized controller and the filter.
    pub master: usize,
}

impl Default for CommunicationSettings {
    fn default() -> Self {
        Self { preset: LinkPreset::Ideal, spec: LinkSpec::ideal(), master: 0 }
    }
}
