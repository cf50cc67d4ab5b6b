//! Typed records of a run, the contract between the simulation engine (which produces them),
//! the analysis (which measures them) and the output (which writes them).
//!
//! One [`StepRecord`] per integration step, borrowed from the engine's buffers (no allocation per
//! step). A [`Recorder`] receives them; it says how much of the per-vehicle and
//! per-connection detail it needs ([`DetailNeed`]), so runs that only need peaks skip that work.
//!
//! Layer: above `fleet`, below `sim` and `analysis`.

use crate::base::error::Error;
use crate::base::math::{Vector3, Vector6, Vector12};
use crate::navigation::Measurement;

/// Names of the [`VehicleRecord`] components in order (`eta`, `nu`, `acceleration`,
/// `thrust_wrench`): the per-vehicle column suffixes of the time series.
pub const VEHICLE_FIELDS: [&str; 24] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "u_dot", "v_dot", "w_dot", "p_dot", "q_dot",
    "r_dot", "tau_X", "tau_Y", "tau_Z", "tau_K", "tau_M", "tau_N",
];

/// Names of a connection's load components: at the payload-side root, then at the vehicle-side
/// joint (N and N m, body axes).
pub const CONNECTION_FIELDS: [&str; 12] =
    ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "joint_Fx", "joint_Fy", "joint_Fz", "joint_Mx", "joint_My", "joint_Mz"];

/// What the controller wanted at one step (closed-loop runs), on the tracked axes
/// `[x, y, z, psi]` ([`crate::base::dof::Axis`] order).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlRecord {
    /// Desired value `eta_d` per tracked axis (m, rad).
    pub desired: [f64; 4],
    /// Error `eta_d - eta` per tracked axis (psi wrapped to (-pi, pi]).
    pub error: [f64; 4],
    /// Band half-width of each tracked axis (m, rad): the tolerance or hold band.
    pub band: [f64; 4],
    /// Demanded generalized force `tau_d` (N, N m, body axes about `O`).
    pub tau_demand: Vector6,
}

/// One vehicle's motion and own thrust at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleRecord {
    /// Pose of the vehicle origin, NED (m, rad).
    pub eta: Vector6,
    /// Velocity in the vehicle's own axes at its origin (m/s, rad/s).
    pub nu: Vector6,
    /// Acceleration in its own axes (m/s^2, rad/s^2).
    pub acceleration: Vector6,
    /// Wrench of its own thrusters, its axes, about its origin (N, N m).
    pub thrust_wrench: Vector6,
}

/// The per-vehicle and per-connection detail of one step (computed only for recorders that ask).
#[derive(Debug, Clone, Copy)]
pub struct Detail<'a> {
    /// One per vehicle, in fleet order, when the recorder's [`DetailNeed`] is `Full`; empty
    /// when it asked for the connection loads only.
    pub vehicles: &'a [VehicleRecord],
    /// Load through each connection's payload-side root (N, N m, body axes), in fleet order.
    pub connection_loads: &'a [Vector6],
    /// Load through each connection's vehicle-side joint (N, N m, body axes), in fleet order.
    pub joint_loads: &'a [Vector6],
}

/// Everything known about one step at time `t`, before the integrator advances the state.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord<'a> {
    /// Step index, 0 at the initial state.
    pub step: usize,
    /// Time, s.
    pub t: f64,
    /// State `[eta; nu]` of the combined body.
    pub state: &'a Vector12,
    /// Generalized force applied over the coming step (N, N m, body axes about `O`).
    pub tau: &'a Vector6,
    /// Thrust of each thruster in column order, N (empty without thrusters).
    pub thrust: &'a [f64],
    /// Whether each thruster is saturated: shaft speed at its limit (see
    /// [`crate::propulsion::SATURATION_SHAFT_FRACTION`]) or allocated force at a limit.
    pub saturated: &'a [bool],
    /// The controller's view (closed-loop runs).
    pub control: Option<&'a ControlRecord>,
    /// Vehicle states and connection loads, when [`Recorder::detail_need`] asks and the body has a
    /// fleet.
    pub detail: Option<Detail<'a>>,
    /// At a free surface: how deep the highest point of any part is (m, negative when it sticks
    /// out) and which part (index in the composed body's part list); `None` also at a step
    /// whose clearance no recorder needs ([`Recorder::clearance_need`]).
    pub clearance: Option<(f64, usize)>,
    /// The water at `O`: the current (NED, m/s, without the waves' particle velocity) and the
    /// surface elevation above `O` (m, positive up; 0 under a calm surface).
    pub water: WaterAtO,
    /// The filter's view at `t` (runs with `[navigation] mode = "ekf"`): the estimate the
    /// controller used at this step and its covariance.
    pub navigation: Option<&'a NavigationRecord>,
    /// The measurements the sensors took at this step (at their own `t_valid`, before any
    /// latency or link), in vehicle and sensor order; empty in truth mode.
    pub measurements: &'a [Measurement],
}

/// The filter's estimate at one step (EKF runs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavigationRecord {
    /// Estimate `x_hat = [eta_hat; nu_hat]` of the combined body at `t` (after the measurements
    /// available by `t`, before the prediction to the next step), m, rad, m/s, rad/s.
    pub estimate: Vector12,
    /// Diagonal of its covariance `P`, same components squared.
    pub variance: Vector12,
    /// Normalised estimation error squared `(x - x_hat)^T P^-1 (x - x_hat)` against the true
    /// state (angles wrapped); chi-square with 12 degrees of freedom for a consistent filter.
    pub nees: f64,
}

