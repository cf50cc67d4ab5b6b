//! Open-loop drivers: a constant generalized force, or constant per-thruster commands through
//! the thruster model.

use crate::base::error::Error;
use crate::base::math::{Vector3, Vector6, Vector12};
use crate::environment::{Environment, Water};
use crate::model::kinematics::Attitude;
use crate::propulsion::{CommandKind, Propulsion, ThrusterCommand, is_saturated};
use crate::record::RunEvent;
use crate::sim::engine::{Actuation, Driver};

/// A constant generalized force `tau` (body axes about `O`).
#[derive(Debug, Clone, Copy)]
pub struct ConstantTau(pub Vector6);

impl Driver for ConstantTau {
    fn thrusters(&self) -> usize {
        0
    }

    fn actuate(
        &mut self,
        _: usize,
        _: f64,
        _: &Vector12,
        _: &Attitude,
        a: &mut Actuation,
        _: &mut dyn FnMut(RunEvent),
    ) -> Result<(), Error> {
        a.tau = self.0;
        Ok(())
    }
}

/// Constant thruster commands: each step the thrust model gives the actual thrusts at the current
/// velocity (advance ratio), held over the step.
#[derive(Debug, Clone)]
pub struct ThrusterCommands<'a> {
    /// The thrusters.
    pub propulsion: &'a Propulsion,
    /// The commands.
    pub command: &'a ThrusterCommand,
    /// The water (its velocity at `O` gives the thrusters' advance speed).
    pub water: &'a Environment,
}

impl Driver for ThrusterCommands<'_> {
    fn thrusters(&self) -> usize {
        self.propulsion.len()
    }

    fn actuate(
        &mut self,
        _: usize,
        t: f64,
        x: &Vector12,
        att: &Attitude,
        a: &mut Actuation,
        _: &mut dyn FnMut(RunEvent),
    ) -> Result<(), Error> {
        let current_body = att.rotation.transpose() * water_velocity_at_o(self.water, x, t);
        let nu = x.fixed_rows::<6>(6).into_owned();
        a.tau = self.command.apply(self.propulsion, &nu, &current_body, &mut a.thrust);
        let p = self.propulsion;
        for (i, th) in p.thrusters().iter().enumerate() {
            // a force command has no shaft state: its saturation is the commanded force at a limit
            let (n, f_cmd) = match self.command.kind() {
                CommandKind::Force => (0.0, self.command.values()[i]),
                CommandKind::ShaftSpeed | CommandKind::Voltage => (self.command.shaft_speed(i), 0.0),
            };
            a.saturated[i] = is_saturated(false, th.model.max_shaft_speed, n, f_cmd, p.f_min()[i], p.f_max()[i]);
        }
        Ok(())
    }
}

/// The water's velocity (current plus waves) at `O` of the state `x` at time `t`, NED, m/s: what
/// the thrusters' advance speed is taken relative to (one point for the whole fleet).
#[inline]
pub(crate) fn water_velocity_at_o(water: &Environment, x: &Vector12, t: f64) -> Vector3 {
    if let Some(v) = water.steady_uniform() {
        return v;
    }
    let mut f = [crate::environment::FlowSample::default(); 1];
    water.sample_many(&[Vector3::new(x[0], x[1], x[2])], t, &mut f);
    f[0].velocity
}
