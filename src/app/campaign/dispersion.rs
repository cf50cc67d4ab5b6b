//! The dispersions of a campaign: what each one varies, the columns its draws are recorded
//! under in `runs.csv`, how one run's values are drawn, and what they change.
//!
//! A key dispersion sets scenario or parameter-file keys exactly like `--set KEY=VALUE` (so it
//! changes the scenario as a whole: a parameter-file value reaches the plant and the controller's
//! model alike). The named families change the built scenario: `hydrodynamics` and `payload`
//! perturb only the plant (the controller keeps the nominal model, as in the paper's
//! requirement 3), `current` sets a constant current the controller is not told,
//! `thruster_failure` schedules one failure, `thruster_gain` scales each thruster's thrust
//! coefficient, `initial_state` offsets the initial state from the mission's start, `seeds`
//! gives each run its own sensor, link or wave realisation.

use crate::app::campaign::distribution::{ColumnType, Distribution, DrawValue};
use crate::base::random::SplitMix64;

/// How the hydrodynamic family draws its factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HydroPer {
    /// Every coefficient of every part its own factor.
    Coefficient,
    /// One factor per part, on all its coefficients.
    Part,
    /// One factor on every coefficient of every part.
    Shared,
}

/// One nonzero hydrodynamic coefficient of the nominal plant (upper triangle; the symmetric
/// entry gets the same factor).
#[derive(Debug, Clone, PartialEq)]
pub struct HydroEntry {
    /// Part index in the composed body.
    pub part: usize,
    /// 0 added mass `M_A`, 1 linear damping `D_L`, 2 quadratic damping `D_Q`.
    pub matrix: usize,
    /// Row.
    pub i: usize,
    /// Column (>= row).
    pub j: usize,
}

/// Names of the three hydrodynamic matrices in column names.
pub const MATRIX_NAMES: [&str; 3] = ["M_A", "D_L", "D_Q"];

/// One dispersion, checked.
#[derive(Debug, Clone, PartialEq)]
pub enum Dispersion {
    /// Scenario or parameter-file keys set like `--set`.
    Keys {
        /// The key paths.
        keys: Vec<String>,
        /// The distribution.
        dist: Distribution,
        /// One draw for every key (else each key its own).
        shared: bool,
    },
    /// The plant's hydrodynamic coefficients scaled by factors uniform in `[1 - relative, 1 + relative]`.
    Hydrodynamics {
        /// Relative half-range.
        relative: f64,
        /// Which coefficients share a factor.
        per: HydroPer,
        /// The nominal nonzero coefficients.
        entries: Vec<HydroEntry>,
        /// Part names.
        parts: Vec<String>,
    },
    /// The payload's mass (and inertia, weight; buoyancy unchanged) scaled by a factor uniform in
    /// `[1 - mass, 1 + mass]` and its CG moved by an offset uniform in `+-cg_offset` per axis.
    Payload {
        /// Relative half-range of the mass.
        mass: f64,
        /// Half-range of the CG offset per payload axis, m.
        cg_offset: [f64; 3],
    },
    /// A constant current of uniform speed and direction (toward which, from north).
    Current {
        /// Speed range, m/s.
        speed: [f64; 2],
        /// Direction range, deg.
        direction_deg: [f64; 2],
    },
    /// One thruster, chosen uniformly, fails at a time uniform in `time`.
    ThrusterFailure {
        /// Time range, s.
        time: [f64; 2],
        /// Thruster column names.
        thrusters: Vec<String>,
    },
    /// Each thruster's thrust scaled by a factor uniform in `[1 - loss, 1]`.
    ThrusterGain {
        /// Largest relative loss.
        loss: f64,
        /// Thruster column names.
        thrusters: Vec<String>,
    },
    /// Initial state offsets, uniform in `+-eta`, `+-nu` per component (m, rad, m/s, rad/s).
    InitialState {
        /// Half-ranges of `[x, y, z, phi, theta, psi, u, v, w, p, q, r]`.
        half_range: [f64; 12],
    },
    /// Per-run seeds of the sensors, the link, the waves.
    Seeds {
        /// `navigation.seed`.
        navigation: bool,
        /// `communication.seed`.
        communication: bool,
        /// `environment.waves.seed`.
        waves: bool,
    },
}