/// The water at the body's origin `O` at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WaterAtO {
    /// Current, NED, m/s (the waves' particle velocity not included).
    pub current: Vector3,
    /// Surface elevation above `O`, m, positive up.
    pub elevation: f64,
}

/// What happened during a run, by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum EventKind {
    /// The thruster in this column stopped (plant).
    ThrusterFailed {
        /// Column in `T_a`.
        thruster: usize,
    },
    /// The allocation dropped this thruster's column at its update.
    AllocationReconfigured {
        /// Column in `T_a`.
        thruster: usize,
    },
    /// No command from the master reached this vehicle for the link's `timeout`: its
    /// thrusters went to the safe state (zero thrust) until the next command arrives.
    CommandLinkLost {
        /// Vehicle index (fleet order).
        vehicle: usize,
    },
    /// A command reached the vehicle again after a [`EventKind::CommandLinkLost`].
    CommandLinkRestored {
        /// Vehicle index (fleet order).
        vehicle: usize,
    },
}

/// An event at a time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RunEvent {
    /// Time, s.
    pub time: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// How much of the per-step detail ([`StepRecord::detail`]) a recorder needs; the engine
/// computes no more than that. Ordered: each level includes the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum DetailNeed {
    /// No detail (`StepRecord::detail` is `None`).
    #[default]
    Nothing,
    /// Each connection's loads at both ends of its arm; [`Detail::vehicles`] is empty (the
    /// vehicles' Euler angles, velocities and thrust wrenches are not computed).
    ConnectionLoads,
    /// The connection loads and every vehicle's record.
    Full,
}

/// Which steps' [`StepRecord::clearance`] a recorder needs (at a free surface). The engine
/// computes a step's clearance unless every recorder can do without it there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClearanceNeed {
    /// Every step's (the default).
    Every,
    /// Only a step's whose clearance may be shallower than this depth (m): a step that the
    /// engine shows to lie at least this deep (from a cheap lower bound on the clearance) may
    /// record `None`. `f64::NEG_INFINITY`: never; NaN: every step's, as [`Self::Every`].
    Below(f64),
}

impl ClearanceNeed {
    /// What two recorders fed the same records need together: the deeper of two depths, and
    /// every step's if either needs every step's (or gives NaN).
    pub fn and(self, other: Self) -> Self {
        match (self, other) {
            (Self::Below(a), Self::Below(b)) if !(a.is_nan() || b.is_nan()) => Self::Below(a.max(b)),
            _ => Self::Every,
        }
    }
}

/// A consumer of step records.
pub trait Recorder {
    /// How much of [`StepRecord::detail`] (vehicle states, connection loads) the recorder needs.
    fn detail_need(&self) -> DetailNeed {
        DetailNeed::Nothing
    }
    /// Which steps' [`StepRecord::clearance`] the recorder needs: every step's unless it says
    /// otherwise. Asked before each step.
    fn clearance_need(&self) -> ClearanceNeed {
        ClearanceNeed::Every
    }
    /// Receive one step. An error stops the run.
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error>;
    /// Receive an event (called before the record of the step at which it happens).
    fn event(&mut self, _e: &RunEvent) {}
}

/// Records nothing (benchmarks, final state only).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn clearance_need(&self) -> ClearanceNeed {
        ClearanceNeed::Below(f64::NEG_INFINITY)
    }
    fn record(&mut self, _r: &StepRecord<'_>) -> Result<(), Error> {
        Ok(())
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn detail_need(&self) -> DetailNeed {
        (**self).detail_need()
    }
    fn clearance_need(&self) -> ClearanceNeed {
        (**self).clearance_need()
    }
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        (**self).record(r)
    }
    fn event(&mut self, e: &RunEvent) {
        (**self).event(e)
    }
}

/// Two recorders fed the same records.
impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    fn detail_need(&self) -> DetailNeed {
        self.0.detail_need().max(self.1.detail_need())
    }
    fn clearance_need(&self) -> ClearanceNeed {
        self.0.clearance_need().and(self.1.clearance_need())
    }
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        self.0.record(r)?;
        self.1.record(r)
    }
    fn event(&mut self, e: &RunEvent) {
        self.0.event(e);
        self.1.event(e);
    }
}

#[cfg(test)]
mod tests {
    use super::ClearanceNeed::{Below, Every};

    #[test]
    fn two_recorders_need_the_deeper_depth_or_every_step() {
        assert_eq!(Below(-2.0).and(Below(1.5)), Below(1.5));
        assert_eq!(Below(1.5).and(Below(f64::NEG_INFINITY)), Below(1.5));
        assert_eq!(Below(f64::NEG_INFINITY).and(Below(f64::NEG_INFINITY)), Below(f64::NEG_INFINITY));
        for one in [Below(3.0), Below(f64::NEG_INFINITY), Every] {
            assert_eq!(one.and(Every), Every);
            assert_eq!(Every.and(one), Every);
            // a NaN depth asks for every step, whatever the other asks
            assert_eq!(one.and(Below(f64::NAN)), Every);
            assert_eq!(Below(f64::NAN).and(one), Every);
        }
    }
}
