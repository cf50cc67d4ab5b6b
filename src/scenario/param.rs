//! A parameter value with its provenance: unit, source and status.
//!
//! In a parameter file a value is written either bare (`mass = 460.0`) or as a table that says
//! where it comes from:
//! ```toml
//! mass = { value = 460.0, unit = "kg", status = "found", source = "Mo (2015) via enricoande/uuv M_RB.txt" }
//! ```
//! Statuses follow the parameter research: `found`, `found-2nd`, `derived`, `std`, `assumed`.

use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer, Serialize};

/// How well a value is backed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum Status {
    /// Read directly in the cited source.
    #[serde(rename = "found")]
    Found,
    /// Found in a secondary source that states it copied a primary one.
    #[serde(rename = "found-2nd")]
    FoundSecondary,
    /// Computed from found values (derivation in `source` or `note`).
    #[serde(rename = "derived")]
    Derived,
    /// A standard textbook or DNV value.
    #[serde(rename = "std")]
    Standard,
    /// A modelling choice, not backed by a source.
    #[serde(rename = "assumed")]
    Assumed,
}

impl Status {
    /// The file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Found => "found",
            Status::FoundSecondary => "found-2nd",
            Status::Derived => "derived",
            Status::Standard => "std",
            Status::Assumed => "assumed",
        }
    }
}

/// Where a value comes from.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Provenance {
    /// Unit as written in the file (informative; values are always SI).
    pub unit: Option<String>,
    /// Status of the value.
    pub status: Option<Status>,
    /// Citation or derivation.
    pub source: Option<String>,
    /// Free note.
    pub note: Option<String>,
}

/// A value of type `T` with optional [`Provenance`].
#[derive(Debug, Clone, PartialEq)]
pub struct Param<T> {
    /// The value, SI units.
    pub value: T,
    /// Where it comes from (absent for a bare value).
    pub provenance: Option<Provenance>,
}

impl<T> Param<T> {
    /// A bare value.
    pub fn bare(value: T) -> Self {
        Self { value, provenance: None }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Full<T> {
    value: T,
    unit: Option<String>,
    status: Option<Status>,
    source: Option<String>,
    note: Option<String>,
}

impl<'de, T: DeserializeOwned> Deserialize<'de> for Param<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = toml::Value::deserialize(d)?;
        match &v {
            toml::Value::Table(t) if t.contains_key("value") => {
                let f: Full<T> = Full::deserialize(v).map_err(D::Error::custom)?;
                Ok(Param {
                    value: f.value,
                    provenance: Some(Provenance { unit: f.unit, status: f.status, source: f.source, note: f.note }),
                })
            }
            _ => T::deserialize(v).map(Param::bare).map_err(D::Error::custom),
        }
    }
}

/// One row of the parameter table shown in `hauv body` and the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamRecord {
    /// Dotted key, e.g. `vehicle_models.minerva.mass`.
    pub key: String,
    /// The value as written (SI).
    pub value: String,
    /// Its provenance.
    #[serde(flatten)]
    pub provenance: Provenance,
}

/// The SI unit a parameter key's value is in, by the key's last segment (`None`: not known here,
/// no check). Values are always read in these units: the `unit` field documents them, so a unit
/// that says otherwise (`rpm` for a shaft speed in rev/s) is a slip, refused by [`unit_mismatch`].
pub fn expected_unit(key: &str) -> Option<&'static str> {
    let last = key.trim_end_matches(" (override)").rsplit('.').next().unwrap_or(key);
    let last = last.split('[').next().unwrap_or(last);
    Some(match last {
        "mass" | "added_mass" => "kg",
        "inertia" | "inertia_matrix" => "kg m^2",
        "cb" | "cg" | "cg_offset" | "center" | "diameter" | "dims" | "hydro_origin" | "position" | "length"
        | "radius" | "r_bb" | "r_bg" => "m",
        "direction"
        | "inertia_about"
        | "inertia_factor"
        | "cd"
        | "cd_axial"
        | "kt_forward"
        | "kt_reverse"
        | "kt_forward_table"
        | "kt_reverse_table"
        | "thrust_loss_forward"
        | "thrust_loss_reverse"
        | "wake_fraction" => "-",
        "gravity" => "m/s^2",
        "rho" | "density" => "kg/m^3",
        "volume" => "m^3",
        "linear_damping" | "linear_damping_matrix" => "N s/m",
        "quadratic_damping" | "quadratic_damping_matrix" => "N s^2/m^2",
        "max_shaft_speed" => "rev/s",
        "max_voltage" => "V",
        "motor_time_constant" => "s",
        "rated_force" | "weight" | "buoyancy" => "N",
        "rated_moment" => "N m",
        "rpy_deg" => "deg",
        // sensors (`vehicle_models.<m>.sensors[i].<field>`, see crate::navigation::sensors)
        "rate_hz" => "Hz",
        "noise_std" | "bias_std" | "bias" | "resolution" | "min_altitude" | "max_altitude" | "transceiver"
        | "horizontal_floor" | "vertical_floor" | "horizontal_std" | "vertical_std" => "m",
        "latency" | "processing_delay" => "s",
        "rpy" | "roll_pitch_std" | "heading_std" => "rad",
        "gyro_arw" => "rad/s^0.5",
        "gyro_bias_std" => "rad/s",
        "gyro_bias_walk" => "rad/s^1.5",
        "accel_vrw" => "m/s^1.5",
        "accel_bias_std" => "m/s^2",
        "accel_bias_walk" => "m/s^2.5",
        "proportional" | "dropout_probability" | "horizontal_fraction" | "vertical_fraction" => "-",
        "floor" | "sound_speed" => "m/s",
        _ => return None,
    })
}

