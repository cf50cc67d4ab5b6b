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

/// Collects [`ParamRecord`]s while a file is read.
#[derive(Debug, Clone, Default)]
pub struct ParamLog {
    /// Records in reading order.
    pub records: Vec<ParamRecord>,
}

impl ParamLog {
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
