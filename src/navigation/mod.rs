//! Navigation: seeded models of the sensors one vehicle carries (pressure depth, AHRS/IMU, DVL,
//! USBL fix, GNSS), polled on their own sample clocks from the vehicle's true state, and the
//! centralized EKF of the combined body ([`ekf`]) that estimates its state from them.
//!
//! Layer 3: may import `base`, `environment` and `model`; uses `base` (types, random numbers,
//! gravity) and `model` (rotations, member states) only. Nothing here knows about the
//! simulation engine, files or output.
//!
//! Conventions: SI units, NED earth frame (`z` down, `z = 0` the still-water surface), vehicle
//! and sensor axes forward-starboard-down (FRD), zyx Euler angles, radians. A sensor's
//! mounting is its position in vehicle axes and the rotation sensor axes -> vehicle axes.
//!
//! Each sensor is pure apart from its own state: its random stream (one [`SplitMix64`] per
//! sensor instance, seeded by [`stream_seed`] from the scenario seed, the vehicle index, the
//! sensor kind and the instance number) and, for the IMU and the depth sensor, its biases.
//! The same seed and the same sequence of truths give bit-identical measurements.
//!
//! [`SplitMix64`]: crate::base::random::SplitMix64

pub mod common;
pub mod ekf;
pub mod measurement;
pub mod sensors;
pub mod settings;
pub mod suite;

pub use common::{Mounting, SensorKind, VehicleTruth, stream_seed};
pub use measurement::{Measurement, MeasurementValue};
pub use sensors::{
    AhrsSensor, AhrsSpec, DepthSensor, DepthSpec, DvlLoss, DvlSensor, DvlSpec, GnssSensor, GnssSpec, UsblSensor,
    UsblSpec,
};
pub use settings::{EkfTuning, NavigationMode, NavigationSettings};
pub use suite::{Sensor, SensorSpec, SensorSuite, default_specs};
