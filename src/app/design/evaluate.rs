//! One candidate (N vehicles in one arrangement): its generated scenario, the mission's demand
//! against the attainable wrench intact and with each single thruster failed, and the
//! quasi-static load in every arm, judged against the design's margins.
//!
//! The demand is the existing pre-run check ([`crate::app::feasibility`]: `M a + C v + D v + g`
//! along the mission with the current, each DOF against its attainable range, the whole demand
//! through the constrained allocation). A failed thruster's column gets the limits `[0, 0]`
//! (its attainable range by [`crate::propulsion::attainable::attainable`]) and the constrained
//! allocation is told of it from `t = 0`; these sweeps sample the mission every
//! `max(dt, duration / FAILURE_SAMPLES)`. The arm loads: at every feasibility sample the demand
//! is allocated, the plant's part wrenches under that thrust are computed exactly as a run's
//! connection columns are ([`crate::model::connection`] via the plant's detail buffers), and each
//! arm's `|F|/F_r + |M|/M_r` is taken at its payload-side root and its vehicle-side joint.

use std::path::{Path, PathBuf};

use crate::analysis::feasibility::{MissionFeasibility, desired_motion, mission_feasibility};
use crate::analysis::metrics::interaction;
use crate::app::design::gains::{AxisGains, axis_gains};
use crate::app::design::generate::{PARAMS_NAME, SCENARIO_NAME, params_text, scenario_text};
use crate::app::design::layout::{Placement, place};
use crate::app::design::spec::{Arrangement, DesignSpec};
use crate::app::run::{feasibility_step, nominal_current};
use crate::base::dof::Dof;
use crate::base::error::{ConfigError, Error, Result};
use crate::base::math::{Vector6, Vector12};
use crate::model::composition::{Coupling, compose};
use crate::propulsion::{AllocationMethod, AllocationSettings, PropulsionError, ThrusterFailure};
use crate::scenario::Scenario;

/// Samples of each single-failure sweep over the run.
pub const FAILURE_SAMPLES: f64 = 400.0;

/// One DOF's demand against its capacity.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DofUse {
    /// `X` .. `N` with its name.
    pub dof: String,
    /// Largest demand, N or N m, and its time, s.
    pub demand_max: f64,
    /// Time of `demand_max`, s.
    pub time_of_max: f64,
    /// Most negative demand.
    pub demand_min: f64,
    /// Time of `demand_min`, s.
    pub time_of_min: f64,
    /// Attainable range.
    pub capacity_min: f64,
    /// Attainable range.
    pub capacity_max: f64,
    /// Demand over capacity in its direction (`None`: no capacity in a direction demanded).
    pub utilisation: Option<f64>,
}

/// The mission with one thruster failed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FailureCase {
    /// The failed thruster, `<vehicle>.<thruster>`.
    pub thruster: String,
    /// The most used DOF with it failed.
    pub dof: String,
    /// That DOF's utilisation (`None`: no capacity left in a demanded direction).
    pub utilisation: Option<f64>,
    /// The worst share of the whole demand the allocation could not produce, if any (> 1% and 1 N).
    pub shortfall: Option<f64>,
    /// The largest arm utilisation with it failed (evaluated with redundancy on).
    pub arm_utilisation: Option<f64>,
    /// Feasible with this thruster failed (and, with redundancy on, every arm within its limit).
    pub feasible: bool,
}

/// The peak load of one arm.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ArmPeak {
    /// Connection name.
    pub arm: String,
    /// Largest `|F|/F_r + |M|/M_r`.
    pub utilisation: f64,
    /// `root` (payload side) or `joint` (vehicle side).
    pub end: &'static str,
    /// When, s.
    pub time: f64,
    /// `|F|` then, N.
    pub force: f64,
    /// `|M|` then, N m.
    pub moment: f64,
}

