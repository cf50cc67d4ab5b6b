//! A checked campaign: the campaign file read, every dispersion and sweep value tried on the
//! base scenario once (so an unknown key path or a value the scenario refuses is an error with
//! the campaign file and key before anything runs), and the draws of any run on demand.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::app::campaign::dispersion::{Dispersion, HydroEntry, HydroPer, RunChanges};
use crate::app::campaign::distribution::{Distribution, DrawValue};
use crate::app::campaign::file::{CampaignFile, DispersionFile, DistKind, HydroPerFile};
use crate::app::campaign::stream::run_stream;
use crate::base::error::{ConfigError, Error, MAX_CONFIG_BYTES, Result, read_input};
use crate::model::part::PartKind;
use crate::propulsion::{Propulsion, ThrusterFailure};
use crate::scenario::{Body, HeldFiles, Overrides, Scenario};

/// Most runs per grid point.
pub const MAX_RUNS: u64 = 1_000_000_000;

/// Most grid points of a sweep.
pub const MAX_GRID_POINTS: u64 = 1_000_000;

/// One axis of a grid sweep: a key and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The key path (as `--set`).
    pub key: String,
    /// Its values (TOML).
    pub values: Vec<toml::Value>,
}

/// What is kept besides `runs.csv`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RecordSettings {
    /// Keep the decimated tracking-error series of every `series_every`-th run (0: none).
    pub series_every: u64,
    /// And of the first `series_failures` failing runs (of each shard).
    pub series_failures: u64,
    /// Samples (time bins) per series and in the envelope.
    pub series_samples: usize,
    /// Worst runs listed in `campaign.json`.
    pub worst: usize,
}

/// Adaptive stop: end the campaign once the 95% interval on P(all requirements met) is
/// narrower than `width`, checked after every `every` runs (in index order) from `min_runs` on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StopRule {
    /// Target width of the two-sided 95% Clopper-Pearson interval.
    pub width: f64,
    /// Fewest runs before stopping.
    pub min_runs: u64,
    /// Check after every this many runs.
    pub every: u64,
}

/// A campaign ready to run.
#[derive(Debug, Clone)]
pub struct CampaignSpec {
    /// Display name (the file's `name`, else its stem).
    pub name: String,
    /// Free description.
    pub description: Option<String>,
    /// The campaign file as given.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
    /// The base scenario's path (relative paths in the file are relative to the campaign file).
    pub scenario_path: PathBuf,
    /// The base scenario as built without any draw.
    pub base: Scenario,
    /// Monte Carlo runs per grid point.
    pub runs: u64,
    /// Seed of every draw.
    pub seed: u64,
    /// The dispersions, in file order: key dispersions first, then the families.
    pub dispersions: Vec<Dispersion>,
    /// The sweep axes (the grid is their full product, the last axis fastest).
    pub sweeps: Vec<Sweep>,
    /// What is kept.
    pub record: RecordSettings,
    /// Adaptive stop.
    pub stop: Option<StopRule>,
    /// SHA-256 over the campaign file's text and the held files' (the scenario, its parameter
    /// file and that one's imports, in the order read).
    pub inputs_sha256: String,
    /// The scenario's files (the scenario, its parameter file and that one's imports), read
    /// once when the base scenario was checked: every run builds its scenario from these texts,
    /// which `inputs_sha256` hashes, whatever happens to the files while the campaign runs.
    pub held: Arc<HeldFiles>,
}

/// Where an index falls: its grid point and its Monte Carlo run within the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunIndex {
    /// Index in the campaign, `grid_point * runs + mc`.
    pub index: u64,
    /// Grid point.
    pub grid_point: u64,
    /// Monte Carlo run within its grid point: the counter of the draws' stream.
    pub mc: u64,
}

