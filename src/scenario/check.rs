//! Small validation helpers: every check names the file and the key.

use std::path::{Path, PathBuf};

use crate::base::error::ConfigError;
use crate::propulsion::PropulsionError;

/// Largest |position| accepted for a set-point, waypoint or initial position, m: the model is a
/// local NED frame around its origin, and a position beyond 100 km is a slip (`-1e308`), not a
/// mission.
pub const MAX_POSITION_M: f64 = 1e5;

/// Largest |angle| accepted in radians (about 1600 turns: an unwrapped heading of a long
/// multi-turn mission fits; `1e308` does not, it is a slip).
pub const MAX_ANGLE_RAD: f64 = 1e4;

/// Validates values read from one file, and collects warnings about implausible ones.
#[derive(Debug, Clone)]
pub struct Checker {
    file: PathBuf,
    warnings: std::cell::RefCell<Vec<ConfigError>>,
}

impl Checker {
    /// A checker for `file`.
    pub fn new(file: &Path) -> Self {
        Self { file: file.to_path_buf(), warnings: Default::default() }
    }

    /// Note a warning about `key` (accepted, but probably not what was meant).
    pub fn warn(&self, key: &str, reason: impl Into<String>) {
        self.warnings.borrow_mut().push(self.error(key, reason));
    }

    /// Keep a warning noted by another file's checker.
    pub fn warn_from(&self, w: ConfigError) {
        self.warnings.borrow_mut().push(w);
    }

    /// The warnings noted so far (emptied).
    pub fn take_warnings(&self) -> Vec<ConfigError> {
        std::mem::take(&mut *self.warnings.borrow_mut())
    }

    /// An angle in radians: finite; above 2 pi in magnitude it is accepted with a warning ("did
    /// you mean degrees?").
    pub fn radians(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.finite(key, value)?;
        if value.abs() > MAX_ANGLE_RAD {
            return Err(self.error(
                key,
                format!(
                    "{} rad is more than {MAX_ANGLE_RAD:.0e} rad ({:.0} turns): not an angle",
                    crate::base::message::num(value, 1),
                    MAX_ANGLE_RAD / std::f64::consts::TAU
                ),
            ));
        }
        if value.abs() > std::f64::consts::TAU {
            self.warn(
                key,
                format!(
                    "{value} rad is {:.0} deg, more than a full turn: did you mean degrees? (this key is in radians)",
                    value.to_degrees()
                ),
            );
        }
        Ok(value)
    }

    /// An angle in degrees: finite; a value equal to a multiple of pi/4 in radians (1.5708,
    /// 3.1416, ...) is accepted with a warning ("did you mean radians?").
    pub fn degrees(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.finite(key, value)?;
        if value.abs() > MAX_ANGLE_RAD.to_degrees() {
            return Err(self.error(
                key,
                format!(
                    "{} deg is more than {:.0} turns: not an angle",
                    crate::base::message::num(value, 1),
                    MAX_ANGLE_RAD / std::f64::consts::TAU
                ),
            ));
        }
        let quarter = value / std::f64::consts::FRAC_PI_4;
        if value.abs() > 0.5 && quarter.abs() <= 8.5 && (quarter - quarter.round()).abs() < 3e-3 {
            self.warn(
                key,
                format!(
                    "{value} deg looks like {} in radians: did you mean {:.0} deg? (this key is in degrees)",
                    ["pi/4", "pi/2", "3 pi/4", "pi", "5 pi/4", "3 pi/2", "7 pi/4", "2 pi"]
                        [(quarter.abs().round() as usize).clamp(1, 8) - 1],
                    value.to_degrees()
                ),
            );
        }
        Ok(value)
    }

    /// A position component, m: finite and within [`MAX_POSITION_M`] of the origin.
    pub fn position(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.finite(key, value)?;
        if value.abs() > MAX_POSITION_M {
            return Err(self.error(
                key,
                format!(
                    "{} m is more than {MAX_POSITION_M:.0e} m from the origin of the local NED frame",
                    crate::base::message::num(value, 1)
                ),
            ));
        }
        Ok(value)
    }

    /// A fraction in (0, 1].
    pub fn fraction(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.positive(key, value)?;
        if value > 1.0 {
            return Err(self.error(
                key,
                format!(
                    "{value} is a fraction of the travel (0.05 = 5%) and must not exceed 1; for {value}% write {}",
                    value / 100.0
                ),
            ));
        }
        Ok(value)
    }

    /// The file being checked.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// An error for `key`.
    pub fn error(&self, key: &str, reason: impl Into<String>) -> ConfigError {
        ConfigError::new(&self.file, key, reason)
    }