/// Names of the initial-state components in column names.
pub const STATE_NAMES: [&str; 12] = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];

/// Largest seed a `seeds` family draws (2^32 - 1: any scenario seed key accepts it).
const MAX_SEED: u64 = u32::MAX as u64;

/// What one run's draws change, collected over every dispersion.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunChanges {
    /// `KEY=VALUE` overrides, in dispersion order.
    pub overrides: Vec<String>,
    /// Factors on hydrodynamic coefficients: (entry, factor).
    pub hydro: Vec<(HydroEntry, f64)>,
    /// Factor on the payload's mass.
    pub payload_mass: Option<f64>,
    /// Offset of the payload's CG, m.
    pub payload_cg: [f64; 3],
    /// A thruster failure (column, time).
    pub failure: Option<(usize, f64)>,
    /// Thrust factors per thruster column.
    pub gains: Vec<(usize, f64)>,
    /// Initial-state offsets.
    pub initial: [f64; 12],
}

impl Dispersion {
    /// The `runs.csv` column names of its draws, in draw order.
    pub fn columns(&self) -> Vec<String> {
        match self {
            Dispersion::Keys { keys, shared, .. } => {
                if *shared {
                    vec![keys.join("|")]
                } else {
                    keys.clone()
                }
            }
            Dispersion::Hydrodynamics { per, entries, parts, .. } => match per {
                HydroPer::Coefficient => entries
                    .iter()
                    .map(|e| format!("hydro.{}.{}[{}][{}]", parts[e.part], MATRIX_NAMES[e.matrix], e.i, e.j))
                    .collect(),
                HydroPer::Part => parts.iter().map(|p| format!("hydro.{p}")).collect(),
                HydroPer::Shared => vec!["hydro".into()],
            },
            Dispersion::Payload { mass, cg_offset } => {
                let mut v = Vec::new();
                if *mass > 0.0 {
                    v.push("payload.mass_factor".to_string());
                }
                for (k, c) in cg_offset.iter().enumerate() {
                    if *c > 0.0 {
                        v.push(format!("payload.cg_offset[{k}]"));
                    }
                }
                v
            }
            Dispersion::Current { .. } => vec!["current.speed".into(), "current.direction_deg".into()],
            Dispersion::ThrusterFailure { .. } => {
                vec!["thruster_failure.thruster".into(), "thruster_failure.time".into()]
            }
            Dispersion::ThrusterGain { thrusters, .. } => {
                thrusters.iter().map(|t| format!("thruster_gain.{t}")).collect()
            }
            Dispersion::InitialState { half_range } => half_range
                .iter()
                .enumerate()
                .filter(|(_, h)| **h > 0.0)
                .map(|(k, _)| format!("initial_state.{}", STATE_NAMES[k]))
                .collect(),
            Dispersion::Seeds { navigation, communication, waves } => {
                let mut v = Vec::new();
                for (on, k) in [
                    (navigation, "navigation.seed"),
                    (communication, "communication.seed"),
                    (waves, "environment.waves.seed"),
                ] {
                    if *on {
                        v.push(k.to_string());
                    }
                }
                v
            }
        }
    }

    /// The type of each of its columns (the order of [`Self::columns`]).
    pub fn column_types(&self) -> Vec<ColumnType> {
        match self {
            Dispersion::Keys { dist, .. } => vec![dist.column_type(); self.column_count()],
            Dispersion::ThrusterFailure { .. } => vec![ColumnType::Integer, ColumnType::Number],
            Dispersion::Seeds { .. } => vec![ColumnType::Integer; self.column_count()],
            Dispersion::Hydrodynamics { .. }
            | Dispersion::Payload { .. }
            | Dispersion::Current { .. }
            | Dispersion::ThrusterGain { .. }
            | Dispersion::InitialState { .. } => vec![ColumnType::Number; self.column_count()],
        }
    }

