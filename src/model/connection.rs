//! Loads in the connections: the wrench each part needs to follow the combined body, and the
//! force and moment each manipulator must transmit.
//!
//! For a part `i` rigidly fixed in the combined body, Newton-Euler on that part alone gives the
//! wrench the rest of the structure must apply to it (about `O`, body axes):
//!
//! `w_i = M_i nu_dot + C_i(nu) nu + D_i(nu) nu + g_i(eta) - tau_thrust,i`
//!
//! with `M_i = M_RB,i + M_A,i`, `C_i`, `D_i`, `g_i` the part's own terms carried to `O` by the
//! composition rules ([`crate::model::composition`]). Summed over all parts this is the combined
//! body's equation of motion, so `sum_i w_i = 0` for the exactly composed body (a test checks it);
//! with the paper's diagonal reduction the sum is the part of the physics the reduced model drops.
//!
//! The **connection load** of manipulator `k`, which joins vehicle `j` to the payload, is the
//! wrench transmitted through the arm's payload-side root (its most loaded section): the sum of
//! `w_j` (vehicle) and `w_k` (the arm itself), with the moment taken about the root point. It is
//! reported as the force/moment the payload side applies to the arm-plus-vehicle, in body axes.

use crate::base::math::{Vector3, Vector6};
use crate::environment::Water;
use crate::model::composition::part_hydrodynamics_at_o;
use crate::model::dynamics::{BodyModel, ModelError, QuadraticDrag, RelativeVelocity};
use crate::model::hydrodynamics::Hydrodynamics;
use crate::model::kinematics::Attitude;
use crate::model::part::Part;
use crate::model::part_drag::PartDrag;
use crate::model::rigid_body::rigid_body_mass;

/// One part's dynamics about `O`: the part alone as a [`BodyModel`] (its own `M_RB`, `M_A`,
/// damping and hydrostatics carried to `O`), so that its wrench uses exactly the equations of
/// the combined body.
#[derive(Debug, Clone)]
pub struct PartDynamics {
    /// Part name.
    pub name: String,
    /// The part's terms about `O`.
    pub model: BodyModel,
}

impl PartDynamics {
    /// The part's terms carried to `O` (refused like any body whose mass matrix is not positive
    /// definite).
    pub fn from_part(p: &Part, free_surface: bool) -> Result<Self, ModelError> {
        Self::from_part_at(p, &part_hydrodynamics_at_o(p), free_surface)
    }

    /// [`Self::from_part`] with the part's hydrodynamics at `O` given (`at_o` =
    /// [`part_hydrodynamics_at_o`]`(p)`, e.g. from [`crate::model::composition::ComposedBody::parts_at_o`]).
    pub fn from_part_at(p: &Part, at_o: &Hydrodynamics, free_surface: bool) -> Result<Self, ModelError> {
        let r = p.pose.rotation;
        let cg = p.pose.transform_point(&p.cg);
        let inertia = r * p.inertia_cg * r.transpose();
        let model = BodyModel::new(
            p.mass,
            rigid_body_mass(p.mass, &cg, &inertia),
            *at_o,
            p.weight,
            p.buoyancy,
            cg,
            p.pose.transform_point(&p.cb),
        )?
        // the same drag as the plant's: at the part's own points, with its own velocity
        .with_part_drag(vec![PartDrag::new(p)]);
        // at a free surface the part's buoyancy and immersion follow its own wet hull, as in the plant
        let model = match (free_surface, &p.hull) {
            (true, Some(_)) => {
                let fs =
                    crate::model::free_surface::FreeSurface::new(std::slice::from_ref(p), std::slice::from_ref(at_o))
                        .map_err(|_| ModelError::NonFinite("hull"))?;
                model.with_free_surface(fs)
            }
            _ => model,
        };
        Ok(Self { name: p.name.clone(), model })
    }

    /// `M_i nu_dot + C_i(nu) nu + D_i(nu_r) nu_r + g_i(eta)` (without thrust), about `O`, with a
    /// constant NED current (see [`BodyModel::passive_forces`]).
    pub fn wrench(&self, eta: &Vector6, nu: &Vector6, nu_dot: &Vector6, current_ned: &Vector3) -> Vector6 {
        self.model.mass_matrix_at(eta) * nu_dot + self.model.passive_forces(eta, nu, current_ned)
    }
}

impl PartDynamics {
    /// [`Self::wrench`] with the pose's attitude terms given (`Attitude::of(eta)`, bit for bit the
    /// same result without the part's own trigonometry).
    #[inline]
    pub fn wrench_at(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        nu_dot: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
    ) -> Vector6 {
        let (m, passive) = self.model.mass_and_passive_at(eta, nu, current_ned, att);
        crate::base::mat6::mat6_vec6(&m, nu_dot) + passive
    }