impl CampaignSpec {
    /// Read and check a campaign file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = read_input(path, MAX_CONFIG_BYTES)
            .map_err(|e| ConfigError::new(path, "", format!("cannot read the file: {e}")))?;
        Self::from_text(path, &text)
    }

    /// Check the text of a campaign file read from `path` (relative paths are relative to it).
    pub fn from_text(path: &Path, text: &str) -> Result<Self> {
        let err = |key: &str, reason: String| Error::from(ConfigError::new(path, key, reason));
        let raw: CampaignFile = toml::from_str(text).map_err(|e| crate::scenario::check::toml_error(path, text, &e))?;
        let name = raw.name.clone().unwrap_or_else(|| {
            path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "campaign".into())
        });
        if name.is_empty()
            || name.chars().count() > 64
            || !name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
        {
            return Err(err(
                "name",
                format!("`{}` must be 1 to 64 characters of [A-Za-z0-9_.-]", crate::base::message::shorten(&name)),
            ));
        }
        if raw.runs < 1 || raw.runs as u64 > MAX_RUNS {
            return Err(err("runs", format!("must be from 1 to {MAX_RUNS}, got {}", raw.runs)));
        }
        let dir = path.parent().unwrap_or(Path::new(""));
        let scenario_path = dir.join(&raw.scenario);
        let held = Arc::new(HeldFiles::new());
        let base = crate::scenario::load_held(&scenario_path, &Overrides::default(), &held)
            .map_err(|e| err("scenario", format!("the base scenario `{}`: {e}", scenario_path.display())))?;
        if base.closed_loop().is_none() {
            return Err(err(
                "scenario",
                format!(
                    "`{}` is not closed-loop (control.mode): a campaign judges requirements",
                    scenario_path.display()
                ),
            ));
        }
        let mut dispersions = Vec::new();
        for (j, d) in raw.dispersions.iter().enumerate() {
            dispersions.push(key_dispersion(d).map_err(|(k, r)| err(&format!("dispersions[{j}]{k}"), r))?);
        }
        families(&raw, &base, &mut dispersions).map_err(|(k, r)| err(&k, r))?;
        let mut sweeps = Vec::new();
        let mut points: u64 = 1;
        for (j, s) in raw.sweep.iter().enumerate() {
            if s.values.is_empty() {
                return Err(err(&format!("sweep[{j}].values"), "a sweep needs at least one value".into()));
            }
            check_key_syntax(&s.key).map_err(|r| err(&format!("sweep[{j}].key"), r))?;
            points = points.saturating_mul(s.values.len() as u64);
            sweeps.push(super::spec::Sweep { key: s.key.clone(), values: s.values.clone() });
        }
        if points > MAX_GRID_POINTS {
            return Err(err("sweep", format!("{points} grid points, at most {MAX_GRID_POINTS}")));
        }
        if points.saturating_mul(raw.runs as u64) > MAX_RUNS {
            return Err(err("runs", format!("{} runs x {points} grid points exceeds {MAX_RUNS}", raw.runs)));
        }
        let r = &raw.record;
        for (k, v) in [("series_every", r.series_every), ("series_failures", r.series_failures), ("worst", r.worst)] {
            if v < 0 {
                return Err(err(&format!("record.{k}"), format!("must be >= 0, got {v}")));
            }
        }
        if !(2..=100_000).contains(&r.series_samples) {
            return Err(err("record.series_samples", format!("must be from 2 to 100000, got {}", r.series_samples)));
        }
        let record = RecordSettings {
            series_every: r.series_every as u64,
            series_failures: r.series_failures as u64,
            series_samples: r.series_samples as usize,
            worst: r.worst as usize,
        };
        let stop = match &raw.stop {
            None => None,
            Some(s) => {
                if !(s.width.is_finite() && s.width > 0.0 && s.width < 1.0) {
                    return Err(err("stop.width", format!("must be in (0, 1), got {}", s.width)));
                }
                if s.min_runs < 1 || s.every < 1 {
                    return Err(err(
                        "stop",
                        format!("min_runs and every must be >= 1, got {} and {}", s.min_runs, s.every),
                    ));
                }
                if !sweeps.is_empty() {
                    return Err(err("stop", "an adaptive stop is for a Monte Carlo campaign without a sweep".into()));
                }
                Some(StopRule { width: s.width, min_runs: s.min_runs as u64, every: s.every as u64 })
            }
        };
        // the campaign file, then every file its runs build from, as held: the scenario, its
        // parameter file and that one's imports, in the order read
        let mut hashed = text.as_bytes().to_vec();
        held.each(|_, t| hashed.extend_from_slice(t.as_bytes()));
        let spec = Self {
            name,
            description: raw.description.clone(),
            file: path.to_path_buf(),
            text: text.to_string(),
            scenario_path,
            base,
            runs: raw.runs as u64,
            seed: raw.seed,
            dispersions,
            sweeps,
            record,
            stop,
            inputs_sha256: crate::app::provenance::sha256_hex(&hashed),
            held,
        };
        spec.check_against_scenario()?;
        Ok(spec)
    }

    /// Number of grid points (1 without a sweep).
    pub fn grid_points(&self) -> u64 {
        self.sweeps.iter().map(|s| s.values.len() as u64).product()
    }

    /// Number of runs of the whole campaign: grid points x runs.
    pub fn total_runs(&self) -> u64 {
        self.grid_points() * self.runs
    }

    /// Where `index` falls.
    pub fn run_index(&self, index: u64) -> RunIndex {
        RunIndex { index, grid_point: index / self.runs, mc: index % self.runs }
    }

    /// The sweep values of grid point `g` (one per sweep axis; the last axis fastest).
    pub fn grid_values(&self, g: u64) -> Vec<&toml::Value> {
        let mut rest = g;
        let mut out = vec![None; self.sweeps.len()];
        for (k, s) in self.sweeps.iter().enumerate().rev() {
            let n = s.values.len() as u64;
            out[k] = Some(&s.values[(rest % n) as usize]);
            rest /= n;
        }
        out.into_iter().flatten().collect()
    }

    /// The `runs.csv` columns of the draws: the sweep keys, then each dispersion's columns.
    pub fn draw_columns(&self) -> Vec<String> {
        let mut v: Vec<String> = self.sweeps.iter().map(|s| s.key.clone()).collect();
        for d in &self.dispersions {
            v.extend(d.columns());
        }
        v
    }

    /// The type of each of [`Self::draw_columns`].
    pub fn draw_column_types(&self) -> Vec<crate::app::campaign::distribution::ColumnType> {
        use crate::app::campaign::distribution::ColumnType;
        let mut v: Vec<ColumnType> = self.sweeps.iter().map(|s| ColumnType::of_values(&s.values)).collect();
        for d in &self.dispersions {
            v.extend(d.column_types());
        }
        v
    }

    /// How many columns [`Self::draw_columns`] has (without forming their names).
    pub fn draw_column_count(&self) -> usize {
        self.sweeps.len() + self.dispersions.iter().map(Dispersion::column_count).sum::<usize>()
    }

    /// The draws of Monte Carlo run `mc` (identical at every grid point: common random
    /// numbers), per dispersion. Dispersion `j` draws from the stream `(seed, mc, j)`.
    pub fn draws(&self, mc: u64) -> std::result::Result<Vec<Vec<DrawValue>>, String> {
        self.dispersions.iter().enumerate().map(|(j, d)| d.draw(&mut run_stream(self.seed, mc, j as u64))).collect()
    }

    /// The changes of run `at` (its grid point's sweep values and its draws).
    pub fn changes(&self, at: RunIndex, draws: &[Vec<DrawValue>]) -> RunChanges {
        let mut c = RunChanges::default();
        for (s, v) in self.sweeps.iter().zip(self.grid_values(at.grid_point)) {
            c.overrides.push(format!("{}={v}", s.key));
        }
        for (d, v) in self.dispersions.iter().zip(draws) {
            d.apply(v, &mut c);
        }
        c
    }

    /// The scenario of run `at` with `draws`: the base scenario file with the overrides, then
    /// the plant, failure, thruster and initial-state changes.
    pub fn scenario_for(&self, at: RunIndex, draws: &[Vec<DrawValue>]) -> Result<Scenario> {
        self.dispersed(&self.changes(at, draws))
    }

    /// The base scenario with `c` applied, built from the held files.
    fn dispersed(&self, c: &RunChanges) -> Result<Scenario> {
        with_changes(c, |o| crate::scenario::load_held(&self.scenario_path, o, &self.held))
    }

    /// Try every dispersion (alone, at a probe value) and every sweep value on the base scenario,
    /// then all of them together: an error names the campaign file and the key at fault.
    fn check_against_scenario(&self) -> Result<()> {
        let at = RunIndex { index: 0, grid_point: 0, mc: 0 };
        // the scenario's message says `(set by --set KEY)`: here the campaign file set it
        let in_file = |key: String, e: Error| {
            Error::from(ConfigError::new(
                &self.file,
                key,
                e.to_string().replace("(set by --set ", "(set by the campaign: "),
            ))
        };
        for (j, d) in self.dispersions.iter().enumerate() {
            let mut c = RunChanges::default();
            d.apply(&d.probe(), &mut c);
            self.dispersed(&c).map_err(|e| in_file(d.file_key(self.key_index(j)), e))?;
        }
        for (j, s) in self.sweeps.iter().enumerate() {
            for (k, v) in s.values.iter().enumerate() {
                let c = RunChanges { overrides: vec![format!("{}={v}", s.key)], ..Default::default() };
                self.dispersed(&c).map_err(|e| in_file(format!("sweep[{j}].values[{k}]"), e))?;
            }
        }
        let draws = self.draws(0).map_err(|r| in_file("dispersions".into(), Error::Refused(r)))?;
        self.scenario_for(at, &draws).map_err(|e| in_file("dispersions".into(), e))?;
        Ok(())
    }

    /// The index of dispersion `j` among the key dispersions (their file key is `dispersions[i]`).
    fn key_index(&self, j: usize) -> usize {
        self.dispersions[..j].iter().filter(|d| matches!(d, Dispersion::Keys { .. })).count()
    }
}