    /// `columns().len()`, without forming the names.
    pub fn column_count(&self) -> usize {
        match self {
            Dispersion::Keys { keys, shared, .. } => {
                if *shared {
                    1
                } else {
                    keys.len()
                }
            }
            Dispersion::Hydrodynamics { per, entries, parts, .. } => match per {
                HydroPer::Coefficient => entries.len(),
                HydroPer::Part => parts.len(),
                HydroPer::Shared => 1,
            },
            Dispersion::Payload { mass, cg_offset } => {
                usize::from(*mass > 0.0) + cg_offset.iter().filter(|c| **c > 0.0).count()
            }
            Dispersion::Current { .. } | Dispersion::ThrusterFailure { .. } => 2,
            Dispersion::ThrusterGain { thrusters, .. } => thrusters.len(),
            Dispersion::InitialState { half_range } => half_range.iter().filter(|h| **h > 0.0).count(),
            Dispersion::Seeds { navigation, communication, waves } => {
                [navigation, communication, waves].iter().filter(|on| ***on).count()
            }
        }
    }

    /// Draw this dispersion's values of one run from `g` (one per column).
    pub fn draw(&self, g: &mut SplitMix64) -> Result<Vec<DrawValue>, String> {
        let uniform = |g: &mut SplitMix64, lo: f64, hi: f64| DrawValue::Number(g.range(lo, hi));
        Ok(match self {
            Dispersion::Keys { keys, dist, shared } => {
                let n = if *shared { 1 } else { keys.len() };
                (0..n).map(|_| dist.draw(g)).collect::<Result<_, _>>()?
            }
            Dispersion::Hydrodynamics { relative, .. } => {
                (0..self.column_count()).map(|_| uniform(g, 1.0 - relative, 1.0 + relative)).collect()
            }
            Dispersion::Payload { mass, cg_offset } => {
                let mut v = Vec::new();
                if *mass > 0.0 {
                    v.push(uniform(g, 1.0 - mass, 1.0 + mass));
                }
                for c in cg_offset {
                    if *c > 0.0 {
                        v.push(uniform(g, -c, *c));
                    }
                }
                v
            }
            Dispersion::Current { speed, direction_deg } => {
                vec![uniform(g, speed[0], speed[1]), uniform(g, direction_deg[0], direction_deg[1])]
            }
            Dispersion::ThrusterFailure { time, thrusters } => {
                let k = ((g.uniform() * thrusters.len() as f64) as u64).min(thrusters.len() as u64 - 1);
                vec![DrawValue::Integer(k), uniform(g, time[0], time[1])]
            }
            Dispersion::ThrusterGain { loss, thrusters } => {
                thrusters.iter().map(|_| uniform(g, 1.0 - loss, 1.0)).collect()
            }
            Dispersion::InitialState { half_range } => {
                half_range.iter().filter(|h| **h > 0.0).map(|h| uniform(g, -h, *h)).collect()
            }
            Dispersion::Seeds { .. } => {
                (0..self.column_count()).map(|_| DrawValue::Integer(g.next_u64() % (MAX_SEED + 1))).collect()
            }
        })
    }

    /// Add what `values` (this dispersion's draws of one run, in column order) change to `c`.
    pub fn apply(&self, values: &[DrawValue], c: &mut RunChanges) {
        let num = |k: usize| values.get(k).map(DrawValue::as_f64).unwrap_or(f64::NAN);
        match self {
            Dispersion::Keys { keys, shared, .. } => {
                for (k, key) in keys.iter().enumerate() {
                    let v = if *shared { &values[0] } else { &values[k] };
                    c.overrides.push(format!("{key}={}", v.toml_text()));
                }
            }
            Dispersion::Hydrodynamics { per, entries, parts, .. } => {
                for (k, e) in entries.iter().enumerate() {
                    let f = match per {
                        HydroPer::Coefficient => num(k),
                        HydroPer::Part => num(e.part.min(parts.len() - 1)),
                        HydroPer::Shared => num(0),
                    };
                    c.hydro.push((e.clone(), f));
                }
            }
            Dispersion::Payload { mass, cg_offset } => {
                let mut k = 0;
                if *mass > 0.0 {
                    c.payload_mass = Some(num(0));
                    k = 1;
                }
                for (axis, h) in cg_offset.iter().enumerate() {
                    if *h > 0.0 {
                        c.payload_cg[axis] = num(k);
                        k += 1;
                    }
                }
            }
            Dispersion::Current { .. } => {
                let (speed, dir) = (num(0), num(1).to_radians());
                let (n, e) = (speed * dir.cos(), speed * dir.sin());
                c.overrides.push(format!("environment.current_ned=[{n:?}, {e:?}, 0.0]"));
            }
            Dispersion::ThrusterFailure { .. } => {
                c.failure = Some((num(0) as usize, num(1)));
            }
            Dispersion::ThrusterGain { thrusters, .. } => {
                for k in 0..thrusters.len() {
                    c.gains.push((k, num(k)));
                }
            }
            Dispersion::InitialState { half_range } => {
                let mut k = 0;
                for (i, h) in half_range.iter().enumerate() {
                    if *h > 0.0 {
                        c.initial[i] += num(k);
                        k += 1;
                    }
                }
            }
            Dispersion::Seeds { .. } => {
                for (col, v) in self.columns().iter().zip(values) {
                    c.overrides.push(format!("{col}={}", v.toml_text()));
                }
            }
        }
    }