    /// `value` must be finite.
    pub fn finite(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(key, format!("must be a finite number, got {value}")))
        }
    }

    /// `value` must be finite and > 0.
    pub fn positive(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.finite(key, value)?;
        if value > 0.0 { Ok(value) } else { Err(self.error(key, format!("must be positive, got {value}"))) }
    }

    /// `value` must be finite and >= 0.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        self.finite(key, value)?;
        if value >= 0.0 { Ok(value) } else { Err(self.error(key, format!("must not be negative, got {value}"))) }
    }

    /// Every entry finite.
    pub fn all_finite(&self, key: &str, values: &[f64]) -> Result<(), ConfigError> {
        for (i, v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(self.error(&format!("{key}[{i}]"), format!("must be a finite number, got {v}")));
            }
        }
        Ok(())
    }

    /// SNAME derivatives of a passive body are <= 0; a positive one is almost always a sign slip.
    pub fn sname_non_positive(&self, key: &str, values: &[f64]) -> Result<(), ConfigError> {
        self.all_finite(key, values)?;
        for (i, v) in values.iter().enumerate() {
            if *v > 0.0 {
                return Err(self.error(
                    &format!("{key}[{i}]"),
                    format!(
                        "is {v}: SNAME added-mass and damping derivatives are negative numbers (e.g. X_udot = -293 kg)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Principal moments of inertia must be positive and satisfy the triangle inequality.
    pub fn inertia(&self, key: &str, i: [f64; 3]) -> Result<(), ConfigError> {
        for (k, v) in i.iter().enumerate() {
            self.positive(&format!("{key}[{k}]"), *v)?;
        }
        let [a, b, c] = i;
        if a > b + c || b > a + c || c > a + b {
            return Err(self.error(
                key,
                format!("{i:?} violates the triangle inequality (each principal moment must not exceed the sum of the other two): no rigid body has this inertia"),
            ));
        }
        Ok(())
    }
}

/// Line (1-based) of byte offset `pos` in `text`.
pub fn line_of(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())].bytes().filter(|b| *b == b'\n').count() + 1
}

/// A parser message in the file's words: one line, and no Rust type names (`expected struct
/// PidGains` is "expected a table", an untagged enum "none of the accepted forms").
fn plain_reason(message: &str) -> String {
    let one_line = message.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut out = String::with_capacity(one_line.len());
    let mut rest = one_line.as_str();
    loop {
        let struct_at = rest.find("expected struct ");
        let enum_at = rest.find("data did not match any variant of untagged enum ");
        match (struct_at, enum_at) {
            (Some(i), e) if e.is_none_or(|j| i < j) => {
                out.push_str(&rest[..i]);
                out.push_str("expected a table");
                rest = skip_word(&rest[i + "expected struct ".len()..]);
            }
            (_, Some(j)) => {
                out.push_str(&rest[..j]);
                out.push_str("the value has none of the accepted forms (see the README's scenario reference)");
                rest = skip_word(&rest[j + "data did not match any variant of untagged enum ".len()..]);
            }
            _ => {
                out.push_str(rest);
                return out;
            }
        }
    }
}

/// `rest` after its first word (a Rust type name).
fn skip_word(rest: &str) -> &str {
    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
    &rest[end..]
}

/// Convert a TOML parse/deserialize error into a [`ConfigError`] with file and line.
pub fn toml_error(file: &Path, text: &str, e: &toml::de::Error) -> ConfigError {
    let line = e.span().map(|s| line_of(text, s.start));
    let key = e
        .span()
        .and_then(|s| {
            // The key at the start of the offending line, if any (e.g. `mass = -1`).
            let start = text[..s.start.min(text.len())].rfind('\n').map(|p| p + 1).unwrap_or(0);
            let l = &text[start..];
            let l = l.split('\n').next().unwrap_or("");
            l.split_once('=').map(|(k, _)| k.trim().to_string())
        })
        .unwrap_or_default();
    let reason = plain_reason(e.message());
    // Internally tagged tables report the whole table; find the unknown key's own line instead.
    if let Some(name) = reason.clone().strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
        let found = text.lines().enumerate().find(|(_, l)| {
            let t = l.trim_start();
            t.strip_prefix(name).is_some_and(|rest| rest.trim_start().starts_with('='))
        });
        if let Some((i, _)) = found {
            return ConfigError::new(file, name, reason).at_line(Some(i + 1));
        }
    }
    ConfigError::new(file, key, reason).at_line(line)
}

/// A propulsion error as a [`ConfigError`] naming `file` and the key: thruster-field keys are
/// already file-level (`vehicle_models.<m>.thrusters[i].<field>`); allocation and command keys
/// are prefixed with `section` (e.g. `allocation`, `control.thrusters`).
pub fn propulsion_error(e: PropulsionError, file: &Path, section: &str) -> ConfigError {
    let key = match &e {
        PropulsionError::InvalidThruster { key, .. } => key.clone(),
        PropulsionError::UnknownThruster { key, .. } | PropulsionError::InvalidConfig { key, .. } => {
            join_key(section, key)
        }
        _ => section.to_string(),
    };
    ConfigError::new(file, key, e.to_string())
}

fn join_key(section: &str, key: &str) -> String {
    match (section.is_empty(), key.is_empty()) {
        (true, _) => key.to_string(),
        (false, true) => section.to_string(),
        (false, false) if key.starts_with('[') => format!("{section}{key}"),
        (false, false) => format!("{section}.{key}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parser_messages_are_one_line_without_rust_type_names() {
        assert_eq!(
            plain_reason("invalid type: string \"heavy\", expected f64\nin `value`\n"),
            "invalid type: string \"heavy\", expected f64 in `value`"
        );
        assert_eq!(
            plain_reason("invalid type: integer `3`, expected struct PidGains"),
            "invalid type: integer `3`, expected a table"
        );
        assert_eq!(
            plain_reason("data did not match any variant of untagged enum ThrusterValues"),
            "the value has none of the accepted forms (see the README's scenario reference)"
        );
    }
}
