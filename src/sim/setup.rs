//! Build a closed loop from a checked scenario, optionally with a perturbed plant.

use crate::analysis::metrics::{AxisSpec, Segment};
use crate::control::Controller;
use crate::error::{Error, Result};
use crate::guidance::mission::Mission;
use crate::model::composition::compose;
use crate::model::connection::Connection;
use crate::model::dynamics::BodyModel;
use crate::model::part::Part;
use crate::model::perturbation::{Perturbation, perturb_parts};
use crate::propulsion::Propulsion;
use crate::scenario::{Body, ClosedLoopConfig, Control, ReferenceKind, Scenario};
use crate::sim::closed_loop::{ClosedLoop, LoopVehicle, Reference};

/// The plant of a run: the nominal body, or the body composed from perturbed parts.
#[derive(Debug, Clone)]
pub struct Plant {
    /// Plant model.
    pub model: BodyModel,
    /// Plant parts.
    pub parts: Vec<Part>,
}

/// The scenario's closed-loop settings, or an error saying the scenario is not closed-loop.
pub fn closed_loop_config(s: &Scenario) -> Result<&ClosedLoopConfig> {
    match &s.control {
        Control::ClosedLoop(c) => Ok(c),
        _ => Err(Error::Refused(format!("scenario `{}` is not closed-loop (control.mode)", s.name))),
    }
}

/// The plant, perturbed when `perturbation` is given (composed bodies only).
pub fn plant(s: &Scenario, perturbation: Option<&Perturbation>) -> Result<Plant> {
    match &s.body {
        Body::Composed { body, .. } => match perturbation {
            None => Ok(Plant { model: body.model.clone(), parts: body.parts.clone() }),
            Some(p) => {
                let parts = perturb_parts(&body.parts, p);
                let model =
                    compose(parts.clone(), body.coupling).map_err(|e| Error::Model(format!("perturbed plant: {e}")))?;
                Ok(Plant { model: model.model, parts })
            }
        },
        Body::Explicit(m) => {
            if perturbation.is_some() {
                return Err(Error::Refused("perturbation needs a composed body".into()));
            }
            Ok(Plant { model: m.as_ref().clone(), parts: Vec::new() })
        }
    }
}

/// Per-axis motion segments of the reference (x, y, z, psi): maximal intervals in which the
/// desired value moves in one direction. For a set point, one step from the initial state.
pub fn reference_axes(s: &Scenario, cfg: &ClosedLoopConfig) -> Vec<AxisSpec> {
    const AXES: [(&str, &str, usize); 4] = [("x", "m", 0), ("y", "m", 1), ("z", "m", 2), ("psi", "rad", 5)];
    let mut axes: Vec<AxisSpec> = match (cfg.reference, &s.mission) {
        (ReferenceKind::Trajectory, Some(m)) => AXES
            .iter()
            .enumerate()
            .map(|(a, (name, unit, _))| AxisSpec {
                name: name.to_string(),
                unit: unit.to_string(),
                segments: segments(m, a, s.dt),
                hold_band: 0.0,
            })
            .collect(),
        _ => AXES
            .iter()
            .enumerate()
            .map(|(a, (name, unit, dof))| {
                let from = s.initial[*dof];
                let to = cfg.setpoint[a];
                let segments =
                    if (to - from).abs() > 0.0 { vec![Segment { t0: 0.0, t1: 0.0, from, to }] } else { vec![] };
                AxisSpec { name: name.to_string(), unit: unit.to_string(), segments, hold_band: 0.0 }
            })
            .collect(),
    };
    // Hold bands: as given, else the smallest band of the moving translational axes (or 5% of
    // 1 m without any), and 5 deg for the heading.
    let smallest =
        axes[..3].iter().filter(|a| a.travel() > 0.0).map(|a| a.tolerance(cfg.tolerance)).fold(f64::INFINITY, f64::min);
    let position = cfg.hold_tolerance_m.unwrap_or(if smallest.is_finite() { smallest } else { cfg.tolerance });
    let heading = cfg.hold_tolerance_rad.unwrap_or(5f64.to_radians());
    for (i, a) in axes.iter_mut().enumerate() {
        a.hold_band = if i < 3 { position } else { heading };
    }
    axes
}