    /// Values this dispersion can draw, for checking at load that the scenario accepts them.
    pub fn probe(&self) -> Vec<DrawValue> {
        match self {
            Dispersion::Keys { keys, dist, shared } => vec![dist.probe(); if *shared { 1 } else { keys.len() }],
            Dispersion::ThrusterFailure { time, .. } => {
                vec![DrawValue::Integer(0), DrawValue::Number(0.5 * (time[0] + time[1]))]
            }
            Dispersion::Seeds { .. } => vec![DrawValue::Integer(1); self.columns().len()],
            Dispersion::Hydrodynamics { relative, .. } => vec![DrawValue::Number(1.0 + relative); self.columns().len()],
            Dispersion::Payload { mass, cg_offset } => {
                let mut v = Vec::new();
                if *mass > 0.0 {
                    v.push(DrawValue::Number(1.0 + mass));
                }
                for c in cg_offset.iter().filter(|c| **c > 0.0) {
                    v.push(DrawValue::Number(*c));
                }
                v
            }
            Dispersion::Current { speed, direction_deg } => {
                vec![DrawValue::Number(speed[1]), DrawValue::Number(direction_deg[0])]
            }
            Dispersion::ThrusterGain { loss, thrusters } => vec![DrawValue::Number(1.0 - loss); thrusters.len()],
            Dispersion::InitialState { half_range } => {
                half_range.iter().filter(|h| **h > 0.0).map(|h| DrawValue::Number(*h)).collect()
            }
        }
    }

