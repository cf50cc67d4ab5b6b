//! Robustness to model uncertainty (the paper's requirement 3): the same scenario, controller
//! unchanged, on plants whose hydrodynamic coefficients and payload mass are perturbed.
//!
//! The study runs the four corners of the uncertainty box (all coefficients at `1 +- hydro`,
//! payload mass at `1 +- mass`) and `random` draws in which every coefficient of every part gets
//! its own factor ([`crate::model::perturbation`]), seeded `seed, seed + 1, ...`. Runs are
//! independent and go in parallel (rayon); results do not depend on the thread order.

use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;

use crate::error::Result;
use crate::model::perturbation::Perturbation;
use crate::scenario::Scenario;
use crate::sim::run::{RunOptions, run_scenario};

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyConfig {
    /// Relative half-range of the hydrodynamic coefficients (0.2 = +-20%).
    pub hydro: f64,
    /// Relative half-range of the payload mass (0.1 = +-10%).
    pub mass: f64,
    /// Number of random draws (besides the 4 corners).
    pub random: usize,
    /// First seed.
    pub seed: u64,
}

/// One perturbed run.
#[derive(Debug, Clone, Serialize)]
pub struct StudyRun {
    /// `corner +hydro +mass` or `random seed N`.
    pub label: String,
    /// The perturbation.
    pub perturbation: String,
    /// All three requirements met.
    pub pass: bool,
    /// The run's `requirements` object.
    pub requirements: Value,
}

/// Result of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResult {
    /// Settings.
    pub hydro: f64,
    /// Settings.
    pub mass: f64,
    /// Runs.
    pub runs: Vec<StudyRun>,
    /// Number of runs meeting every requirement.
    pub passed: usize,
    /// Worst `max_abs_error / tolerance` over all runs, per moving axis.
    pub worst_tolerance_use: Value,
    /// Worst connection utilisation over all runs.
    pub worst_connection_utilisation: f64,
    /// Worst |roll| and |pitch|, deg.
    pub worst_attitude_deg: f64,
}

/// The perturbations of a study, with labels.
pub fn perturbations(c: &StudyConfig) -> Vec<(String, Perturbation)> {
    let mut v = Vec::new();
    for (hs, ms) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        v.push((
            format!("corner hydro {:+.0}% mass {:+.0}%", hs * c.hydro * 100.0, ms * c.mass * 100.0),
            Perturbation::Uniform { hydro_factor: 1.0 + hs * c.hydro, mass_factor: 1.0 + ms * c.mass },
        ));
    }
    for k in 0..c.random {
        let seed = c.seed + k as u64;
        v.push((format!("random seed {seed}"), Perturbation::Random { seed, hydro: c.hydro, mass: c.mass }));
    }
    v
}

/// Run the study; `on_done` is called after each run (for a progress bar).
pub fn robustness_study(s: &Scenario, c: &StudyConfig, on_done: &(dyn Fn() + Sync)) -> Result<StudyResult> {
    let list = perturbations(c);
    let runs: Vec<Result<StudyRun>> = list
        .par_iter()
        .map(|(label, p)| {
            let out = run_scenario(s, &RunOptions { perturbation: Some(*p), allow_infeasible: true })?;
            on_done();
            Ok(StudyRun {
                label: label.clone(),
                perturbation: format!("{p:?}"),
                pass: out.requirements_pass.unwrap_or(false),
                requirements: out.summary.get("requirements").cloned().unwrap_or(Value::Null),
            })
        })
        .collect();
    let runs: Vec<StudyRun> = runs.into_iter().collect::<Result<_>>()?;
    let mut worst = serde_json::Map::new();
    let mut worst_conn: f64 = 0.0;
    let mut worst_att: f64 = 0.0;
    for r in &runs {
        if let Some(t) = r.requirements.get("tracking_within_5pct").and_then(|v| v.as_object()) {
            for (axis, a) in t {
                if let (Some(e), Some(tol)) =
                    (a.get("max_abs_error").and_then(|x| x.as_f64()), a.get("tolerance").and_then(|x| x.as_f64()))
                {
                    let u = e / tol;
                    let cur = worst.get(axis).and_then(|x| x.as_f64()).unwrap_or(0.0);
                    worst.insert(axis.clone(), serde_json::json!(cur.max(u)));
                }
            }
        }
        if let Some(cm) = r.requirements.get("connection_intact").and_then(|v| v.as_object()) {
            for a in cm.values() {
                worst_conn = worst_conn.max(a.get("utilisation").and_then(|x| x.as_f64()).unwrap_or(0.0));
            }
        }
        if let Some(a) = r.requirements.get("attitude_stable") {
            for k in ["max_abs_roll_deg", "max_abs_pitch_deg"] {
                worst_att = worst_att.max(a.get(k).and_then(|x| x.as_f64()).unwrap_or(0.0));
            }
        }
    }
    let passed = runs.iter().filter(|r| r.pass).count();
    Ok(StudyResult {
        hydro: c.hydro,
        mass: c.mass,
        runs,
        passed,
        worst_tolerance_use: Value::Object(worst),
        worst_connection_utilisation: worst_conn,
        worst_attitude_deg: worst_att,
    })
}
