//! Communication between the vehicles: a message link with latency, jitter, loss, a rate limit
//! and a timeout, seeded and allocation-free once built.
//!
//! The centralized controller runs on one vehicle; the others' sensor data and the thruster
//! commands for them cross a [`Link`] (one per direction and vehicle). The model of one
//! direction ([`LinkSpec`]):
//!
//! - **Pacing.** The transmitter puts at most one message on the channel per `1 / rate` s. A
//!   message offered while the channel is busy waits in a one-message slot, and a newer offer
//!   replaces it (the older is dropped, [`LinkStats::dropped_by_rate`]): like a modem driver that
//!   sends the latest command rather than a backlog of stale ones. The waiting message goes out
//!   at the exact moment the channel frees, whatever the caller's step.
//! - **Loss.** Each transmitted message is lost with probability `loss`, independently.
//! - **Delay.** A message transmitted at `t_s` arrives at `t_s + latency + J`, with
//!   `J ~ Exponential(mean jitter)` (mean and standard deviation `jitter`, median
//!   `jitter ln 2`, never negative): `latency` is the floor (airtime and propagation), `J` the
//!   random extra of detection, decoding and channel access. Deliveries stay **in order**, as on
//!   an acoustic modem that decodes one packet after the other: a message whose draw would
//!   overtake the previous one arrives with it instead.
//! - **Receiving.** `receive(t)` hands out the newest message that arrived by `t` and was not
//!   handed out before; older arrivals are superseded (a controller wants the latest sample or
//!   command). The receiver sees a message at its first call at or after the arrival time.
//! - **Timeout.** `timed_out(t)` is `true` once `timeout` s passed since the last arrival (since
//!   `t = 0` before the first).
//! - **Time.** Simulation time in s; calls come in non-decreasing `t` (a decreasing or
//!   non-finite `t` is refused with a [`TimeError`], counted in [`LinkStats::rejected`]). Times
//!   within [`TIME_TOLERANCE`] (1 ns) count as equal, so that the rounding of `t = k dt` does
//!   not move an event by a whole step.
//! - **Randomness.** One [`SplitMix64`](crate::base::random::SplitMix64) per link, seeded by
//!   `seed`; each transmission draws two uniforms, the loss first, then the jitter (also for a
//!   lost message), so the same seed gives the same deliveries on every machine.
//! - **Memory.** The in-flight messages live in a ring allocated in the constructor
//!   ([`LinkSpec::in_flight_capacity`], at most [`MAX_CAPACITY`]); nothing allocates afterwards.
//!   A full ring evicts its oldest message ([`LinkStats::overflowed`]).
//!
//! [`LinkSpec::ideal`] is no link at all (same step, same bits); [`LinkSpec::tether`] and
//! [`LinkSpec::acoustic`] carry their sources and assumptions in their docs.

pub mod link;
pub mod ring;
pub mod settings;
pub mod spec;
pub mod stats;

#[cfg(test)]
mod tests;

pub use link::{Delivery, Link, MAX_CAPACITY, SendOutcome, TIME_TOLERANCE, TimeError};
pub use settings::{CommunicationSettings, LinkPreset};
pub use spec::{LinkSpec, SOUND_SPEED};
pub use stats::LinkStats;