/// The scenario at `path` with `c` applied (its files read from disk now; a campaign's runs read
/// the texts its check held, [`CampaignSpec::scenario_for`]).
pub fn dispersed_scenario(path: &Path, c: &RunChanges) -> Result<Scenario> {
    with_changes(c, |o| crate::scenario::load_with(path, o))
}

/// The scenario `load` builds with `c`'s overrides, with `c`'s other changes applied.
fn with_changes(
    c: &RunChanges,
    load: impl FnOnce(&Overrides) -> std::result::Result<Scenario, ConfigError>,
) -> Result<Scenario> {
    let o = Overrides::parse(&c.overrides)?;
    let mut s = load(&o)?;
    apply_built_changes(&mut s, c)?;
    Ok(s)
}

/// Apply the changes of `c` that act on a built scenario (everything but the overrides): the
/// thruster failure, the initial-state offsets, the thruster gains and the plant's parts.
pub fn apply_built_changes(s: &mut Scenario, c: &RunChanges) -> Result<()> {
    if let Some((k, time)) = c.failure {
        s.allocation.failures.push(ThrusterFailure { thruster: k, time });
    }
    for (i, d) in c.initial.iter().enumerate() {
        s.initial[i] += d;
    }
    if !c.gains.is_empty() {
        let fleet =
            s.fleet.as_mut().ok_or_else(|| Error::Refused("thruster_gain: the scenario has no thrusters".into()))?;
        let mut th = fleet.propulsion.thrusters().to_vec();
        for &(k, f) in &c.gains {
            if let Some(t) = th.get_mut(k) {
                t.model.loss_forward *= f;
                t.model.loss_reverse *= f;
            }
        }
        fleet.propulsion = Propulsion::new(th).map_err(|e| Error::Model(format!("thruster_gain: {e}")))?;
    }
    if !c.hydro.is_empty() || c.payload_mass.is_some() || c.payload_cg != [0.0; 3] {
        let Body::Composed { body, .. } = &s.body else {
            return Err(Error::Refused("hydrodynamics and payload families need a composed body".into()));
        };
        let mut parts = body.parts.clone();
        for (e, f) in &c.hydro {
            if let Some(p) = parts.get_mut(e.part) {
                let m = match e.matrix {
                    0 => &mut p.hydro.added_mass,
                    1 => &mut p.hydro.linear_damping,
                    _ => &mut p.hydro.quadratic_damping,
                };
                m[(e.i, e.j)] *= f;
                if e.i != e.j {
                    m[(e.j, e.i)] *= f;
                }
            }
        }
        for p in parts.iter_mut().filter(|p| p.kind == PartKind::Payload) {
            if let Some(f) = c.payload_mass {
                p.mass *= f;
                p.inertia_cg *= f;
                p.weight *= f;
            }
            for k in 0..3 {
                p.cg[k] += c.payload_cg[k];
            }
        }
        s.plant_parts = Some(parts);
    }
    Ok(())
}

