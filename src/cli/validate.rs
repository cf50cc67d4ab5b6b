//! `hauv validate SCENARIO [--set KEY=VALUE]... [--json]`: check a scenario without running it.

use std::path::PathBuf;

use serde::Serialize;

use crate::analysis::feasibility::MissionFeasibility;
use crate::app::feasibility;
use crate::app::summary::{LinkSummary, vehicle_sensors};
use crate::base::dof::Dof;
use crate::base::error::{Error, Result};
use crate::cli::file_name;
use crate::cli::output_args::SetArgs;
use crate::scenario::{self, Body, Control, Scenario};

/// Arguments of `hauv validate`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Examples:\n  hauv validate scenarios/paper-trajectory.toml\n  hauv validate scenarios/paper-trajectory.toml --set control.tolerance=0.1 --json\n\nChecks the file (keys, types, values), the composed body (mass matrix positive definite), the\nthrusters (T_a, rank, controlled DOFs), the allocation settings and the mission's feasibility\nagainst the attainable wrench. Exit status 0 when the scenario can be run, 1 otherwise (with\n--json the document is printed in both cases, `\"runnable\": false` on failure)."
)]
pub struct ValidateArgs {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Overrides.
    #[command(flatten)]
    pub set: SetArgs,
    /// Print the result as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

/// What `hauv validate` found, as printed (text) or serialized (`--json`).
#[derive(Debug, Clone, Serialize)]
pub struct Validation {
    /// The file checked.
    pub file: String,
    /// Scenario name.
    pub scenario: String,
    /// The `--set` overrides applied.
    pub overrides: Vec<String>,
    /// Implausible values accepted (`file: key k: reason`).
    pub warnings: Vec<String>,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// `composed` or `explicit`.
    pub body_kind: &'static str,
    /// Parts of a composed body.
    pub parts: Option<usize>,
    /// Parameter file of a composed body.
    pub parameter_file: Option<String>,
    /// `full` or `diagonal` (composed bodies).
    pub coupling: Option<String>,
    /// Total mass, kg.
    pub mass: f64,
    /// Weight minus buoyancy, N (positive: heavy in water).
    pub net_weight: f64,
    /// The water in one line: current model, sea state, seabed depth.
    pub environment: String,
    /// Thruster names, column order of `T_a`.
    pub thrusters: Vec<String>,
    /// Rank of `T_a`.
    pub rank: Option<usize>,
    /// Attainable wrench per DOF (N, N m), `X Y Z K M N` order, as in `hauv allocation --json`.
    pub attainable: Vec<crate::propulsion::DofRange>,
    /// `pseudo_inverse` or `constrained`.
    pub allocation: Option<String>,
    /// Scheduled thruster failures.
    pub failures: usize,
    /// How the body is driven, in words.
    pub control: String,
    /// Navigation of a closed-loop scenario in one line: mode, sensor seed, the sensors of
    /// each vehicle with their rates.
    pub navigation: Option<String>,
    /// Communication of a closed-loop scenario in one line: the link preset with its latency,
    /// jitter, loss, rate and timeout, and the master vehicle.
    pub communication: Option<String>,
    /// The mission's demand against the attainable wrench (closed-loop runs).
    pub feasibility: Option<MissionFeasibility>,
    /// Whether `hauv run` would start (false: the mission is infeasible).
    pub runnable: bool,
}

impl Validation {
    /// Check `s` (already loaded from `file`).
    pub fn of(s: &Scenario, file: &std::path::Path) -> Result<Self> {
        let m = s.body.model();
        let (body_kind, parts, parameter_file, coupling) = match &s.body {
            Body::Composed { body, file } => {
                ("composed", Some(body.parts.len()), Some(file.display().to_string()), Some(file_name(&body.coupling)))
            }
            Body::Explicit(_) => ("explicit", None, None, None),
        };
        let p = s.propulsion();
        let control = match &s.control {
            Control::OpenLoop { .. } => "open loop, constant tau".to_string(),
            Control::Thrusters(t) => format!("open loop, constant thruster commands ({})", file_name(&t.kind())),
            Control::ClosedLoop(c) => {
                format!("closed loop, {} reference, controller every {} step(s)", file_name(&c.reference), c.ctrl_every)
            }
        };
        let (navigation, communication) = match s.closed_loop() {
            Some(_) => {
                let (nav, comm) = navigation_lines(s)?;
                (Some(nav), Some(comm))
            }
            None => (None, None),
        };
        let feasibility = feasibility(s)?;
        let runnable = feasibility.as_ref().is_none_or(|f| f.feasible);
        Ok(Self {
            file: file.display().to_string(),
            scenario: s.name.clone(),
            overrides: s.overrides.clone(),
            warnings: s.warnings.iter().map(|w| w.to_string()).collect(),
            duration: s.duration,
            dt: s.dt,
            steps: s.steps(),
            body_kind,
            parts,
            parameter_file,
            coupling,
            mass: m.mass,
            net_weight: m.weight - m.buoyancy,
            environment: s.environment.describe(),
            thrusters: p.map(|p| p.names()).unwrap_or_default(),
            rank: p.map(|p| p.rank()),
            attainable: p.map(|p| p.attainable().to_vec()).unwrap_or_default(),
            allocation: p.map(|_| file_name(&s.allocation.method)),
            failures: s.allocation.failures.len(),
            control,
            navigation,
            communication,
            feasibility,
            runnable,
        })
    }