/// Everything measured for one candidate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CandidateResult {
    /// Vehicles.
    pub n: usize,
    /// The arrangement.
    pub arrangement: Arrangement,
    /// Meets every margin.
    pub feasible: bool,
    /// Why not, one line per violated margin (empty when feasible).
    pub reasons: Vec<String>,
    /// The largest fraction of any margin's limit used (> 1 fails; `None` when never evaluated).
    pub limit_use: Option<f64>,
    /// Thrusters.
    pub thrusters: usize,
    /// Per DOF, intact.
    pub dofs: Vec<DofUse>,
    /// Worst share of the whole demand the intact allocation could not produce, if any.
    pub joint_shortfall: Option<f64>,
    /// The single failure that leaves the least margin (`None`: not evaluated, the intact fleet
    /// already fails its thrust margin).
    pub worst_failure: Option<FailureCase>,
    /// Failures after which the mission is infeasible.
    pub failures_infeasible: usize,
    /// Each arm's peak.
    pub arms: Vec<ArmPeak>,
    /// Where the vehicles go.
    pub placements: Vec<Placement>,
}

/// A built candidate: its files and its scenario.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Vehicles.
    pub n: usize,
    /// The arrangement.
    pub arrangement: Arrangement,
    /// Where the vehicles go.
    pub placements: Vec<Placement>,
    /// `params.toml`.
    pub params: String,
    /// `scenario.toml`.
    pub scenario_text: String,
    /// The checked scenario.
    pub scenario: Scenario,
    /// Its gains, x, y, z, psi.
    pub gains: [AxisGains; 4],
}

/// The folder generated files are checked in (never on disk).
pub fn virtual_dir(spec: &DesignSpec) -> PathBuf {
    PathBuf::from(format!("<design {}>", spec.name))
}

/// Keys of a generated scenario that come from the design file as written.
fn design_key(key: &str) -> Option<String> {
    for k in ["trajectory", "environment", "simulation"] {
        if key == k || key.starts_with(&format!("{k}.")) || key.starts_with(&format!("{k}[")) {
            return Some(key.to_string());
        }
    }
    if key.starts_with("propulsion.max_shaft_speed") {
        return Some("vehicle.max_shaft_speed".into());
    }
    None
}

/// The composed body's `M_ii` for x, y, z and yaw (kg, kg m^2).
fn diagonal_masses(spec: &DesignSpec, params: &str) -> std::result::Result<[f64; 4], String> {
    let path = virtual_dir(spec).join(PARAMS_NAME);
    let refuse = |_: &Path| Err(ConfigError::new(&path, "models_from", "a generated parameter file imports nothing"));
    let a = crate::scenario::assembly::parse_assembly_with(&path, params, &refuse).map_err(|e| e.to_string())?;
    let body = compose(a.parts, Coupling::Full).map_err(|e| format!("the composed body is refused: {e}"))?;
    let m = body.model.mass_matrix();
    Ok([m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(5, 5)]])
}

/// The scenario of `n` vehicles in `arrangement` with `gains` (`None`: the plain pole placement).
/// `Ok(Err(reason))`: this candidate cannot be built (hulls overlap, `T_a` loses a DOF...);
/// `Err`: the design file itself is at fault (its mission or environment).
pub fn build(
    spec: &DesignSpec,
    n: usize,
    arrangement: Arrangement,
    gains: Option<[AxisGains; 4]>,
) -> Result<std::result::Result<Candidate, String>> {
    let placements = match place(spec, n, arrangement) {
        Ok(p) => p,
        Err(r) => return Ok(Err(r)),
    };
    let params = params_text(spec, arrangement, &placements)?;
    let gains = match gains {
        Some(g) => g,
        None => match diagonal_masses(spec, &params) {
            Ok(m) => m.map(|mi| axis_gains(mi, None, None)),
            Err(r) => return Ok(Err(r)),
        },
    };
    let name = format!("{}-{n}-{}-{}", spec.name, arrangement.kind.as_str(), arrangement.facing.as_str());
    let scenario_text = scenario_text(spec, &name, arrangement, n, &gains)?;
    let dir = virtual_dir(spec);
    let spath = dir.join(SCENARIO_NAME);
    let files = vec![(dir.join(PARAMS_NAME), params.clone())];
    match crate::scenario::load_from_texts(&spath, &scenario_text, &files) {
        Ok(scenario) => Ok(Ok(Candidate { n, arrangement, placements, params, scenario_text, scenario, gains })),
        Err(e) if e.file == spath => match design_key(&e.key) {
            Some(key) => Err(ConfigError::new(&spec.file, key, e.reason).into()),
            None => Ok(Err(format!("the generated scenario is refused: key `{}`: {}", e.key, e.reason))),
        },
        Err(e) => Ok(Err(format!("the generated parameter file is refused: {}", e.reason))),
    }
}