/// A key path is checked by the override parser (the scenario then checks that it exists).
fn check_key_syntax(key: &str) -> std::result::Result<(), String> {
    Overrides::parse(&[format!("{key}=0")]).map(|_| ()).map_err(|e| e.reason)
}

fn key_dispersion(d: &DispersionFile) -> std::result::Result<Dispersion, (String, String)> {
    let keys = match (&d.key, &d.keys) {
        (Some(k), None) => vec![k.clone()],
        (None, Some(ks)) if !ks.is_empty() => ks.clone(),
        (None, Some(_)) => return Err((".keys".into(), "an empty list".into())),
        (Some(_), Some(_)) => return Err((".key".into(), "give `key` or `keys`, not both".into())),
        (None, None) => return Err((".key".into(), "missing: the key path to disperse (or `keys`)".into())),
    };
    for (k, key) in keys.iter().enumerate() {
        let at = if d.key.is_some() { ".key".to_string() } else { format!(".keys[{k}]") };
        check_key_syntax(key).map_err(|r| (at, r))?;
    }
    let need = |v: Option<f64>, k: &str| {
        v.ok_or_else(|| (format!(".{k}"), format!("missing: a {:?} distribution needs `{k}`", d.dist)))
    };
    let unused = |names: &[(&str, bool)]| -> std::result::Result<(), (String, String)> {
        for (k, present) in names {
            if *present {
                return Err((
                    format!(".{k}"),
                    format!("not a parameter of this distribution ({:?})", d.dist).to_lowercase(),
                ));
            }
        }
        Ok(())
    };
    let dist = match d.dist {
        DistKind::Uniform => {
            unused(&[("mean", d.mean.is_some()), ("std", d.std.is_some()), ("values", d.values.is_some())])?;
            Distribution::Uniform { min: need(d.min, "min")?, max: need(d.max, "max")? }
        }
        DistKind::LogUniform => {
            unused(&[("mean", d.mean.is_some()), ("std", d.std.is_some()), ("values", d.values.is_some())])?;
            Distribution::LogUniform { min: need(d.min, "min")?, max: need(d.max, "max")? }
        }
        DistKind::Normal => {
            unused(&[("values", d.values.is_some())])?;
            Distribution::Normal {
                mean: need(d.mean, "mean")?,
                std: need(d.std, "std")?,
                min: d.min.unwrap_or(f64::NEG_INFINITY),
                max: d.max.unwrap_or(f64::INFINITY),
            }
        }
        DistKind::Choice => {
            unused(&[
                ("min", d.min.is_some()),
                ("max", d.max.is_some()),
                ("mean", d.mean.is_some()),
                ("std", d.std.is_some()),
            ])?;
            Distribution::Choice {
                values: d
                    .values
                    .clone()
                    .ok_or_else(|| (".values".to_string(), "missing: a choice needs `values`".to_string()))?,
            }
        }
    };
    if let Some((k, r)) = dist.problem() {
        return Err((format!(".{k}"), r));
    }
    if d.shared && keys.len() < 2 {
        return Err((".shared".into(), "`shared` needs several `keys`".into()));
    }
    Ok(Dispersion::Keys { keys, dist, shared: d.shared })
}

