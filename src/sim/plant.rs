//! The plant a run integrates: the body model (possibly perturbed), its parts and the water,
//! and the per-vehicle / per-connection detail computed from them for recorders that ask.

use crate::base::error::Error;
use crate::base::math::{Matrix3, Vector6, Vector12};
use crate::environment::{Environment, Water};
use crate::fleet::Fleet;
use crate::model::connection::{PartDynamics, connection_load, joint_load, wrench_about};
use crate::model::dynamics::{BodyModel, QuadraticDrag, RelativeVelocity};
use crate::model::kinematics::Attitude;
use crate::model::member_state::member_state_at;
use crate::model::part::Part;
use crate::model::part_drag::DragSink;
use crate::record::VehicleRecord;

/// The plant of a run.
#[derive(Debug, Clone)]
pub struct Plant {
    /// Body model the integrator advances.
    pub model: BodyModel,
    /// The parts it was composed from (empty for an explicit body), same order as the fleet's
    /// part indices.
    pub parts: Vec<Part>,
    /// Each part's hydrodynamics carried to `O`, in `parts`' order (the composition's
    /// [`crate::model::composition::ComposedBody::parts_at_o`]; empty for an explicit body).
    pub parts_at_o: Vec<crate::model::hydrodynamics::Hydrodynamics>,
    /// The water: currents, waves, seabed.
    pub environment: Environment,
    /// Whether the water has a surface at `z = 0` (the model's hydrostatics then follow it, and a
    /// thruster out of the water gives no thrust).
    pub free_surface: bool,
}

/// Buffers and part dynamics for the per-vehicle and per-connection detail of a step.
#[derive(Debug, Clone)]
pub(crate) struct DetailBuffers {
    part_dynamics: Vec<PartDynamics>,
    part_wrench: Vec<Vector6>,
    /// Each vehicle's thrust wrench about `O`, body axes.
    vehicle_thrust_o: Vec<Vector6>,
    /// Each vehicle's record (empty when the recorder asked for the connection loads only).
    pub(crate) vehicles: Vec<VehicleRecord>,
    pub(crate) loads: Vec<Vector6>,
    pub(crate) joint_loads: Vec<Vector6>,
    /// Whether the plant's drag parts are the part dynamics' own, one for one (then their drags
    /// at a state, evaluated by the plant's derivative there, serve the detail too).
    shares_drag: bool,
    /// Each part's drag kept by [`Self::keeping_drags`] for the next [`Self::compute_at`], and
    /// how many were (all of them, or they are not used).
    drags: Vec<Vector6>,
    drags_set: usize,
    /// Whether each part's wrench enters a connection's load (a vehicle or an arm); the others'
    /// (the payload's) are not evaluated.
    loaded: Vec<bool>,
}

impl DetailBuffers {
    /// Buffers for `fleet` on `plant` (part dynamics only when there are connections), with the
    /// vehicles' records when `vehicle_records` (else only the connection loads are computed).
    pub(crate) fn new(plant: &Plant, fleet: &Fleet, vehicle_records: bool) -> Result<Self, Error> {
        let part_dynamics: Vec<PartDynamics> = if fleet.connections.is_empty() {
            Vec::new()
        } else {
            if plant.parts_at_o.len() != plant.parts.len() {
                return Err(Error::Model(format!(
                    "the plant has {} parts and {} hydrodynamics at O",
                    plant.parts.len(),
                    plant.parts_at_o.len()
                )));
            }
            plant
                .parts
                .iter()
                .zip(&plant.parts_at_o)
                .map(|(p, h)| PartDynamics::from_part_at(p, h, plant.free_surface))
                .collect::<Result<_, _>>()
                .map_err(|e| Error::Model(format!("a part of the plant: {e}")))?
        };
        let shares_drag = !part_dynamics.is_empty()
            && match plant.model.quadratic_drag() {
                QuadraticDrag::Parts(d) => {
                    d.len() == part_dynamics.len() && d.iter().zip(&part_dynamics).all(|(a, p)| p.drag() == Some(a))
                }
                QuadraticDrag::Matrix => false,
            };
        let mut loaded = vec![false; part_dynamics.len()];
        for c in &fleet.connections {
            for i in [fleet.vehicles[c.vehicle].part, c.arm_part] {
                if let Some(l) = loaded.get_mut(i) {
                    *l = true;
                }
            }
        }
        Ok(Self {
            loaded,
            shares_drag,
            drags: vec![Vector6::zeros(); part_dynamics.len()],
            drags_set: 0,
            part_wrench: vec![Vector6::zeros(); part_dynamics.len()],
            part_dynamics,
            vehicle_thrust_o: vec![Vector6::zeros(); fleet.vehicles.len()],
            vehicles: vec![VehicleRecord::default(); if vehicle_records { fleet.vehicles.len() } else { 0 }],
            loads: vec![Vector6::zeros(); fleet.connections.len()],
            joint_loads: vec![Vector6::zeros(); fleet.connections.len()],
        })
    }