fn dof_uses(f: &MissionFeasibility) -> Vec<DofUse> {
    f.dofs
        .iter()
        .map(|d| DofUse {
            dof: d.dof.clone(),
            demand_max: d.max_required,
            time_of_max: d.time_of_max,
            demand_min: d.min_required,
            time_of_min: d.time_of_min,
            capacity_min: d.attainable_min,
            capacity_max: d.attainable_max,
            utilisation: d.utilisation,
        })
        .collect()
}

fn shortfall_share(f: &MissionFeasibility) -> Option<f64> {
    f.joint_shortfall.as_ref().map(|j| {
        let u: f64 = j.unachieved.iter().map(|v| v * v).sum::<f64>().sqrt();
        let r: f64 = j.required.iter().map(|v| v * v).sum::<f64>().sqrt();
        u / r.max(crate::analysis::feasibility::NEGLIGIBLE_DEMAND)
    })
}

/// The worst DOF of `dofs` (the highest utilisation; `None` utilisation is the worst).
fn worst_dof(dofs: &[DofUse]) -> Option<&DofUse> {
    dofs.iter().max_by(|a, b| {
        let key = |d: &DofUse| d.utilisation.unwrap_or(f64::INFINITY);
        key(a).total_cmp(&key(b))
    })
}

/// Measure `c` against the margins of `spec`.
pub fn evaluate(spec: &DesignSpec, c: &Candidate) -> Result<CandidateResult> {
    let s = &c.scenario;
    let (Some(fleet), Some(mission)) = (s.fleet(), s.mission.as_ref()) else {
        return Err(Error::Refused(format!(
            "design `{}`: the generated scenario has no thrusters or mission",
            spec.name
        )));
    };
    let p = &fleet.propulsion;
    let intact = crate::app::feasibility(s)?
        .ok_or_else(|| Error::Refused(format!("design `{}`: no feasibility check", spec.name)))?;
    let dofs = dof_uses(&intact);
    let allowed = 1.0 - spec.margins.thrust;
    let mut reasons = Vec::new();
    let mut limit_use: f64 = 0.0;
    for d in &dofs {
        match d.utilisation {
            None => {
                reasons.push(format!("{} is demanded in a direction the thrusters cannot produce", d.dof));
                limit_use = f64::INFINITY;
            }
            Some(u) => {
                limit_use = limit_use.max(u / allowed);
                if u > allowed {
                    let (need, t, cap) =
                        if d.demand_max / d.capacity_max.max(1e-300) >= d.demand_min / d.capacity_min.min(-1e-300) {
                            (d.demand_max, d.time_of_max, d.capacity_max)
                        } else {
                            (d.demand_min, d.time_of_min, d.capacity_min)
                        };
                    reasons.push(format!(
                        "{} needs {need:.1} at t = {t:.2} s, {:.0}% of the {cap:.1} available (limit {:.0}%: {:.1}, short by {:.1})",
                        d.dof,
                        u * 100.0,
                        allowed * 100.0,
                        cap * allowed,
                        need.abs() - (cap * allowed).abs()
                    ));
                }
            }
        }
    }
    let joint_shortfall = shortfall_share(&intact);
    if let (Some(j), Some(js)) = (joint_shortfall, &intact.joint_shortfall) {
        let k = (0..6).max_by(|a, b| js.unachieved[*a].abs().total_cmp(&js.unachieved[*b].abs())).unwrap_or(0);
        reasons.push(format!(
            "at t = {:.2} s the thrusters cannot produce the whole demand at once: {:.1} short in {} ({:.1}% of the demand)",
            js.time,
            js.unachieved[k],
            Dof::ALL[k].describe(),
            j * 100.0
        ));
        limit_use = limit_use.max(1.0 + j);
    }
    // single failures
    let names = p.names();
    let step = s.dt.max(s.duration / FAILURE_SAMPLES);
    let current = nominal_current(s);
    let mut worst_failure: Option<FailureCase> = None;
    let mut failures_infeasible = 0;
    let mut failure_use: f64 = 0.0;
    // a failure only removes capacity: when the intact fleet already fails, the sweep is skipped
    let sweep = reasons.is_empty();
    for (j, name) in names.iter().enumerate().filter(|_| sweep) {
        let mut lo = p.f_min().to_vec();
        let mut hi = p.f_max().to_vec();
        lo[j] = 0.0;
        hi[j] = 0.0;
        let att = crate::propulsion::attainable::attainable(p.matrix(), &lo, &hi);
        let cfg = AllocationSettings {
            method: AllocationMethod::Constrained,
            failures: vec![ThrusterFailure { thruster: j, time: 0.0 }],
            ..s.allocation.clone()
        };
        let case = match p.allocator(&cfg) {
            Ok(mut alloc) => {
                let f = mission_feasibility(
                    mission,
                    s.body.model(),
                    &att,
                    Some((&mut alloc, p.len())),
                    &current,
                    step,
                    s.duration,
                )?;
                let fd = dof_uses(&f);
                let w = worst_dof(&fd);
                let arm = if spec.margins.redundancy {
                    arm_peaks(s, Some(j), step)?
                        .iter()
                        .map(|a| a.utilisation)
                        .fold(None, |m: Option<f64>, u| Some(m.map_or(u, |m| m.max(u))))
                } else {
                    None
                };
                FailureCase {
                    thruster: name.clone(),
                    dof: w.map(|d| d.dof.clone()).unwrap_or_default(),
                    utilisation: w.and_then(|d| d.utilisation),
                    shortfall: shortfall_share(&f),
                    feasible: f.feasible && arm.is_none_or(|a| a <= spec.margins.arm_utilisation),
                    arm_utilisation: arm,
                }
            }
            Err(PropulsionError::DofsLost { .. }) | Err(_) => FailureCase {
                thruster: name.clone(),
                dof: "lost".into(),
                utilisation: None,
                shortfall: None,
                arm_utilisation: None,
                feasible: false,
            },
        };
        let arm_limit = spec.margins.arm_utilisation;
        let score = |c: &FailureCase| {
            c.utilisation.map_or(f64::INFINITY, |u| {
                u.max(c.shortfall.map_or(0.0, |s| 1.0 + s)).max(c.arm_utilisation.map_or(0.0, |a| a / arm_limit))
            })
        };
        if !case.feasible {
            failures_infeasible += 1;
        }
        failure_use = failure_use.max(score(&case));
        if worst_failure.as_ref().is_none_or(|w| score(&case) > score(w)) {
            worst_failure = Some(case);
        }
    }
    if spec.margins.redundancy {
        limit_use = limit_use.max(failure_use);
        if failures_infeasible > 0
            && let Some(w) = &worst_failure
        {
            let arm = match w.arm_utilisation {
                Some(a) if a > spec.margins.arm_utilisation => format!(
                    "; an arm reaches {:.0}% of its rating (limit {:.0}%)",
                    a * 100.0,
                    spec.margins.arm_utilisation * 100.0
                ),
                _ => String::new(),
            };
            let what = match (w.utilisation, w.shortfall) {
                (None, _) if w.dof == "lost" => "the remaining thrusters lose a DOF".to_string(),
                (None, _) => format!("{} has no capacity left in a demanded direction", w.dof),
                (Some(u), None) => format!("{} needs {:.0}% of what is left", w.dof, u * 100.0),
                (Some(u), Some(sh)) => format!(
                    "{} needs {:.0}% of what is left and {:.1}% of the whole demand cannot be allocated",
                    w.dof,
                    u * 100.0,
                    sh * 100.0
                ),
            };
            reasons.push(format!(
                "redundancy: {failures_infeasible} of {} single thruster failures make the mission infeasible; worst {}: {what}{arm}",
                names.len(),
                w.thruster
            ));
        }
    }
    // arm loads
    let arms = arm_peaks(s, None, feasibility_step(s))?;
    for a in &arms {
        limit_use = limit_use.max(a.utilisation / spec.margins.arm_utilisation);
        if a.utilisation > spec.margins.arm_utilisation {
            reasons.push(format!(
                "{} at its {} reaches {:.0}% of its rating at t = {:.2} s (|F| {:.0} N, |M| {:.0} N m; limit {:.0}%)",
                a.arm,
                a.end,
                a.utilisation * 100.0,
                a.time,
                a.force,
                a.moment,
                spec.margins.arm_utilisation * 100.0
            ));
        }
    }
    Ok(CandidateResult {
        n: c.n,
        arrangement: c.arrangement,
        feasible: reasons.is_empty(),
        reasons,
        limit_use: Some(limit_use),
        thrusters: p.len(),
        dofs,
        joint_shortfall,
        worst_failure,
        failures_infeasible,
        arms,
        placements: c.placements.clone(),
    })
}

