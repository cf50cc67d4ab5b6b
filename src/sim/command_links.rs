//! The thruster commands of the non-master vehicles over the link: sent at each controller
//! update, held at the vehicle until the next arrives, and the **safe state** after a timeout.
//!
//! The master's own thrusters take the allocation's command at once. Every other vehicle has
//! one channel (the scenario's link spec, its own random stream); its thrusters run the last
//! command that arrived (zero before the first). When no command has arrived for the link's
//! `timeout`, the vehicle's thrusters are commanded to **zero thrust** (the safe state: a vehicle
//! that has lost its master stops pushing rather than keep an old command that may no longer
//! suit the motion) and a [`EventKind::CommandLinkLost`] is reported; the next command that
//! arrives restores it ([`EventKind::CommandLinkRestored`]). The master does not learn of it:
//! its allocation keeps counting on those thrusters.

use std::ops::Range;

use crate::base::error::Error;
use crate::comms::{CommunicationSettings, Link, LinkSpec};
use crate::fleet::Fleet;
use crate::record::{EventKind, RunEvent};
use crate::sim::navigation_loop::channel_seed;
use crate::sim::navigation_report::{ChannelPayload, ChannelReport};

/// Most thrusters one vehicle may have when its commands cross a link (the message is a fixed
/// array, so that sending allocates nothing).
pub const MAX_VEHICLE_THRUSTERS: usize = 16;

/// One vehicle's thruster commands, N, in its thruster order.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Command([f64; MAX_VEHICLE_THRUSTERS]);

struct Remote {
    vehicle: usize,
    columns: Range<usize>,
    link: Link<Command>,
    lost: bool,
    lost_since: f64,
}

/// The command channels of one run.
pub struct CommandLinks {
    remotes: Vec<Remote>,
    /// Per thruster column: whether its vehicle is behind the link.
    remote_column: Vec<bool>,
    master: usize,
    safe_time: f64,
}

/// Channel indices of the command links start here (the sensor channels count from 0), so that
/// no command channel shares a stream with a sensor channel.
const COMMAND_CHANNEL_BASE: u64 = 1 << 32;

impl CommandLinks {
    /// One channel per non-master vehicle of `fleet`.
    pub fn new(fleet: &Fleet, comm: &CommunicationSettings) -> Result<Self, Error> {
        comm.spec.validate().map_err(|e| Error::Refused(format!("communication: {e}")))?;
        if comm.master >= fleet.vehicles.len() {
            return Err(Error::Refused(format!(
                "communication: master index {} but {} vehicles",
                comm.master,
                fleet.vehicles.len()
            )));
        }
        let mut remotes = Vec::new();
        let mut remote_column = vec![false; fleet.propulsion.len()];
        for (v, vehicle) in fleet.vehicles.iter().enumerate() {
            if v == comm.master || vehicle.thrusters.is_empty() {
                continue;
            }
            if vehicle.thrusters.len() > MAX_VEHICLE_THRUSTERS {
                return Err(Error::Refused(format!(
                    "communication: vehicle {} has {} thrusters; commands over a link carry at most {MAX_VEHICLE_THRUSTERS}",
                    vehicle.name,
                    vehicle.thrusters.len()
                )));
            }
            let spec = LinkSpec { seed: channel_seed(comm.spec.seed, COMMAND_CHANNEL_BASE + v as u64), ..comm.spec };
            let link = Link::new(spec).map_err(|e| Error::Refused(format!("communication: {e}")))?;
            for col in vehicle.thrusters.clone() {
                if let Some(r) = remote_column.get_mut(col) {
                    *r = true;
                }
            }
            remotes.push(Remote { vehicle: v, columns: vehicle.thrusters.clone(), link, lost: false, lost_since: 0.0 });
        }
        Ok(Self { remotes, remote_column, master: comm.master, safe_time: 0.0 })
    }

    /// Send the allocation's commands `f_cmd` (all columns, N) at `t`.
    pub fn send(&mut self, t: f64, f_cmd: &[f64]) {
        for r in &mut self.remotes {
            let mut c = [0.0; MAX_VEHICLE_THRUSTERS];
            c[..r.columns.len()].copy_from_slice(&f_cmd[r.columns.clone()]);
            r.link.send(t, Command(c));
        }
    }

    /// At `t`: write into `f_held` (all columns) what each thruster runs: the master's from
    /// `f_cmd`, the others' from the last command that arrived, zero in the safe state. Returns
    /// whether any value changed.
    pub fn deliver(
        &mut self,
        t: f64,
        f_cmd: &[f64],
        f_held: &mut [f64],
        events: &mut dyn FnMut(RunEvent),
    ) -> Result<bool, Error> {
        if f_cmd.len() != f_held.len() || f_held.len() != self.remote_column.len() {
            return Err(Error::Model(format!(
                "command links: {} commands for {} thrusters",
                f_cmd.len(),
                f_held.len()
            )));
        }
        let mut changed = false;
        for ((h, c), remote) in f_held.iter_mut().zip(f_cmd).zip(&self.remote_column) {
            if !remote {
                changed |= *h != *c;
                *h = *c;
            }
        }
        for r in &mut self.remotes {
            if let Some(Command(c)) = r.link.receive(t) {
                for (k, col) in r.columns.clone().enumerate() {
                    changed |= f_held[col] != c[k];
                    f_held[col] = c[k];
                }
                if r.lost {
                    r.lost = false;
                    self.safe_time += t - r.lost_since;
                    events(RunEvent { time: t, kind: EventKind::CommandLinkRestored { vehicle: r.vehicle } });
                }
            } else if !r.lost && r.link.timed_out(t) {
                r.lost = true;
                r.lost_since = t;
                for col in r.columns.clone() {
                    changed |= f_held[col] != 0.0;
                    f_held[col] = 0.0;
                }
                events(RunEvent { time: t, kind: EventKind::CommandLinkLost { vehicle: r.vehicle } });
            }
        }
        Ok(changed)
    }

    /// Safe-state time so far, s, summed over vehicles (a vehicle still lost at `t_end` counts
    /// up to it).
    pub fn safe_state_time(&self, t_end: f64) -> f64 {
        self.safe_time + self.remotes.iter().filter(|r| r.lost).map(|r| t_end - r.lost_since).sum::<f64>()
    }

    /// Every command channel with its statistics.
    pub fn channels(&self) -> Vec<ChannelReport> {
        self.remotes
            .iter()
            .map(|r| ChannelReport {
                from: self.master,
                to: r.vehicle,
                payload: ChannelPayload::Commands,
                stats: r.link.stats(),
            })
            .collect()
    }
}