    /// Evaluate `derivative` (the plant's derivative at the state the next [`Self::compute_at`]
    /// takes: `BodyModel::state_derivative_in_at_with`) with a sink for the parts' drags it
    /// evaluates there; they are used only when every part's was handed over.
    pub(crate) fn keeping_drags<T>(&mut self, derivative: impl FnOnce(&mut DragSink<'_>) -> T) -> T {
        let mut sink = if self.shares_drag { DragSink::new(&mut self.drags) } else { DragSink::none() };
        let out = derivative(&mut sink);
        self.drags_set = sink.handed();
        out
    }

    /// Fill the vehicle records and connection loads at the state `x = [eta; nu]` and time `t`
    /// under `tau` with thrusts `f`, where the body accelerates at `nu_dot` (the model's
    /// `nu_dot_in` at that state and time: the integrator's first stage). Allocation-free.
    ///
    /// In a steady uniform current (or still water) the pose's sines, cosines and rotation are
    /// computed once for every vehicle and part (bit for bit what each part's own evaluation
    /// gives); otherwise every part samples the flow at its own place and time.
    pub(crate) fn compute(&mut self, plant: &Plant, fleet: &Fleet, x: &Vector12, t: f64, nu_dot: &Vector6, f: &[f64]) {
        let att = Attitude::of(&x.fixed_rows::<6>(0).into_owned());
        self.compute_at(plant, fleet, x, &att, t, nu_dot, f);
    }

    /// [`Self::compute`] with the attitude of the state's pose, `att = Attitude::of(eta)`, given
    /// (the engine shares it with the step's other users of that pose). Allocation-free.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn compute_at(
        &mut self,
        plant: &Plant,
        fleet: &Fleet,
        x: &Vector12,
        att: &Attitude,
        t: f64,
        nu_dot: &Vector6,
        f: &[f64],
    ) {
        let eta = &x.fixed_rows::<6>(0).into_owned();
        let nu = &x.fixed_rows::<6>(6).into_owned();
        let steady = plant.environment.steady_uniform();
        let drags_given = std::mem::replace(&mut self.drags_set, 0) == self.part_dynamics.len();
        for (v, wt) in fleet.vehicles.iter().zip(self.vehicle_thrust_o.iter_mut()) {
            *wt = fleet.propulsion.wrench_of(v.thrusters.clone(), f);
        }
        // (no records when the recorder asked for the connection loads only: `vehicles` is empty)
        for ((v, wt), rec) in fleet.vehicles.iter().zip(&self.vehicle_thrust_o).zip(self.vehicles.iter_mut()) {
            let s = member_state_at(&v.pose, eta, &att.rotation, nu, nu_dot);
            *rec = VehicleRecord {
                eta: s.eta,
                nu: s.nu,
                acceleration: s.acceleration,
                // own thrust wrench: about the vehicle origin, in its axes
                thrust_wrench: rotate_back(&v.pose.rotation, &wrench_about(wt, &v.pose.position)),
            };
        }
        if fleet.connections.is_empty() {
            return;
        }
        // the body's velocity relative to the water, the same for every part
        let rel = steady.as_ref().map(|vc| RelativeVelocity::at(att, nu, vc));
        for (((w, p), drag), _) in
            self.part_wrench.iter_mut().zip(&self.part_dynamics).zip(&self.drags).zip(&self.loaded).filter(|(_, l)| **l)
        {
            *w = match (&steady, &rel) {
                (Some(vc), Some(rel)) if drags_given => p.wrench_with_drag_at(eta, nu, nu_dot, vc, att, rel, drag),
                (Some(vc), _) => p.wrench_at(eta, nu, nu_dot, vc, att),
                (None, _) => p.wrench_in(eta, nu, nu_dot, &plant.environment, t),
            };
        }
        for ((load, joint), c) in self.loads.iter_mut().zip(self.joint_loads.iter_mut()).zip(&fleet.connections) {
            let (v, thrust) = (&fleet.vehicles[c.vehicle], &self.vehicle_thrust_o[c.vehicle]);
            *load = connection_load(&self.part_wrench, v.part, c.arm_part, thrust, &c.root);
            *joint = joint_load(&self.part_wrench, v.part, thrust, &c.joint);
        }
    }
}

/// `rotation6(r)^T w`: the wrench `w` (force, moment) from the axes `r` maps to back into them,
/// bit for bit nalgebra's 6x6 product (its zero blocks' signed-zero terms summed in: they can
/// only decide the sign of a zero).
#[inline]
fn rotate_back(r: &Matrix3, w: &Vector6) -> Vector6 {
    // row i of the transpose: sum over j of r_ji w_j, left to right as nalgebra sums it; the force
    // rows end with the three terms `0 w_3..5`, the moment rows start with `0 w_0..2` (sums of
    // signed zeros, which associate exactly)
    let dot = |i: usize, a: f64, b: f64, c: f64| r[(0, i)] * a + r[(1, i)] * b + r[(2, i)] * c;
    let zf = 0.0 * w[3] + 0.0 * w[4] + 0.0 * w[5];
    let zm = 0.0 * w[0] + 0.0 * w[1] + 0.0 * w[2];
    let moment = |i: usize| ((zm + r[(0, i)] * w[3]) + r[(1, i)] * w[4]) + r[(2, i)] * w[5];
    Vector6::new(
        dot(0, w[0], w[1], w[2]) + zf,
        dot(1, w[0], w[1], w[2]) + zf,
        dot(2, w[0], w[1], w[2]) + zf,
        moment(0),
        moment(1),
        moment(2),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::rotation6;
    use crate::model::kinematics::rotation_from_rpy_deg;

    #[test]
    fn rotate_back_is_bit_for_bit_the_6x6_product_signed_zeros_included() {
        let z = [0.0, -0.0, 1.5, -2.25, 1e-300, -3.0e5];
        for rpy in [[0.0, 0.0, 0.0], [0.0, 0.0, 180.0], [10.0, -20.0, 135.0], [90.0, 0.0, -90.0]] {
            let r = rotation_from_rpy_deg(rpy);
            for k in 0..6usize.pow(4) {
                // every combination of four of the values over the six components (cycled)
                let mut w = Vector6::zeros();
                for (i, wi) in w.iter_mut().enumerate() {
                    *wi = z[(k / 6usize.pow((i % 4) as u32) + i) % 6];
                }
                let a = rotate_back(&r, &w);
                let b = rotation6(&r).transpose() * w;
                assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "rpy {rpy:?} w {w}");
            }
        }
    }
}