    /// [`Self::wrench_at`] with the part's quadratic drag at the body's velocity relative to the
    /// water given (`drag`: its [`Self::drag`]'s `PartDrag::force` there, as the combined body's
    /// derivative at this state evaluated it): bit for bit the same, without evaluating it again.
    /// `rel` is `RelativeVelocity::at(att, nu, current_ned)`, the same for every part.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn wrench_with_drag_at(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        nu_dot: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
        rel: &RelativeVelocity,
        drag: &Vector6,
    ) -> Vector6 {
        self.model.wrench_with_drag_at(eta, nu, nu_dot, current_ned, att, rel, drag)
    }

    /// The part's quadratic drag (the one [`PartDrag`] of its model).
    pub fn drag(&self) -> Option<&PartDrag> {
        match self.model.quadratic_drag() {
            QuadraticDrag::Parts(d) if d.len() == 1 => Some(&d[0]),
            QuadraticDrag::Parts(_) | QuadraticDrag::Matrix => None,
        }
    }

    /// [`Self::wrench`] in `water` at time `t` (s): the part samples the flow at its own place.
    pub fn wrench_in(&self, eta: &Vector6, nu: &Vector6, nu_dot: &Vector6, water: &impl Water, t: f64) -> Vector6 {
        let (m, passive) = self.model.mass_and_passive_in(eta, nu, water, t);
        m * nu_dot + passive
    }
}

/// The load through a connection's vehicle-side joint: what the arm must apply to the vehicle
/// alone (part `vehicle_part`, thrust wrench `vehicle_thrust` about `O`) for it to follow the
/// body, `w_vehicle - thrust`, taken about the `joint` point (m, frame `O`).
pub fn joint_load(part_wrench: &[Vector6], vehicle_part: usize, vehicle_thrust: &Vector6, joint: &Vector3) -> Vector6 {
    wrench_about(&(part_wrench[vehicle_part] - vehicle_thrust), joint)
}

/// Move a wrench about `O` to the point `r`: same force, moment `m_O - r x f`.
pub fn wrench_about(w: &Vector6, r: &Vector3) -> Vector6 {
    let f = Vector3::new(w[0], w[1], w[2]);
    let m = Vector3::new(w[3], w[4], w[5]) - r.cross(&f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// The load through a connection whose arm is part `arm_part` and whose vehicle is part
/// `vehicle_part` with thrust wrench `vehicle_thrust` (about `O`): `w_vehicle + w_arm - thrust`
/// taken about the arm's payload-side `root` (m, frame `O`), given every part's wrench
/// `part_wrench` (about `O`, without thrust).
pub fn connection_load(
    part_wrench: &[Vector6],
    vehicle_part: usize,
    arm_part: usize,
    vehicle_thrust: &Vector6,
    root: &Vector3,
) -> Vector6 {
    let w = part_wrench[vehicle_part] + part_wrench[arm_part] - vehicle_thrust;
    wrench_about(&w, root)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Matrix3;
    use crate::model::kinematics::{rotation_from_rpy_deg, rzyx};
    use crate::model::part::{PartKind, Pose};
    use crate::model::shapes::{DragOverrides, Fluid, cylinder};

    #[test]
    fn a_wrench_with_its_drag_given_is_bit_for_bit_its_own() {
        let env = Fluid { rho: 1025.0, gravity: 9.81 };
        let mut c = cylinder("c", PartKind::Manipulator, 0.05, 0.8, 4.0, env, DragOverrides::default());
        c.pose = Pose { position: Vector3::new(0.7, -0.3, 0.1), rotation: rotation_from_rpy_deg([0.0, 30.0, 90.0]) };
        let p = PartDynamics::from_part(&c, false).unwrap();
        let eta = Vector6::new(1.0, 2.0, 3.0, 0.1, -0.2, 0.7);
        let nu = Vector6::new(0.4, -0.1, 0.05, 0.02, -0.03, 0.1);
        let nu_dot = Vector6::new(0.01, 0.02, -0.01, 0.001, 0.002, -0.003);
        let att = Attitude::of(&eta);
        for current in [Vector3::zeros(), Vector3::new(0.2, -0.1, 0.0)] {
            // the drag at the velocity relative to the water, as the body's derivative takes it
            let r: &Matrix3 = &rzyx(eta[3], eta[4], eta[5]);
            let vc = r.transpose() * current;
            let nu_r = Vector6::new(nu[0] - vc.x, nu[1] - vc.y, nu[2] - vc.z, nu[3], nu[4], nu[5]);
            let drag = p.drag().unwrap().force(&nu_r);
            let rel = RelativeVelocity::at(&att, &nu, &current);
            let a = p.wrench_with_drag_at(&eta, &nu, &nu_dot, &current, &att, &rel, &drag);
            let b = p.wrench_at(&eta, &nu, &nu_dot, &current, &att);
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "current {current}");
        }
    }
}
