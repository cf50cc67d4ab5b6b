//! Robustness to model uncertainty (the paper's requirement 3): the same scenario, controller
//! unchanged, on plants whose hydrodynamic coefficients and payload mass are perturbed.
//!
//! The study runs the four corners of the uncertainty box (all coefficients at `1 +- hydro`,
//! payload mass at `1 +- mass`) and `random` draws in which every coefficient of every part gets
//! its own factor ([`crate::model::perturbation`]), seeded `seed, seed + 1, ...`. Runs are
//! independent and go in parallel (rayon); results do not depend on the thread order.

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::Requirements;
use crate::app::run::{RunOptions, run_scenario};
use crate::base::error::{Error, Result};
use crate::model::perturbation::Perturbation;
use crate::record::NoRecorder;
use crate::scenario::Scenario;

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
    pub perturbation: Perturbation,
    /// All three requirements met.
    pub pass: bool,
    /// The run's requirements.
    pub requirements: Requirements,
}

/// Result of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResult {
    /// Program version, build commit, input hashes, overrides and the time of the study.
    pub provenance: crate::app::provenance::Provenance,
    /// Relative half-range of the hydrodynamic coefficients.
    pub hydro: f64,
    /// Relative half-range of the payload mass.
    pub mass: f64,
    /// Every run of the study, corners first, in the order of [`perturbations`].
    pub runs: Vec<StudyRun>,
    /// Number of runs meeting every requirement.
    pub passed: usize,
    /// Worst `judged_max_error / tolerance` over all runs, per tracked axis ([`crate::base::dof::Axis`]
    /// order: x, y, z, psi).
    pub worst_tolerance_use: [f64; 4],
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
    if s.closed_loop().is_none() {
        return Err(Error::Refused(format!("scenario `{}` is not closed-loop (control.mode)", s.name)));
    }
    let list = perturbations(c);
    let runs: Vec<Result<StudyRun>> = list
        .par_iter()
        .map(|(label, p)| {
            let out = run_scenario(s, &RunOptions { perturbation: Some(*p), allow_infeasible: true }, &mut NoRecorder)?;
            on_done();
            let cl =
                out.closed_loop.ok_or_else(|| Error::Refused("a robustness run gave no closed-loop result".into()))?;
            Ok(StudyRun {
                label: label.clone(),
                perturbation: *p,
                pass: cl.all_requirements_met,
                requirements: cl.requirements,
            })
        })
        .collect();
    let runs: Vec<StudyRun> = runs.into_iter().collect::<Result<_>>()?;
    let mut worst = [0.0f64; 4];
    let mut worst_conn: f64 = 0.0;
    let mut worst_att: f64 = 0.0;
    for r in &runs {
        for (w, a) in worst.iter_mut().zip(&r.requirements.tracking_within_tolerance.axes) {
            *w = w.max(a.judged_max_error / a.tolerance);
        }
        for c in &r.requirements.connection_intact.connections {
            worst_conn = worst_conn.max(c.utilisation.unwrap_or(0.0));
        }
        let a = &r.requirements.attitude_stable;
        worst_att = worst_att.max(a.max_abs_roll_deg).max(a.max_abs_pitch_deg);
    }
    let passed = runs.iter().filter(|r| r.pass).count();
    Ok(StudyResult {
        provenance: crate::app::provenance::Provenance::for_scenario(s),
        hydro: c.hydro,
        mass: c.mass,
        runs,
        passed,
        worst_tolerance_use: worst,
        worst_connection_utilisation: worst_conn,
        worst_attitude_deg: worst_att,
    })
}