/// Each arm's peak `|F|/F_r + |M|/M_r` along the mission, quasi-statically: the demand every
/// `step` s allocated by the constrained allocation (with thruster column `failed` failed from
/// the start, if given), the loads as a run computes them.
pub fn arm_peaks(s: &Scenario, failed: Option<usize>, step: f64) -> Result<Vec<ArmPeak>> {
    let (Some(fleet), Some(mission)) = (s.fleet(), s.mission.as_ref()) else { return Ok(Vec::new()) };
    let p = &fleet.propulsion;
    let plant = crate::app::plant(s, None)?;
    let mut buffers = crate::sim::plant::DetailBuffers::new(&plant, fleet, false)?;
    let failures = failed.map(|j| vec![ThrusterFailure { thruster: j, time: 0.0 }]).unwrap_or_default();
    let cfg = AllocationSettings { method: AllocationMethod::Constrained, failures, ..s.allocation.clone() };
    let mut alloc =
        p.allocator(&cfg).map_err(|e| crate::scenario::check::propulsion_error(e, &s.source, "allocation"))?;
    let model = s.body.model();
    let current = nominal_current(s);
    let t0 = mission.start_time();
    let t1 = mission.end_time().min(s.duration).max(t0);
    let steps = ((t1 - t0) / step).ceil().max(1.0) as usize;
    let mut f = vec![0.0; p.len()];
    let mut peaks: Vec<ArmPeak> = fleet
        .connections
        .iter()
        .map(|c| ArmPeak { arm: c.name.clone(), utilisation: 0.0, end: "root", time: t0, force: 0.0, moment: 0.0 })
        .collect();
    let mut sampler = mission.sampler();
    for k in 0..=steps {
        let t = (t0 + k as f64 * step).min(t1);
        let (eta, nu, nu_dot) = desired_motion(&sampler.sample(t));
        let tau: Vector6 = model.mass_matrix() * nu_dot + model.passive_forces(&eta, &nu, &current);
        alloc
            .allocate(t, &tau, &mut f)
            .map_err(|e| crate::scenario::check::propulsion_error(e, &s.source, "allocation"))?;
        let applied = p.wrench(&f);
        let mut x = Vector12::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&eta);
        x.fixed_rows_mut::<6>(6).copy_from(&nu);
        // the body's acceleration under the force the thrusters really give (the allocation may
        // fall short of the demand), as a run's detail takes it
        let accel = plant.model.nu_dot_in(&eta, &nu, &applied, &plant.environment, t);
        buffers.compute(&plant, fleet, &x, t, &accel, &f);
        for (i, c) in fleet.connections.iter().enumerate() {
            for (end, w) in [("root", &buffers.loads[i]), ("joint", &buffers.joint_loads[i])] {
                let force = w.fixed_rows::<3>(0).norm();
                let moment = w.fixed_rows::<3>(3).norm();
                if !(force.is_finite() && moment.is_finite()) {
                    return Err(crate::base::error::Error::NonFinite {
                        what: format!(
                            "design `{}`: the quasi-static load of {} at its {end} at t = {t} s (|F| {force} N, |M| {moment} N m)",
                            s.name, c.name
                        ),
                    });
                }
                if let Some(u) = interaction(force, moment, c.rating)
                    && u > peaks[i].utilisation
                {
                    peaks[i] = ArmPeak { arm: c.name.clone(), utilisation: u, end, time: t, force, moment };
                }
            }
        }
    }
    Ok(peaks)
}