/// Why the `unit` written for `key` contradicts the unit its value is read in, if it does. The
/// unit's head (the text before a `,` or `(`, trimmed) must be the SI unit exactly; what follows
/// is free (`"kg, kg m^2 (Xudot ... Nrdot)"`, `"- (cubic in J_a)"`).
pub fn unit_mismatch(key: &str, unit: &str) -> Option<String> {
    let want = expected_unit(key)?;
    let head = unit.split([',', '(']).next().unwrap_or("").trim();
    (head != want).then(|| {
        let shown: String = unit.chars().take(40).collect();
        let read_in = if want == "-" { "- (dimensionless)" } else { want };
        format!(
            "unit = \"{shown}\" contradicts the unit this value is read in, {read_in}: values are always SI; convert the value and write unit = \"{want}\""
        )
    })
}

/// Collects [`ParamRecord`]s while a file is read.
#[derive(Debug, Clone, Default)]
pub struct ParamLog {
    /// Records in reading order.
    pub records: Vec<ParamRecord>,
    /// The records whose units were already checked ([`Self::extend_checked`]): [`Self::unit_slip`]
    /// skips them.
    unit_checked: Option<std::ops::Range<usize>>,
}

impl ParamLog {
    /// The first record whose `unit` contradicts its key's unit: `(key, reason)`, in reading
    /// order, skipping the block [`Self::extend_checked`] added (checked with its file).
    pub fn unit_slip(&self) -> Option<(String, String)> {
        let n = self.records.len();
        let (from, to) = self.unit_checked.as_ref().map_or((n, n), |c| (c.start.min(n), c.end.min(n)));
        let unchecked = self.records[..from].iter().chain(&self.records[to..]);
        unchecked.into_iter().find_map(|r| {
            let u = r.provenance.unit.as_deref()?;
            unit_mismatch(&r.key, u).map(|why| (format!("{}.unit", r.key.trim_end_matches(" (override)")), why))
        })
    }

    /// Move `log`'s records, whose units [`Self::unit_slip`] of `log` found consistent (a
    /// parameter file's, checked when it was parsed), to the end of this log: later checks of
    /// this log skip them. At most one such block per log (a second one's records are checked as
    /// any other's).
    pub fn extend_checked(&mut self, log: ParamLog) {
        let start = self.records.len();
        self.records.extend(log.records);
        if self.unit_checked.is_none() {
            self.unit_checked = Some(start..self.records.len());
        }
    }

    /// Log a value already shown as text (`value`, e.g. TOML syntax) under `key`.
    pub fn push(&mut self, key: &str, value: String, provenance: Option<Provenance>) {
        self.records.push(ParamRecord { key: key.to_string(), value, provenance: provenance.unwrap_or_default() });
    }

    /// Take a parameter's value and log it under `key`.
    pub fn take<T: Clone + std::fmt::Debug>(&mut self, key: &str, p: &Param<T>) -> T {
        self.records.push(ParamRecord {
            key: key.to_string(),
            value: format!("{:?}", p.value),
            provenance: p.provenance.clone().unwrap_or_default(),
        });
        p.value.clone()
    }
}
