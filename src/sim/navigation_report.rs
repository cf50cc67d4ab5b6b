//! What the navigation of a closed-loop run did, reported by the driver after the run: the
//! filter's counters, every link channel's statistics and the measurement counts.

use crate::comms::LinkStats;
use crate::navigation::ekf::EkfCounters;
use crate::navigation::{NavigationMode, SensorKind};

/// What one link channel carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ChannelPayload {
    /// One sensor's measurements, from the vehicle carrying it to the master.
    Sensor {
        /// The sensor's kind.
        sensor: SensorKind,
        /// Its instance among the sensors of that kind on the vehicle (0 first).
        instance: usize,
    },
    /// The thruster commands of one vehicle, from the master to it.
    Commands,
}

/// One channel of the link (one direction, one payload) and what it did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelReport {
    /// Sending vehicle (fleet order).
    pub from: usize,
    /// Receiving vehicle (fleet order).
    pub to: usize,
    /// What it carries.
    pub payload: ChannelPayload,
    /// Offered, delivered, lost, latency.
    pub stats: LinkStats,
}

/// The navigation and communication of one closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationReport {
    /// Truth or EKF.
    pub mode: NavigationMode,
    /// The filter's counters (EKF runs).
    pub ekf: Option<EkfCounters>,
    /// Every channel between the master and the other vehicles (empty with one vehicle).
    pub channels: Vec<ChannelReport>,
    /// Measurements the sensors took (EKF runs).
    pub measurements_taken: u64,
    /// Measurements that reached the filter (through the sensor latency and the link).
    pub measurements_delivered: u64,
    /// Seconds during which some vehicle's thrusters were in the safe state after a command
    /// link timeout (summed over vehicles).
    pub safe_state_time: f64,
}
