//! The one simulation engine: a fixed-step loop that asks a [`Driver`] for the input of each
//! step, hands a typed [`StepRecord`] to a [`Recorder`], and advances the plant by one checked
//! RK4 step ([`step_body_from`], its first stage shared with the detail). Open-loop and
//! closed-loop runs differ only in their driver.

use crate::base::dof::TAU_NAMES;
use crate::base::error::Error;
use crate::base::math::{Vector3, Vector6, Vector12};
use crate::environment::Environment;
use crate::fleet::Fleet;
use crate::model::kinematics::Attitude;
use crate::navigation::Measurement;
use crate::record::{
    ClearanceNeed, ControlRecord, Detail, DetailNeed, NavigationRecord, Recorder, RunEvent, StepRecord, WaterAtO,
};
use crate::sim::plant::{DetailBuffers, Plant};
use crate::sim::step::{DivergenceBounds, step_body_from};

/// Fixed step and length of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Step, s (> 0).
    pub dt: f64,
    /// Number of integration steps; `steps + 1` records are produced (t = 0 included).
    pub steps: usize,
}

/// The input of one step, written by the driver into buffers the engine owns.
#[derive(Debug, Clone)]
pub struct Actuation {
    /// Generalized force applied over the step (N, N m, body axes about `O`).
    pub tau: Vector6,
    /// Thrust per thruster, N (column order; empty without thrusters).
    pub thrust: Vec<f64>,
    /// Saturation flag per thruster.
    pub saturated: Vec<bool>,
    /// The controller's view, for closed-loop drivers.
    pub control: Option<ControlRecord>,
    /// The filter's estimate, for drivers that navigate with an EKF.
    pub navigation: Option<NavigationRecord>,
    /// The measurements the sensors took at this step (the driver clears and refills it; its
    /// capacity is reserved once, so no step allocates).
    pub measurements: Vec<Measurement>,
}

impl Actuation {
    /// Zeroed buffers for `thrusters` thrusters.
    pub fn new(thrusters: usize) -> Self {
        Self {
            tau: Vector6::zeros(),
            thrust: vec![0.0; thrusters],
            saturated: vec![false; thrusters],
            control: None,
            navigation: None,
            measurements: Vec::new(),
        }
    }
}

/// What decides the input of each step.
pub trait Driver {
    /// Number of thrusters whose thrust the driver reports (0 for a generalized-force driver).
    fn thrusters(&self) -> usize;

    /// Write the input for step `k` at time `t` from state `x` into `act`; report events through
    /// `events`. Called once per step, in order, including the last record (`k == steps`). `att`
    /// is the attitude of the state's pose, `Attitude::of(eta)` (the engine computes it once for
    /// every user of that pose in the step).
    fn actuate(
        &mut self,
        k: usize,
        t: f64,
        x: &Vector12,
        att: &Attitude,
        act: &mut Actuation,
        events: &mut dyn FnMut(RunEvent),
    ) -> Result<(), Error>;
}

/// The depth of `O` below which no thruster of `fleet` can be at or above the surface of `water`:
/// the farthest thruster's distance from `O` plus the surface's [`Environment::elevation_bound`],
/// with a relative margin of 1e-9 for the round-off of a thruster's computed depth (a few ulps of
/// that distance). `None` when a value is not finite (then every step tests every thruster).
fn thrusters_deep_below(fleet: &Fleet, water: &Environment) -> Option<f64> {
    let reach = fleet.propulsion.thrusters().iter().map(|th| th.position.norm()).fold(0.0, f64::max);
    let depth = (reach + water.elevation_bound()) * (1.0 + 1e-9);
    depth.is_finite().then_some(depth)
}

/// A thruster whose disk centre is at or above the local water surface (the wave elevation above
/// it) gives no thrust (no ventilation loss is modelled below it: no source was found for these
/// thrusters); recomputes `tau`. `r` is the pose's body -> NED rotation (`rzyx` of its angles).
/// With `O` deeper than `deep_below` ([`thrusters_deep_below`]) no thruster is tested: none can
/// be out of the water.
fn emerged_thrusters_off(
    eta: &crate::base::math::Vector6,
    r: &crate::base::math::Matrix3,
    fleet: &Fleet,
    water: &Environment,
    deep_below: Option<f64>,
    t: f64,
    act: &mut Actuation,
) {
    // a generalized-force driver (no thrusters in its actuation) applies its force as given
    if act.thrust.len() != fleet.propulsion.len() {
        return;
    }
    if deep_below.is_some_and(|d| eta[2] > d) {
        return;
    }
    let mut changed = false;
    for (j, th) in fleet.propulsion.thrusters().iter().enumerate() {
        let p = Vector3::new(eta[0], eta[1], eta[2]) + r * th.position;
        let depth = p.z + water.elevation_at(p.x, p.y, t);
        if depth <= 0.0 && act.thrust[j] != 0.0 {
            act.thrust[j] = 0.0;
            changed = true;
        }
    }
    if changed {
        act.tau = fleet.propulsion.wrench(&act.thrust);
    }
}