    /// The text `hauv validate` prints.
    pub fn text(&self) -> String {
        let mut o = if self.runnable {
            format!("{}: valid scenario `{}`\n", self.file, self.scenario)
        } else {
            format!("{}: scenario `{}` is well-formed but NOT runnable (see the error)\n", self.file, self.scenario)
        };
        for x in &self.overrides {
            o.push_str(&format!("  override: {x}\n"));
        }
        o.push_str(&format!("  simulation: {} s in {} steps of {} s\n", self.duration, self.steps, self.dt));
        match (self.parts, &self.parameter_file, &self.coupling) {
            (Some(n), Some(f), Some(c)) => o.push_str(&format!(
                "  body: composed from {n} parts in {f} ({c} couplings), mass {:.2} kg, W - B {:+.2} N\n",
                self.mass, self.net_weight
            )),
            _ => o.push_str(&format!("  body: explicit, mass {:.2} kg, W - B {:+.2} N\n", self.mass, self.net_weight)),
        }
        o.push_str(&format!("  water: {}\n", self.environment));
        if let (Some(rank), Some(alloc)) = (self.rank, &self.allocation) {
            o.push_str(&format!(
                "  thrusters: {} ({}), T_a rank {rank}\n",
                self.thrusters.len(),
                self.thrusters.join(", ")
            ));
            let ranges: Vec<String> = self
                .attainable
                .iter()
                .zip(Dof::ALL)
                .map(|(r, d)| format!("{d} [{:.0}, {:.0}]", r.min, r.max))
                .collect();
            o.push_str(&format!("  attainable wrench (N, N m): {}\n", ranges.join(", ")));
            o.push_str(&format!("  allocation: {alloc}, {} failure(s) scheduled\n", self.failures));
        }
        o.push_str(&format!("  control: {}\n", self.control));
        if let Some(n) = &self.navigation {
            o.push_str(&format!("  navigation: {n}\n"));
        }
        if let Some(c) = &self.communication {
            o.push_str(&format!("  communication: {c}\n"));
        }
        if let Some(f) = &self.feasibility {
            for d in &f.dofs {
                if d.utilisation.is_none_or(|u| u > 0.0) {
                    let share = match d.utilisation {
                        Some(u) => crate::analysis::feasibility::capacity_share(u),
                        None => "no capacity in that direction".to_string(),
                    };
                    o.push_str(&format!(
                        "  mission needs {}: [{:.1}, {:.1}] of [{:.1}, {:.1}] ({share})\n",
                        d.dof, d.min_required, d.max_required, d.attainable_min, d.attainable_max,
                    ));
                }
            }
            if let Some(j) = &f.after_failures {
                let k = (0..6).max_by(|a, b| j.unachieved[*a].abs().total_cmp(&j.unachieved[*b].abs())).unwrap_or(0);
                o.push_str(&format!(
                    "  after the scheduled thruster failures: at t = {:.2} s the thrusters are {:.1} short in {} (the run shows what the loop makes of it)\n",
                    j.time,
                    j.unachieved[k],
                    Dof::ALL[k].describe(),
                ));
            }
            if f.feasible {
                o.push_str("  mission: feasible\n");
            }
        }
        o
    }
}

/// The `navigation:` and `communication:` lines of a closed-loop scenario, e.g.
/// `mode ekf, sensor seed 7; V1: depth 10 Hz, ahrs 100 Hz; V2: ...` and
/// `link acoustic (latency 1.00667 s, jitter 0.2 s, loss 15%, rate 0.5 Hz, timeout 10 s), master V1`.
fn navigation_lines(s: &Scenario) -> Result<(String, String)> {
    let n = &s.navigation;
    // vehicles by display name; a body without a fleet by index
    let names: Vec<String> = match s.fleet() {
        Some(f) => f.vehicles.iter().map(|v| v.name.clone()).collect(),
        None => (0..n.sensors.len()).map(|i| format!("vehicle {i}")).collect(),
    };
    let per_vehicle: Vec<String> = vehicle_sensors(n, &names)?
        .iter()
        .map(|v| {
            let list: Vec<String> = v.sensors.iter().map(|x| format!("{} {} Hz", x.kind.name(), x.rate_hz)).collect();
            let list = if list.is_empty() { "no sensors".to_string() } else { list.join(", ") };
            format!("{}: {list}", v.vehicle)
        })
        .collect();
    let nav = format!("mode {}, sensor seed {}; {}", n.mode.name(), n.seed, per_vehicle.join("; "));
    let master = names.get(s.communication.master).ok_or_else(|| {
        Error::Model(format!("the master is vehicle {}; the fleet has {}", s.communication.master, names.len()))
    })?;
    let comm = format!("link {}, master {master}", LinkSummary::new(&s.communication).describe());
    Ok((nav, comm))
}

/// Run `hauv validate`; prints what was checked.
pub fn execute(a: &ValidateArgs) -> Result<()> {
    let s = scenario::load_with(&a.scenario, &a.set.overrides()?)?;
    crate::cli::print_warnings(&s);
    let v = Validation::of(&s, &a.scenario)?;
    // JSON would print a non-finite number as null, the text as NaN: neither is a result
    crate::base::finite::check_finite(&v)
        .map_err(|e| Error::NonFinite { what: format!("{}: validation: {e}", a.scenario.display()) })?;
    if a.json {
        let text = serde_json::to_string_pretty(&v)
            .map_err(|e| Error::Output { what: "validation JSON".into(), reason: e.to_string() })?;
        crate::outln!("{text}");
    } else {
        crate::out!("{}", v.text());
    }
    match &v.feasibility {
        Some(f) if !f.feasible => Err(Error::Refused(format!(
            "{}: the mission cannot be flown with these thrusters: {}",
            a.scenario.display(),
            f.violations().join("; ")
        ))),
        _ => Ok(()),
    }
}