fn families(
    raw: &CampaignFile,
    base: &Scenario,
    out: &mut Vec<Dispersion>,
) -> std::result::Result<(), (String, String)> {
    let f = &raw.families;
    let fraction = |key: &str, v: f64, upper: f64| -> std::result::Result<f64, (String, String)> {
        if v.is_finite() && (0.0..upper).contains(&v) {
            Ok(v)
        } else {
            Err((key.to_string(), format!("must be in [0, {upper}), got {v}")))
        }
    };
    let range = |key: &str, r: [f64; 2], lo: f64| -> std::result::Result<[f64; 2], (String, String)> {
        if !(r[0].is_finite() && r[1].is_finite()) {
            Err((key.to_string(), format!("must be finite, got {r:?}")))
        } else if r[0] > r[1] {
            Err((key.to_string(), format!("min = {} is above max = {}", r[0], r[1])))
        } else if r[0] < lo {
            Err((key.to_string(), format!("must be >= {lo}, got {}", r[0])))
        } else {
            Ok(r)
        }
    };
    let composed_parts = || match &base.body {
        Body::Composed { body, .. } => Ok(&body.parts),
        Body::Explicit(_) => Err((
            "families".to_string(),
            "the base scenario's body is explicit: the plant families need a composed body".to_string(),
        )),
    };
    if let Some(h) = &f.hydrodynamics {
        let relative = fraction("families.hydrodynamics.relative", h.relative, 1.0)?;
        let parts = composed_parts()?;
        let entries = hydro_entries(parts);
        let per = match h.per {
            HydroPerFile::Coefficient => HydroPer::Coefficient,
            HydroPerFile::Part => HydroPer::Part,
            HydroPerFile::Shared => HydroPer::Shared,
        };
        out.push(Dispersion::Hydrodynamics {
            relative,
            per,
            entries,
            parts: parts.iter().map(|p| p.name.clone()).collect(),
        });
    }
    if let Some(p) = &f.payload {
        let mass = fraction("families.payload.mass", p.mass, 1.0)?;
        for (k, c) in p.cg_offset.iter().enumerate() {
            if !(c.is_finite() && *c >= 0.0 && *c <= 10.0) {
                return Err((
                    format!("families.payload.cg_offset[{k}]"),
                    format!("a half-range in [0, 10] m, got {c}"),
                ));
            }
        }
        if !composed_parts()?.iter().any(|p| p.kind == PartKind::Payload) {
            return Err(("families.payload".into(), "the base scenario has no payload part".into()));
        }
        out.push(Dispersion::Payload { mass, cg_offset: p.cg_offset });
    }
    if let Some(c) = &f.current {
        let speed = range("families.current.speed", c.speed, 0.0)?;
        if speed[1] > 5.0 {
            return Err(("families.current.speed".into(), format!("at most 5 m/s, got {}", speed[1])));
        }
        let direction_deg = range("families.current.direction_deg", c.direction_deg, -720.0)?;
        out.push(Dispersion::Current { speed, direction_deg });
    }
    let thrusters = || {
        base.propulsion()
            .map(|p| p.names())
            .ok_or_else(|| ("families".to_string(), "the base scenario has no thrusters".to_string()))
    };
    if let Some(t) = &f.thruster_failure {
        let time = range("families.thruster_failure.time", t.time, 0.0)?;
        if time[1] > base.duration {
            return Err((
                "families.thruster_failure.time".into(),
                format!("beyond the scenario's duration {} s: {}", base.duration, time[1]),
            ));
        }
        out.push(Dispersion::ThrusterFailure { time, thrusters: thrusters()? });
    }
    if let Some(g) = &f.thruster_gain {
        let loss = fraction("families.thruster_gain.loss", g.loss, 1.0)?;
        out.push(Dispersion::ThrusterGain { loss, thrusters: thrusters()? });
    }
    if let Some(s) = &f.initial_state {
        let mut half_range = [0.0; 12];
        for (k, v) in s.eta.iter().chain(&s.nu).enumerate() {
            if !(v.is_finite() && *v >= 0.0) {
                let key = if k < 6 {
                    format!("families.initial_state.eta[{k}]")
                } else {
                    format!("families.initial_state.nu[{}]", k - 6)
                };
                return Err((key, format!("a half-range >= 0, got {v}")));
            }
            half_range[k] = *v;
        }
        out.push(Dispersion::InitialState { half_range });
    }
    if let Some(s) = &f.seeds {
        if !(s.navigation || s.communication || s.waves) {
            return Err((
                "families.seeds".into(),
                "turns on nothing: set navigation, communication or waves to true".into(),
            ));
        }
        out.push(Dispersion::Seeds { navigation: s.navigation, communication: s.communication, waves: s.waves });
    }
    Ok(())
}

