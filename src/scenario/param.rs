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
use std::sync::Arc;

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
///
/// A scenario's log holds its own records and, once, a parameter file's block of records whose
/// units were checked when that file was parsed ([`Self::extend_checked`]). The block is shared
/// (`Arc`): a campaign builds its scenario once per run from the same parameter file, and its
/// hundreds of records, each with its unit, status and source, are not copied for every run.
#[derive(Debug, Clone, Default)]
pub struct ParamLog {
    /// This log's own records, in reading order (the block is inserted among them).
    own: Vec<ParamRecord>,
    /// The checked block and how many of `own` precede it.
    checked: Option<(usize, Arc<[ParamRecord]>)>,
}

impl ParamLog {
    /// Every record, in reading order.
    pub fn records(&self) -> impl Iterator<Item = &ParamRecord> {
        let (at, block) = match &self.checked {
            Some((at, b)) => (*at, &b[..]),
            None => (self.own.len(), &[][..]),
        };
        self.own[..at].iter().chain(block).chain(&self.own[at..])
    }

    /// How many records.
    pub fn len(&self) -> usize {
        self.own.len() + self.checked.as_ref().map_or(0, |(_, b)| b.len())
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every record, in reading order, copied.
    pub fn to_vec(&self) -> Vec<ParamRecord> {
        self.records().cloned().collect()
    }

    /// The first record whose `unit` contradicts its key's unit: `(key, reason)`, in reading
    /// order, skipping the block [`Self::extend_checked`] added (checked with its file).
    pub fn unit_slip(&self) -> Option<(String, String)> {
        self.own.iter().find_map(|r| {
            let u = r.provenance.unit.as_deref()?;
            unit_mismatch(&r.key, u).map(|why| (format!("{}.unit", r.key.trim_end_matches(" (override)")), why))
        })
    }

    /// Add `log`'s records, whose units [`Self::unit_slip`] of `log` found consistent (a
    /// parameter file's, checked when it was parsed), at the end of this log: later checks of
    /// this log skip them. At most one such block per log (a second one's records are added as
    /// this log's own, and checked as any other's). A `log` that is itself only a block (what
    /// [`Self::into_checked`] gives) is shared, not copied.
    pub fn extend_checked(&mut self, log: ParamLog) {
        if self.checked.is_some() {
            self.own.extend(log.records().cloned());
            return;
        }
        let block = log.into_checked().checked.map(|(_, b)| b);
        self.checked = block.map(|b| (self.own.len(), b));
    }

    /// This log as one checked block (for a parameter file whose units were checked: its later
    /// clones share the records).
    pub fn into_checked(self) -> ParamLog {
        match self {
            ParamLog { own, checked: Some((0, b)) } if own.is_empty() => ParamLog { own, checked: Some((0, b)) },
            log if log.is_empty() => ParamLog::default(),
            log => {
                let all: Vec<ParamRecord> = match log.checked {
                    None => log.own,
                    Some(_) => log.records().cloned().collect(),
                };
                ParamLog { own: Vec::new(), checked: Some((0, Arc::from(all))) }
            }
        }
    }

    /// Log a value already shown as text (`value`, e.g. TOML syntax) under `key`.
    pub fn push(&mut self, key: &str, value: String, provenance: Option<Provenance>) {
        self.own.push(ParamRecord { key: key.to_string(), value, provenance: provenance.unwrap_or_default() });
    }

    /// Take a parameter's value and log it under `key`.
    pub fn take<T: Clone + std::fmt::Debug>(&mut self, key: &str, p: &Param<T>) -> T {
        self.own.push(ParamRecord {
            key: key.to_string(),
            value: format!("{:?}", p.value),
            provenance: p.provenance.clone().unwrap_or_default(),
        });
        p.value.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_unit(log: &mut ParamLog, key: &str, unit: &str) {
        log.push(key, "1.0".into(), Some(Provenance { unit: Some(unit.into()), ..Default::default() }));
    }

    fn keys(log: &ParamLog) -> Vec<&str> {
        log.records().map(|r| r.key.as_str()).collect()
    }

    #[test]
    fn a_checked_block_keeps_its_place_is_shared_by_clones_and_skipped_by_the_unit_check() {
        // a parameter file's log with a slip of its own: checked alone, it is found
        let mut file = ParamLog::default();
        with_unit(&mut file, "vehicle_models.a.mass", "kg");
        with_unit(&mut file, "vehicle_models.a.length", "rpm");
        assert_eq!(file.unit_slip().map(|(k, _)| k).as_deref(), Some("vehicle_models.a.length.unit"));
        let block = file.into_checked();
        assert_eq!(block.len(), 2);
        assert_eq!(block.unit_slip(), None, "a checked block is not checked again");

        let mut log = ParamLog::default();
        with_unit(&mut log, "simulation.dt", "s");
        log.extend_checked(block.clone());
        with_unit(&mut log, "environment.current.speed", "m/s");
        assert_eq!(
            keys(&log),
            ["simulation.dt", "vehicle_models.a.mass", "vehicle_models.a.length", "environment.current.speed"]
        );
        assert_eq!(log.len(), 4);
        assert_eq!(log.to_vec().len(), 4);
        // shared, not copied: the scenario's log and the memo's block hold one allocation
        let (Some((_, a)), Some((_, b))) = (&log.checked, &block.checked) else { panic!("no block") };
        assert!(Arc::ptr_eq(a, b));
        assert_eq!(log.unit_slip(), None);
        // the log's own records after the block are still checked
        with_unit(&mut log, "vehicle_models.b.mass", "lb");
        assert_eq!(log.unit_slip().map(|(k, _)| k).as_deref(), Some("vehicle_models.b.mass.unit"));

        // a second block is added as the log's own records, and checked
        let mut second = ParamLog::default();
        with_unit(&mut second, "vehicle_models.c.mass", "g");
        let mut log2 = ParamLog::default();
        log2.extend_checked(block);
        log2.extend_checked(second.into_checked());
        assert_eq!(keys(&log2), ["vehicle_models.a.mass", "vehicle_models.a.length", "vehicle_models.c.mass"]);
        assert_eq!(log2.unit_slip().map(|(k, _)| k).as_deref(), Some("vehicle_models.c.mass.unit"));
        assert!(ParamLog::default().into_checked().is_empty());
    }
}
