//! Can the thrusters fly this mission? The generalized force needed to follow the desired
//! trajectory exactly, from the nominal model, against the attainable wrench per DOF.
//!
//! Along the mission (zero roll and pitch, heading `psi_d`) the body must produce
//! `tau_req = M nu_dot_d + C(nu_d) nu_d + D(nu_d) nu_d + g(eta_d)` (body axes). Each DOF's demand is
//! compared with the range that DOF can get with the others held at zero
//! ([`crate::propulsion::Propulsion::attainable`]), and the whole demand (all six DOFs at once,
//! which share thrusters) is handed to the constrained allocation with the scenario's weights and
//! thruster failures: what it cannot produce is reported with its time. The current is included
//! (drag on the water-relative velocity). Limits are the bollard (J = 0) limits, so a pass is
//! necessary, not sufficient: thrust falls with the advance ratio. A demand outside the range is a
//! certain violation for exact tracking; the closed loop may still stay within tolerance when the
//! excess is short, which the run itself then shows. (The guidance module's own check,
//! [`crate::guidance::peaks`], uses the inertial term alone.)

use serde::Serialize;

use crate::base::dof::Dof;
use crate::base::error::Error;
use crate::base::math::{Vector3, Vector6};
use crate::guidance::mission::{DesiredState, Mission};
use crate::model::dynamics::BodyModel;
use crate::model::kinematics::rzyx;
use crate::propulsion::{Allocator, DofRange};

/// The worst demand on one DOF.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DofDemand {
    /// DOF label.
    pub dof: String,
    /// Largest demand, N or N m, and its time.
    pub max_required: f64,
    /// Time of the largest demand, s.
    pub time_of_max: f64,
    /// Smallest (most negative) demand and its time.
    pub min_required: f64,
    /// Time of the smallest demand, s.
    pub time_of_min: f64,
    /// Attainable range.
    pub attainable_min: f64,
    /// Attainable range.
    pub attainable_max: f64,
    /// Largest `required / attainable` in the direction of the demand (> 1: infeasible; `None`:
    /// a demand in a direction the thrusters cannot produce at all).
    pub utilisation: Option<f64>,
}

impl DofDemand {
    /// `true` when the demand exceeds what the thrusters can give.
    pub fn exceeded(&self) -> bool {
        self.utilisation.is_none_or(|u| u > 1.0)
    }
}

/// A joint shortfall is reported when the unachieved part of the demand exceeds both this many
/// N (or N m: the norm mixes them, as the allocator's cost does)...
pub const JOINT_SHORTFALL_ABS: f64 = 1.0;
/// ...and this fraction of the demand's norm: below either, it is the allocator's regularisation
/// and round-off, not a lack of thrust.
pub const JOINT_SHORTFALL_REL: f64 = 0.01;
/// A demand smaller than this (N or N m) on a DOF is numerical noise of the mission (e.g. a roll
/// demand of 1e-12 N m on a planar mission), not a demand.
pub const NEGLIGIBLE_DEMAND: f64 = 1e-6;

/// The worst instant at which the thrusters cannot produce the whole demand at once.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct JointShortfall {
    /// Time, s.
    pub time: f64,
    /// The demand `[X, Y, Z, K, M, N]` then, N and N m.
    pub required: [f64; 6],
    /// What the constrained allocation could not produce, N and N m.
    pub unachieved: [f64; 6],
}

/// Feasibility of a mission.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MissionFeasibility {
    /// Per DOF.
    pub dofs: Vec<DofDemand>,
    /// The worst joint shortfall (more than 1 N and 1% of the demand), if any.
    pub joint_shortfall: Option<JointShortfall>,
    /// `true` when every demand lies within the attainable range and the whole demand can be
    /// allocated at every sample.
    pub feasible: bool,
    /// With the scenario's thruster failures: the worst joint shortfall after them (informative).
    pub after_failures: Option<JointShortfall>,
}

impl MissionFeasibility {
    /// One line per violated DOF: axis, time and numbers.
    pub fn violations(&self) -> Vec<String> {
        self.dofs
            .iter()
            .filter(|d| d.exceeded())
            .map(|d| {
                let (req, t) = if d.max_required > d.attainable_max {
                    (d.max_required, d.time_of_max)
                } else {
                    (d.min_required, d.time_of_min)
                };
                let share = match d.utilisation {
                    Some(u) => capacity_share(u),
                    None => "no capacity in that direction".to_string(),
                };
                format!(
                    "{} needs {req:.1} at t = {t:.2} s but the thrusters can give [{:.1}, {:.1}] ({share})",
                    d.dof, d.attainable_min, d.attainable_max,
                )
            })
            .chain(self.joint_shortfall.iter().map(|j| {
                let k = (0..6).max_by(|a, b| j.unachieved[*a].abs().total_cmp(&j.unachieved[*b].abs())).unwrap_or(0);
                format!(
                    "at t = {:.2} s the thrusters cannot produce the whole demand at once: {:.1} short in {} (of {:.1} demanded)",
                    j.time, j.unachieved[k], Dof::ALL[k].describe(), j.required[k]
                )
            }))
            .collect()
    }
}

/// A utilisation `u` (demand over capacity) in words: `66% of capacity`, or for a demand more
/// than 100 times the capacity `4.5e3 times the capacity` (a percentage of 450919% reads as noise).
pub fn capacity_share(u: f64) -> String {
    if u > 100.0 { format!("{u:.1e} times the capacity") } else { format!("{:.0}% of capacity", u * 100.0) }
}