/// The nonzero hydrodynamic coefficients of `parts` (upper triangles of `M_A`, `D_L`, `D_Q`,
/// part by part, row by row): the coefficients the hydrodynamic family draws a factor for.
pub fn hydro_entries(parts: &[crate::model::part::Part]) -> Vec<HydroEntry> {
    let mut entries = Vec::new();
    for (p, part) in parts.iter().enumerate() {
        for (m, mat) in
            [&part.hydro.added_mass, &part.hydro.linear_damping, &part.hydro.quadratic_damping].iter().enumerate()
        {
            for i in 0..6 {
                for j in i..6 {
                    if mat[(i, j)] != 0.0 {
                        entries.push(HydroEntry { part: p, matrix: m, i, j });
                    }
                }
            }
        }
    }
    entries
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A campaign on a copy of `three-vehicles-box` (its parameter file imports `minerva.toml`).
    fn campaign_on_copies(dir: &Path) -> PathBuf {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for f in ["scenarios/three-vehicles-box.toml", "params/three-minerva-box.toml", "params/minerva.toml"] {
            std::fs::create_dir_all(dir.join(f).parent().unwrap()).unwrap();
            std::fs::copy(root.join(f), dir.join(f)).unwrap();
        }
        let c = dir.join("campaigns/c.toml");
        std::fs::create_dir_all(c.parent().unwrap()).unwrap();
        std::fs::write(
            &c,
            "scenario = \"../scenarios/three-vehicles-box.toml\"\nruns = 2\nseed = 3\n\
             [families.payload]\nmass = 0.1\n",
        )
        .unwrap();
        c
    }

    #[test]
    fn the_runs_build_from_the_texts_read_when_the_campaign_was_checked_and_the_hash_covers_the_imports() {
        let t = tempfile::tempdir().unwrap();
        let c = campaign_on_copies(t.path());
        let spec = CampaignSpec::load(&c).unwrap();
        let dir = c.parent().unwrap();
        let (scenario, params, import) = (
            dir.join("../scenarios/three-vehicles-box.toml"),
            dir.join("../scenarios/../params/three-minerva-box.toml"),
            dir.join("../scenarios/../params/minerva.toml"),
        );
        assert_eq!(spec.held.paths(), vec![scenario.clone(), params.clone(), import.clone()]);
        let mut hashed = std::fs::read(&c).unwrap();
        for f in [&scenario, &params, &import] {
            hashed.extend(std::fs::read(f).unwrap());
        }
        assert_eq!(spec.inputs_sha256, crate::app::provenance::sha256_hex(&hashed));

        let at = RunIndex { index: 1, grid_point: 0, mc: 1 };
        let draws = spec.draws(1).unwrap();
        let before = spec.scenario_for(at, &draws).unwrap();
        // the imported vehicle model's mass edited while the campaign runs
        let text = std::fs::read_to_string(&import).unwrap();
        let edited = text.replacen("mass = { value = 460.0,", "mass = { value = 500.0,", 1);
        assert_ne!(edited, text);
        std::fs::write(&import, edited).unwrap();
        let after = spec.scenario_for(at, &draws).unwrap();
        let mass = |s: &Scenario| s.body.model().mass_matrix()[(0, 0)];
        assert_eq!(mass(&after).to_bits(), mass(&before).to_bits());
        // read from disk now, the same run would have the edited vehicle: the holding is what
        // kept it, and a campaign checked now hashes the edit
        let changes = spec.changes(at, &draws);
        let fresh = dispersed_scenario(&spec.scenario_path, &changes).unwrap();
        assert!(mass(&fresh) > mass(&before) + 100.0, "{} {}", mass(&fresh), mass(&before));
        assert_ne!(CampaignSpec::load(&c).unwrap().inputs_sha256, spec.inputs_sha256);
    }
}