fn segments(m: &Mission, axis: usize, dt: f64) -> Vec<Segment> {
    let mut sampler = m.sampler();
    let (t0, t1) = (m.start_time(), m.end_time());
    let n = ((t1 - t0) / dt).round().max(1.0) as usize;
    let samples: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let t = (t0 + k as f64 * dt).min(t1);
            (t, sampler.sample(t).pos[axis])
        })
        .collect();
    let scale = samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max).max(1e-12);
    let eps = 1e-9 * scale;
    let mut out: Vec<Segment> = Vec::new();
    let mut cur: Option<(f64, f64, f64)> = None; // (t_start, value_start, direction)
    for w in samples.windows(2) {
        let d = w[1].1 - w[0].1;
        let dir = if d > eps {
            1.0
        } else if d < -eps {
            -1.0
        } else {
            0.0
        };
        match cur {
            Some((ts, vs, cd)) if dir != cd => {
                out.push(Segment { t0: ts, t1: w[0].0, from: vs, to: w[0].1 });
                cur = if dir != 0.0 { Some((w[0].0, w[0].1, dir)) } else { None };
            }
            None if dir != 0.0 => cur = Some((w[0].0, w[0].1, dir)),
            _ => {}
        }
    }
    if let (Some((ts, vs, _)), Some(last)) = (cur, samples.last()) {
        out.push(Segment { t0: ts, t1: last.0, from: vs, to: last.1 });
    }
    out
}

/// Assemble the closed loop of `s` on `plant` (controller and allocation from the scenario,
/// the controller on the nominal model).
pub fn closed_loop<'a>(s: &'a Scenario, plant: &'a Plant, propulsion: &'a Propulsion) -> Result<ClosedLoop<'a>> {
    let cfg = closed_loop_config(s)?;
    let allocator = propulsion.allocator(&s.allocation).map_err(|e| e.into_config_error(&s.source, "allocation"))?;
    let nominal = match (&s.body, cfg.model_coupling) {
        (Body::Composed { body, .. }, Some(c)) => {
            compose(body.parts.clone(), c).map_err(|e| Error::Model(format!("the controller's model: {e}")))?.model
        }
        _ => s.body.model().clone(),
    };
    let controller = Controller::new(&cfg.gains, cfg.feedforward, cfg.derivative, nominal).with_current(s.current_ned);
    let names = propulsion.names();
    let (vehicles, connections) = match &s.body {
        Body::Composed { assembly, .. } => {
            let vehicles = assembly
                .vehicles
                .iter()
                .map(|v| LoopVehicle {
                    name: v.name.clone(),
                    pose: v.pose,
                    thrusters: names
                        .iter()
                        .enumerate()
                        .filter(|(_, n)| n.starts_with(&format!("{}.", v.name)))
                        .map(|(i, _)| i)
                        .collect(),
                })
                .collect();
            let connections = assembly
                .connections
                .iter()
                .map(|c| Connection {
                    name: c.name.clone(),
                    arm_part: c.part_index,
                    vehicle_part: assembly.vehicles[c.vehicle_index].part_index,
                    vehicle_index: c.vehicle_index,
                    root: c.root,
                    rated_force: c.force,
                    rated_moment: c.moment,
                })
                .collect();
            (vehicles, connections)
        }
        Body::Explicit(_) => (Vec::new(), Vec::new()),
    };
    let reference = match (cfg.reference, &s.mission) {
        (ReferenceKind::Trajectory, Some(m)) => Reference::Trajectory(m),
        _ => Reference::Setpoint(cfg.setpoint),
    };
    let axes = reference_axes(s, cfg);
    let tolerance_band = std::array::from_fn(|i| axes[i].tolerance(cfg.tolerance));
    Ok(ClosedLoop {
        plant: &plant.model,
        parts: &plant.parts,
        vehicles,
        connections,
        propulsion,
        allocator,
        controller,
        reference,
        current_ned: s.current_ned,
        initial: s.initial,
        dt: s.dt,
        steps: s.steps(),
        ctrl_every: cfg.ctrl_every,
        tolerance_band,
        thrust_map: cfg.thrust_map,
        plant_failures: s
            .allocation
            .failures
            .iter()
            .filter_map(|f| propulsion.index_of(&f.thruster).map(|i| (f.time.max(0.0), i)))
            .collect(),
    })
}