/// The body's motion along a desired state `d` (zero roll and pitch, heading `psi_d`): `eta`
/// (NED, m and rad), `nu` and `nu_dot` in body axes (m/s, rad/s and their rates; the body-axis
/// acceleration is `R^T a_NED - omega x v`).
pub fn desired_motion(d: &DesiredState) -> (Vector6, Vector6, Vector6) {
    let psi = d.pos[3];
    let rt = rzyx(0.0, 0.0, psi).transpose();
    let v = rt * Vector3::new(d.vel[0], d.vel[1], d.vel[2]);
    let omega = Vector3::new(0.0, 0.0, d.vel[3]);
    let a = rt * Vector3::new(d.acc[0], d.acc[1], d.acc[2]) - omega.cross(&v);
    let nu = Vector6::new(v.x, v.y, v.z, 0.0, 0.0, d.vel[3]);
    let nu_dot = Vector6::new(a.x, a.y, a.z, 0.0, 0.0, d.acc[3]);
    let eta = Vector6::new(d.pos[0], d.pos[1], d.pos[2], 0.0, 0.0, psi);
    (eta, nu, nu_dot)
}

/// Check `mission` for `model` against `attainable` and, when given, the whole demand against an
/// allocator (constrained, with the scenario's failures), sampling every `dt` s in a constant
/// NED current, up to the mission's end or `until` (the end of the run: what comes after it is
/// never flown), whichever is first. A demand that is not finite at a sample (a broken model or
/// mission: every comparison with NaN is false, so it would pass as "no demand") is an error
/// naming the component and the time.
pub fn mission_feasibility(
    mission: &Mission,
    model: &BodyModel,
    attainable: &[DofRange; 6],
    mut allocator: Option<(&mut Allocator, usize)>,
    current_ned: &Vector3,
    dt: f64,
    until: f64,
) -> Result<MissionFeasibility, Error> {
    let mut f = vec![0.0; allocator.as_ref().map(|a| a.1).unwrap_or(0)];
    let mut worst: Option<(f64, JointShortfall)> = None;
    let mut sampler = mission.sampler();
    let t0 = mission.start_time();
    let t1 = mission.end_time().min(until).max(t0);
    let steps = ((t1 - t0) / dt).ceil().max(1.0) as usize;
    let mut maxv = [(f64::NEG_INFINITY, 0.0); 6];
    let mut minv = [(f64::INFINITY, 0.0); 6];
    for k in 0..=steps {
        let t = (t0 + k as f64 * dt).min(t1);
        let (eta, nu, nu_dot) = desired_motion(&sampler.sample(t));
        let tau = model.mass_matrix() * nu_dot + model.passive_forces(&eta, &nu, current_ned);
        if let Some(i) = tau.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: format!(
                    "the mission's demand {} (M a + C v + D v + g of the desired motion) at t = {t} s is {}",
                    Dof::ALL[i].describe(),
                    tau[i]
                ),
            });
        }
        if let Some((alloc, _)) = allocator.as_mut() {
            // an allocation error here is a failure that loses a DOF: the run reports it itself
            if let Ok(rep) = alloc.allocate(t, &tau, &mut f) {
                let short = rep.unachieved.norm();
                let rel = short / tau.norm().max(NEGLIGIBLE_DEMAND);
                if short > JOINT_SHORTFALL_ABS
                    && rel > JOINT_SHORTFALL_REL
                    && worst.as_ref().is_none_or(|(w, _)| rel > *w)
                {
                    worst = Some((
                        rel,
                        JointShortfall { time: t, required: tau.into(), unachieved: rep.unachieved.into() },
                    ));
                }
            }
        }
        for i in 0..6 {
            if tau[i] > maxv[i].0 {
                maxv[i] = (tau[i], t);
            }
            if tau[i] < minv[i].0 {
                minv[i] = (tau[i], t);
            }
        }
    }
    let mut feasible = true;
    let dofs = (0..6)
        .map(|i| {
            let (lo, hi) = (attainable[i].min, attainable[i].max);
            // None: a demand in a direction with no capacity at all
            let share = |demand: f64, cap: f64| if cap != 0.0 { Some(demand / cap) } else { None };
            let up = if maxv[i].0 > 0.0 { share(maxv[i].0, hi) } else { Some(0.0) };
            let down = if minv[i].0 < 0.0 { share(minv[i].0, lo) } else { Some(0.0) };
            let tiny = maxv[i].0.abs().max(minv[i].0.abs()) < NEGLIGIBLE_DEMAND;
            let utilisation = if tiny {
                Some(0.0)
            } else {
                match (up, down) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    _ => None,
                }
            };
            if utilisation.is_none_or(|u| u > 1.0) {
                feasible = false;
            }
            DofDemand {
                dof: Dof::ALL[i].describe().to_string(),
                max_required: maxv[i].0,
                time_of_max: maxv[i].1,
                min_required: minv[i].0,
                time_of_min: minv[i].1,
                attainable_min: lo,
                attainable_max: hi,
                utilisation,
            }
        })
        .collect();
    let joint_shortfall = worst.map(|w| w.1);
    Ok(MissionFeasibility {
        dofs,
        feasible: feasible && joint_shortfall.is_none(),
        joint_shortfall,
        after_failures: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capacity_share_reads_as_a_share_or_a_factor() {
        assert_eq!(capacity_share(0.664), "66% of capacity");
        assert_eq!(capacity_share(1.39), "139% of capacity");
        assert_eq!(capacity_share(4509.19), "4.5e3 times the capacity");
    }
}