    /// The key this dispersion is written under in the campaign file (for error messages).
    pub fn file_key(&self, index: usize) -> String {
        match self {
            Dispersion::Keys { keys, .. } if keys.len() == 1 => format!("dispersions[{index}].key"),
            Dispersion::Keys { .. } => format!("dispersions[{index}].keys"),
            Dispersion::Hydrodynamics { .. } => "families.hydrodynamics".into(),
            Dispersion::Payload { .. } => "families.payload".into(),
            Dispersion::Current { .. } => "families.current".into(),
            Dispersion::ThrusterFailure { .. } => "families.thruster_failure".into(),
            Dispersion::ThrusterGain { .. } => "families.thruster_gain".into(),
            Dispersion::InitialState { .. } => "families.initial_state".into(),
            Dispersion::Seeds { .. } => "families.seeds".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_draw_has_one_value_per_column_and_the_count_is_the_columns() {
        let entries: Vec<HydroEntry> =
            (0..7).map(|k| HydroEntry { part: k % 3, matrix: k % 3, i: k % 6, j: (k + 2) % 6 }).collect();
        let parts: Vec<String> = ["v1", "v2", "payload"].iter().map(|p| p.to_string()).collect();
        let mut kinds: Vec<Dispersion> = [HydroPer::Coefficient, HydroPer::Part, HydroPer::Shared]
            .into_iter()
            .map(|per| Dispersion::Hydrodynamics { relative: 0.2, per, entries: entries.clone(), parts: parts.clone() })
            .collect();
        for k in 0..8u8 {
            kinds.push(Dispersion::Seeds { navigation: k & 1 != 0, communication: k & 2 != 0, waves: k & 4 != 0 });
        }
        kinds.push(Dispersion::Payload { mass: 0.1, cg_offset: [0.0, 0.02, 0.01] });
        kinds.push(Dispersion::Current { speed: [0.0, 0.3], direction_deg: [0.0, 360.0] });
        kinds.push(Dispersion::InitialState {
            half_range: [0.1, 0.0, 0.2, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        });
        kinds.push(Dispersion::Payload { mass: 0.0, cg_offset: [0.0; 3] });
        let thrusters: Vec<String> = ["a.t0", "a.t1", "b.t0"].iter().map(|t| t.to_string()).collect();
        kinds.push(Dispersion::ThrusterFailure { time: [1.0, 5.0], thrusters: thrusters.clone() });
        kinds.push(Dispersion::ThrusterGain { loss: 0.3, thrusters });
        use toml::Value;
        let choices = [
            vec![Value::Integer(1), Value::Integer(3)],
            vec![Value::Integer(1), Value::Float(2.5)],
            vec![Value::String("constrained".into()), Value::String("pseudo_inverse".into())],
            // a word that reads as a number is still a word
            vec![Value::String("inf".into()), Value::Float(1.0)],
            vec![Value::Boolean(true)],
        ];
        let dists = [Distribution::Uniform { min: 0.0, max: 1.0 }]
            .into_iter()
            .chain(choices.into_iter().map(|values| Distribution::Choice { values }));
        for dist in dists {
            for shared in [false, true] {
                let keys = vec!["simulation.dt".to_string(), "control.tolerance".to_string()];
                kinds.push(Dispersion::Keys { keys, dist: dist.clone(), shared });
            }
        }
        let mut g = SplitMix64::new(5);
        for d in &kinds {
            assert_eq!(d.column_count(), d.columns().len(), "{d:?}");
            assert_eq!(d.column_types().len(), d.columns().len(), "{d:?}");
            for _ in 0..20 {
                let drawn = d.draw(&mut g).unwrap();
                assert_eq!(drawn.len(), d.columns().len(), "{d:?}");
                // each value drawn fits its column's type: a number or an integer a number
                // column, an integer an integer column, anything a text column
                for (v, t) in drawn.iter().zip(d.column_types()) {
                    let own = match v {
                        DrawValue::Number(_) => ColumnType::Number,
                        DrawValue::Integer(_) => ColumnType::Integer,
                        DrawValue::Missing => t,
                        DrawValue::Choice { value, .. } => ColumnType::of_values(std::slice::from_ref(value)),
                    };
                    let fits =
                        own == t || t == ColumnType::Text || (t, own) == (ColumnType::Number, ColumnType::Integer);
                    assert!(fits, "{d:?}: {v:?} in a {t:?} column");
                }
            }
        }
        // and each kind's types, as the campaign file says them
        use ColumnType::{Integer, Number, Text};
        let types = |d: &Dispersion| d.column_types();
        let choice = |values: Vec<Value>| Dispersion::Keys {
            keys: vec!["a".into()],
            dist: Distribution::Choice { values },
            shared: true,
        };
        assert_eq!(types(&choice(vec![Value::Integer(1), Value::Integer(3)])), [Integer]);
        assert_eq!(types(&choice(vec![Value::Integer(1), Value::Float(2.5)])), [Number]);
        assert_eq!(types(&choice(vec![Value::String("inf".into()), Value::Float(1.0)])), [Text]);
        assert_eq!(types(&choice(vec![Value::Boolean(false)])), [Text]);
        let failure = kinds.iter().find(|d| matches!(d, Dispersion::ThrusterFailure { .. })).unwrap();
        assert_eq!(types(failure), [Integer, Number]);
        let seeds = Dispersion::Seeds { navigation: true, communication: false, waves: true };
        assert_eq!(types(&seeds), [Integer, Integer]);
        assert!(types(&kinds[0]).iter().all(|t| *t == Number), "the hydrodynamic factors");
    }
}