/// Run `clock.steps` steps of `plant` from `x0` under `driver`, feeding every step to
/// `recorder`; returns the final state. `fleet` gives the vehicles and connections whose
/// detail a recorder may ask for (none for an explicit body). Allocation-free per step.
///
/// Not inlined: one function per driver and recorder, which the instruction counts of
/// `scripts/campaign-cost.sh` and `scripts/step-code-size.sh` collect by its name (inlined into
/// its caller, as one codegen unit compiles it, it had no symbol of its own).
#[inline(never)]
pub fn simulate(
    plant: &Plant,
    fleet: Option<&Fleet>,
    clock: Clock,
    x0: &Vector12,
    driver: &mut impl Driver,
    recorder: &mut impl Recorder,
) -> Result<Vector12, Error> {
    let mut act = Actuation::new(driver.thrusters());
    let mut detail = match (fleet, recorder.detail_need()) {
        (Some(_), DetailNeed::Nothing) | (None, _) => None,
        (Some(f), need) => Some(DetailBuffers::new(plant, f, need == DetailNeed::Full)?),
    };
    let bounds = DivergenceBounds::default();
    let thrusters_deep = fleet.and_then(|f| thrusters_deep_below(f, &plant.environment));
    let elevation_bound = plant.environment.elevation_bound();
    let mut x = *x0;
    for k in 0..=clock.steps {
        let t = k as f64 * clock.dt;
        let eta = x.fixed_rows::<6>(0).into_owned();
        // the pose's sines, cosines and rotation, computed once per step for everything that uses
        // them at the step's start (bit for bit each one's own): the driver, the free surface,
        // the first stage and the detail
        let att = Attitude::of(&eta);
        driver.actuate(k, t, &x, &att, &mut act, &mut |e| recorder.event(&e))?;
        if let Some(i) = act.tau.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("the applied force component {} at t = {t} s is {}", TAU_NAMES[i], act.tau[i]),
            });
        }
        if let Some(c) = &act.control
            && let Some(i) = c.tau_demand.iter().position(|v| !v.is_finite())
        {
            return Err(Error::NonFinite {
                what: format!("the controller's demand {} at t = {t} s is {}", TAU_NAMES[i], c.tau_demand[i]),
            });
        }
        // thrusters out of the water stop before anything uses the step's force
        let clearance = if plant.free_surface {
            if let Some(f) = fleet {
                emerged_thrusters_off(&eta, &att.rotation, f, &plant.environment, thrusters_deep, t, &mut act);
            }
            // a step provably at least as deep as every recorder asks takes no clearance
            let skip = match recorder.clearance_need() {
                ClearanceNeed::Every => false,
                ClearanceNeed::Below(depth) => {
                    plant.model.clearance_floor(&eta, &att, elevation_bound).is_some_and(|floor| floor >= depth)
                }
            };
            if skip { None } else { plant.model.clearance_in(&eta, &att, &plant.environment, t) }
        } else {
            None
        };
        // the derivative at the start of the step: the integrator's first stage, and the body's
        // acceleration the detail needs (evaluated once for both)
        let k1 = match &mut detail {
            // the parts' drags it evaluates serve the detail's part wrenches too
            Some(b) => b.keeping_drags(|sink| {
                plant.model.state_derivative_in_at_with(&x, &act.tau, &plant.environment, t, &att, sink)
            }),
            None => plant.model.state_derivative_in_at(&x, &act.tau, &plant.environment, t, &att),
        };
        let d = match (&mut detail, fleet) {
            (Some(b), Some(f)) => {
                b.compute_at(plant, f, &x, &att, t, &k1.fixed_rows::<6>(6).into_owned(), &act.thrust);
                Some(Detail { vehicles: &b.vehicles, connection_loads: &b.loads, joint_loads: &b.joint_loads })
            }
            _ => None,
        };
        recorder.record(&StepRecord {
            step: k,
            t,
            state: &x,
            tau: &act.tau,
            thrust: &act.thrust,
            saturated: &act.saturated,
            control: act.control.as_ref(),
            detail: d,
            clearance,
            water: {
                let o = Vector3::new(x[0], x[1], x[2]);
                WaterAtO {
                    current: plant.environment.current_at(&o, t),
                    elevation: plant.environment.elevation_at(o.x, o.y, t),
                }
            },
            navigation: act.navigation.as_ref(),
            measurements: &act.measurements,
        })?;
        if k == clock.steps {
            break;
        }
        x = step_body_from(&plant.model, &x, &k1, &act.tau, &plant.environment, t, clock.dt, &bounds)?;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::rzyx;

    /// One vehicle with seven thrusters at assorted places (the farthest 1.9 m from `O`, up and
    /// aft), in still water and under a regular wave of 0.8 m.
    fn fleet_and_water(waves: bool) -> (Fleet, Environment) {
        use crate::base::math::Matrix3;
        use crate::fleet::Vehicle;
        use crate::model::part::Pose;
        use crate::propulsion::{KtCurve, Propulsion, ThrustModel, Thruster};
        let model = ThrustModel {
            diameter: 0.2,
            rho: 1025.0,
            kt_forward: KtCurve::Polynomial(vec![0.5, -0.66, -0.25, 0.24]),
            kt_reverse: KtCurve::Polynomial(vec![-0.025, -0.28, -0.17, 0.15]),
            loss_forward: 0.75,
            loss_reverse: 0.55,
            max_shaft_speed: 35.0,
            motor_time_constant: 0.2,
            wake_fraction: 0.0,
            max_voltage: None,
        };
        let places = [
            [0.5, 0.3, 0.1],
            [0.5, -0.3, 0.1],
            [-0.6, 0.2, -0.15],
            [-0.6, -0.2, -0.15],
            [0.0, 0.7, 0.0],
            [-1.5, 0.4, -1.1],
            [0.2, 0.0, 0.4],
        ];
        let thrusters: Vec<Thruster> = places
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let dir = Vector3::new(1.0, 0.2 * i as f64, 0.1).normalize();
                Thruster::new(&format!("V.t{i}"), Vector3::from(*p), dir, model.clone()).unwrap()
            })
            .collect();
        let n = thrusters.len();
        let vehicle = Vehicle {
            name: "V".into(),
            pose: Pose { position: Vector3::zeros(), rotation: Matrix3::identity() },
            part: 0,
            thrusters: 0..n,
        };
        let fleet = Fleet::new(vec![vehicle], vec![], Propulsion::new(thrusters).unwrap(), 1).unwrap();
        let water = if waves {
            use crate::environment::waves::{SeaSpec, Spectrum, WaveField};
            let sea = SeaSpec {
                spectrum: Spectrum::Regular { height: 0.8, period: 6.0 },
                direction: 0.3,
                spreading: 0.0,
                components: 1,
                seed: 1,
                water_depth: 1000.0,
            };
            let field = WaveField::new(&sea).unwrap();
            Environment::new(crate::environment::current::Current::still(), Some(field), 1000.0).unwrap()
        } else {
            Environment::still()
        };
        (fleet, water)
    }

    #[test]
    fn the_deep_shortcut_never_changes_which_thrusters_are_out_of_the_water() {
        for waves in [false, true] {
            let (fleet, water) = fleet_and_water(waves);
            let deep = thrusters_deep_below(&fleet, &water).unwrap();
            let reach = fleet.propulsion.thrusters().iter().map(|th| th.position.norm()).fold(0.0, f64::max);
            assert!(deep > reach && deep < reach + water.elevation_bound() + 1e-6, "waves {waves}: {deep} m");
            let n = fleet.propulsion.len();
            let (mut emerged_near, mut tested) = (0, 0);
            // poses whose O is from 0.3 m above the bound to 0.3 m below it, every attitude
            // on a grid (the farthest thruster pointing up among them), at several instants
            for k in 0..2000 {
                let z = deep + 0.3 * ((k % 41) as f64 / 20.0 - 1.0);
                let (phi, theta, psi) =
                    ((k % 7) as f64 * 0.9 - 2.7, (k % 11) as f64 * 0.28 - 1.4, (k % 13) as f64 * 0.5);
                let eta = Vector6::new(0.3 * (k % 5) as f64, -0.2 * (k % 3) as f64, z, phi, theta, psi);
                let r = rzyx(phi, theta, psi);
                let t = 0.7 * (k % 17) as f64;
                let mut with = Actuation::new(n);
                with.thrust.iter_mut().enumerate().for_each(|(j, f)| *f = 10.0 + j as f64);
                with.tau = fleet.propulsion.wrench(&with.thrust);
                let mut without = with.clone();
                emerged_thrusters_off(&eta, &r, &fleet, &water, Some(deep), t, &mut with);
                emerged_thrusters_off(&eta, &r, &fleet, &water, None, t, &mut without);
                assert_eq!(with.thrust, without.thrust, "waves {waves}, eta {eta}, t {t}");
                assert_eq!(with.tau, without.tau);
                tested += 1;
                if z < deep && without.thrust.contains(&0.0) {
                    emerged_near += 1;
                }
            }
            // the bound is not loose: just above it some pose lifts a thruster out
            assert!(emerged_near > 0, "waves {waves}: no pose near the bound had a thruster out ({tested} tested)");
        }
    }
}
