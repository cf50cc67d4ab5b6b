//! The column layout of `timeseries.csv`, derived from the run's structure (closed loop or not,
//! the fleet's thrusters, vehicles and connections). Every reader finds a column by its index
//! from here; the names exist only for the CSV header.
//!
//! Order: `t`; the state `x y z phi theta psi u v w p q r`; closed loop: desired `x_d y_d z_d
//! psi_d`, errors `e_x .. e_psi`, bands `tol_x .. tol_psi`; the applied force `X .. N`; closed
//! loop: the demand `X_d .. N_d`; one column per thruster (`V1.lat`, ...); closed loop with a
//! fleet: per vehicle [`VEHICLE_FIELDS`] (`V1.x .. V1.tau_N`) and per connection
//! [`CONNECTION_FIELDS`] (`arm1.Fx .. arm1.Mz`); the water at `O` ([`WATER_FIELDS`]:
//! `current_n current_e current_d wave_elevation`); last, for a closed-loop run with
//! `[navigation] mode = "ekf"`, the filter's estimate `x_hat .. r_hat`, the diagonal of its
//! covariance `P_x .. P_r` and the `nees`.

use crate::base::dof::{Axis, ETA_NAMES, NU_NAMES, TAU_NAMES};
use crate::base::error::Error;
use crate::navigation::NavigationMode;
use crate::record::{DetailNeed, StepRecord};
use crate::scenario::{Control, Scenario};

pub use crate::record::{CONNECTION_FIELDS, VEHICLE_FIELDS};

/// The water columns, last in every layout: the current at `O` (NED, m/s, without the waves'
/// particle velocity) and the surface elevation above `O` (m, positive up).
pub const WATER_FIELDS: [&str; 4] = ["current_n", "current_e", "current_d", "wave_elevation"];

/// Number of navigation columns of an EKF run: 12 estimates, 12 variances and the NEES.
pub const NAVIGATION_COLUMNS: usize = 25;

/// What a run records, in which column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ColumnLayout {
    /// Whether the controller's view (desired, errors, bands, demand) is recorded.
    pub closed_loop: bool,
    /// Thruster display names, column order of `T_a`.
    pub thrusters: Vec<String>,
    /// Vehicle display names (their detail is recorded for closed-loop runs).
    pub vehicles: Vec<String>,
    /// Connection display names.
    pub connections: Vec<String>,
    /// Whether the filter's estimate, variances and NEES are recorded (closed-loop EKF runs).
    pub navigation: bool,
}

impl ColumnLayout {
    /// The layout of a run of `s`.
    pub fn for_scenario(s: &Scenario) -> Self {
        let closed_loop = matches!(s.control, Control::ClosedLoop(_));
        let fleet = s.fleet();
        let thrusters = match (&s.control, fleet) {
            (Control::OpenLoop { .. }, _) | (_, None) => Vec::new(),
            (_, Some(f)) => f.propulsion.names(),
        };
        let (vehicles, connections) = match (closed_loop, fleet) {
            (true, Some(f)) => (
                f.vehicles.iter().map(|v| v.name.clone()).collect(),
                f.connections.iter().map(|c| c.name.clone()).collect(),
            ),
            _ => (Vec::new(), Vec::new()),
        };
        let navigation = closed_loop && s.navigation.mode == NavigationMode::Ekf;
        Self { closed_loop, thrusters, vehicles, connections, navigation }
    }

    /// Column of the time, s.
    pub const T: usize = 0;

    /// Column of state component `i` (0..12: `eta` then `nu`).
    pub fn state(&self, i: usize) -> usize {
        1 + i
    }

    fn control_base(&self) -> usize {
        13
    }

    /// Column of the desired value of `axis` (closed loop).
    pub fn desired(&self, axis: Axis) -> Option<usize> {
        self.closed_loop.then(|| self.control_base() + axis.index())
    }

    /// Column of the error of `axis` (closed loop).
    pub fn error(&self, axis: Axis) -> Option<usize> {
        self.closed_loop.then(|| self.control_base() + 4 + axis.index())
    }

    /// Column of the band half-width of `axis` (closed loop).
    pub fn band(&self, axis: Axis) -> Option<usize> {
        self.closed_loop.then(|| self.control_base() + 8 + axis.index())
    }

    /// Column of the applied force component `dof` (0..6).
    pub fn tau(&self, dof: usize) -> usize {
        self.control_base() + if self.closed_loop { 12 } else { 0 } + dof
    }

    /// Column of the demanded force component `dof` (closed loop).
    pub fn tau_demand(&self, dof: usize) -> Option<usize> {
        self.closed_loop.then(|| self.tau(0) + 6 + dof)
    }

    fn thruster_base(&self) -> usize {
        self.tau(0) + if self.closed_loop { 12 } else { 6 }
    }

    /// Column of thruster `j`'s thrust, N.
    pub fn thruster(&self, j: usize) -> usize {
        self.thruster_base() + j
    }

    /// Column of field `k` ([`VEHICLE_FIELDS`]) of vehicle `v`.
    pub fn vehicle(&self, v: usize, k: usize) -> usize {
        self.thruster_base() + self.thrusters.len() + v * VEHICLE_FIELDS.len() + k
    }

    /// Column of component `k` ([`CONNECTION_FIELDS`]) of connection `c`.
    pub fn connection(&self, c: usize, k: usize) -> usize {
        self.vehicle(self.vehicles.len(), 0) + c * CONNECTION_FIELDS.len() + k
    }

    /// Column of water field `k` ([`WATER_FIELDS`]).
    pub fn water(&self, k: usize) -> usize {
        self.connection(self.connections.len(), 0) + k
    }

    fn navigation_base(&self) -> usize {
        self.water(WATER_FIELDS.len())
    }

    /// Column of the estimate of state component `i` (0..12; EKF runs).
    pub fn estimate(&self, i: usize) -> Option<usize> {
        (self.navigation && i < 12).then(|| self.navigation_base() + i)
    }

    /// Column of the variance `P_ii` of state component `i` (0..12; EKF runs).
    pub fn variance(&self, i: usize) -> Option<usize> {
        (self.navigation && i < 12).then(|| self.navigation_base() + 12 + i)
    }

    /// Column of the NEES (EKF runs).
    pub fn nees(&self) -> Option<usize> {
        self.navigation.then(|| self.navigation_base() + 24)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.navigation_base() + if self.navigation { NAVIGATION_COLUMNS } else { 0 }
    }

    /// The CSV header names, in column order.
    pub fn names(&self) -> Vec<String> {
        let mut c = vec!["t".to_string()];
        c.extend(ETA_NAMES.iter().chain(NU_NAMES.iter()).map(|s| s.to_string()));
        if self.closed_loop {
            for prefix in ["", "e_", "tol_"] {
                for a in Axis::ALL {
                    c.push(if prefix.is_empty() { format!("{a}_d") } else { format!("{prefix}{a}") });
                }
            }
        }
        c.extend(TAU_NAMES.iter().map(|s| s.to_string()));
        if self.closed_loop {
            c.extend(TAU_NAMES.iter().map(|s| format!("{s}_d")));
        }
        c.extend(self.thrusters.iter().cloned());
        for v in &self.vehicles {
            c.extend(VEHICLE_FIELDS.iter().map(|k| format!("{v}.{k}")));
        }
        for a in &self.connections {
            c.extend(CONNECTION_FIELDS.iter().map(|k| format!("{a}.{k}")));
        }
        c.extend(WATER_FIELDS.iter().map(|s| s.to_string()));
        if self.navigation {
            let state = || ETA_NAMES.iter().chain(NU_NAMES.iter());
            c.extend(state().map(|s| format!("{s}_hat")));
            c.extend(state().map(|s| format!("P_{s}")));
            c.push("nees".to_string());
        }
        c
    }

    /// Write record `r` into `row` (`width()` values). Errors when the record lacks what the
    /// layout expects (the controller's view, the thrusts, the vehicle and connection detail, or
    /// the filter's estimate).
    pub fn fill(&self, r: &StepRecord<'_>, row: &mut [f64]) -> Result<(), Error> {
        let missing = |what: &str| Error::Model(format!("the record at t = {} s has no {what}", r.t));
        row[Self::T] = r.t;
        row[1..13].copy_from_slice(r.state.as_slice());
        if self.closed_loop {
            let c = r.control.ok_or_else(|| missing("controller values"))?;
            let b = self.control_base();
            row[b..b + 4].copy_from_slice(&c.desired);
            row[b + 4..b + 8].copy_from_slice(&c.error);
            row[b + 8..b + 12].copy_from_slice(&c.band);
            let d = self.tau(0) + 6;
            row[d..d + 6].copy_from_slice(c.tau_demand.as_slice());
        }
        let t0 = self.tau(0);
        row[t0..t0 + 6].copy_from_slice(r.tau.as_slice());
        if r.thrust.len() < self.thrusters.len() {
            return Err(missing("thrust for every thruster"));
        }
        let th = self.thruster_base();
        row[th..th + self.thrusters.len()].copy_from_slice(&r.thrust[..self.thrusters.len()]);
        if !self.vehicles.is_empty() || !self.connections.is_empty() {
            let d = r.detail.ok_or_else(|| missing("vehicle and connection detail"))?;
            if d.vehicles.len() != self.vehicles.len()
                || d.connection_loads.len() != self.connections.len()
                || d.joint_loads.len() != self.connections.len()
            {
                return Err(missing("detail for every vehicle and connection"));
            }
            for (v, rec) in d.vehicles.iter().enumerate() {
                let b = self.vehicle(v, 0);
                row[b..b + 6].copy_from_slice(rec.eta.as_slice());
                row[b + 6..b + 12].copy_from_slice(rec.nu.as_slice());
                row[b + 12..b + 18].copy_from_slice(rec.acceleration.as_slice());
                row[b + 18..b + 24].copy_from_slice(rec.thrust_wrench.as_slice());
            }
            for (c, (w, j)) in d.connection_loads.iter().zip(d.joint_loads).enumerate() {
                let b = self.connection(c, 0);
                row[b..b + 6].copy_from_slice(w.as_slice());
                row[b + 6..b + 12].copy_from_slice(j.as_slice());
            }
        }
        let w = self.water(0);
        row[w..w + 3].copy_from_slice(r.water.current.as_slice());
        row[w + 3] = r.water.elevation;
        if self.navigation {
            let n = r.navigation.ok_or_else(|| missing("navigation estimate"))?;
            let b = self.navigation_base();
            row[b..b + 12].copy_from_slice(n.estimate.as_slice());
            row[b + 12..b + 24].copy_from_slice(n.variance.as_slice());
            row[b + 24] = n.nees;
        }
        Ok(())
    }
}

/// One column of `timeseries.csv` as described in `timeseries.schema.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ColumnInfo {
    /// Header name.
    pub name: String,
    /// SI unit (`s`, `m`, `rad`, `m/s`, `rad/s`, `m/s^2`, `rad/s^2`, `N`, `N m`).
    pub unit: &'static str,
    /// Frame or reference the value is expressed in.
    pub frame: &'static str,
    /// What it is.
    pub description: String,
}

/// The schema document: conventions and every column.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Schema {
    /// The file described.
    pub file: &'static str,
    /// Which steps have a row.
    pub rows: &'static str,
    /// Frame and sign conventions, once.
    pub conventions: &'static str,
    /// The columns in file order.
    pub columns: Vec<ColumnInfo>,
}

/// Units of the 6 generalized-force components.
const TAU_UNITS: [&str; 6] = ["N", "N", "N", "N m", "N m", "N m"];
/// Units of the pose `eta`.
const ETA_UNITS: [&str; 6] = ["m", "m", "m", "rad", "rad", "rad"];
/// Units of the velocity `nu`.
const NU_UNITS: [&str; 6] = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"];
/// Units of the variance of the pose estimate.
const SQ_ETA_UNITS: [&str; 6] = ["m^2", "m^2", "m^2", "rad^2", "rad^2", "rad^2"];
/// Units of the variance of the velocity estimate.
const SQ_NU_UNITS: [&str; 6] = ["m^2/s^2", "m^2/s^2", "m^2/s^2", "rad^2/s^2", "rad^2/s^2", "rad^2/s^2"];
/// Units of the acceleration `nu_dot`.
const ACC_UNITS: [&str; 6] = ["m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"];

impl ColumnLayout {
    /// Unit, frame and meaning of every column, in column order (the same order as
    /// [`Self::names`]).
    pub fn schema(&self) -> Schema {
        let names = self.names();
        let mut cols: Vec<ColumnInfo> = Vec::with_capacity(names.len());
        let mut push = |unit: &'static str, frame: &'static str, description: String| {
            let name = names[cols.len()].clone();
            cols.push(ColumnInfo { name, unit, frame, description });
        };
        push("s", "-", "simulation time".into());
        for i in 0..6 {
            push(ETA_UNITS[i], "NED earth frame", format!("pose of the combined body's origin O: {}", ETA_NAMES[i]));
        }
        for i in 0..6 {
            push(NU_UNITS[i], "body axes of O", format!("velocity of the combined body: {}", NU_NAMES[i]));
        }
        if self.closed_loop {
            let unit = |a: Axis| if a == Axis::Psi { "rad" } else { "m" };
            for a in Axis::ALL {
                push(unit(a), "NED earth frame", format!("desired {a} (the reference)"));
            }
            for a in Axis::ALL {
                let wrapped = if a == Axis::Psi { " (wrapped to (-pi, pi])" } else { "" };
                push(unit(a), "NED earth frame", format!("tracking error {a}_d - {a}{wrapped}"));
            }
            for a in Axis::ALL {
                push(unit(a), "NED earth frame", format!("tolerance or hold band half-width of {a}"));
            }
        }
        for i in 0..6 {
            push(TAU_UNITS[i], "body axes, about O", format!("applied thruster generalized force {}", TAU_NAMES[i]));
        }
        if self.closed_loop {
            for i in 0..6 {
                push(TAU_UNITS[i], "body axes, about O", format!("controller demand {}", TAU_NAMES[i]));
            }
        }
        for t in &self.thrusters {
            push(
                "N",
                "along the thruster's direction",
                format!("delivered thrust of {t}, positive along its `direction` (parameter file)"),
            );
        }
        for v in &self.vehicles {
            for (k, f) in VEHICLE_FIELDS.iter().enumerate() {
                let (unit, frame, what) = match k / 6 {
                    0 => (ETA_UNITS[k], "NED earth frame", "pose of the vehicle origin"),
                    1 => (NU_UNITS[k - 6], "the vehicle's own axes", "velocity of the vehicle"),
                    2 => (ACC_UNITS[k - 12], "the vehicle's own axes", "acceleration of the vehicle"),
                    _ => (TAU_UNITS[k - 18], "the vehicle's own axes, about its origin", "wrench of its own thrusters"),
                };
                push(unit, frame, format!("{v}: {what} ({f})"));
            }
        }
        for a in &self.connections {
            for (k, f) in CONNECTION_FIELDS.iter().enumerate() {
                let end = if k < 6 { "payload-side root" } else { "vehicle-side joint" };
                let about = if k < 6 { "about the root point" } else { "about the joint point" };
                push(
                    TAU_UNITS[k % 6],
                    "body axes of O",
                    format!(
                        "{a}: load through its {end} ({f}): what the payload side applies to the rest (arm beyond the section plus vehicle), moments {about}"
                    ),
                );
            }
        }
        for (i, axis) in ["north", "east", "down"].iter().enumerate() {
            push(
                "m/s",
                "NED earth frame",
                format!("current at O, {axis} component (without the waves' particle velocity); {}", WATER_FIELDS[i]),
            );
        }
        push("m", "up from the still-water level", "surface elevation above O (0 under a calm surface)".into());
        if self.navigation {
            for i in 0..12 {
                let (unit, frame) =
                    if i < 6 { (ETA_UNITS[i], "NED earth frame") } else { (NU_UNITS[i - 6], "body axes of O") };
                let name = if i < 6 { ETA_NAMES[i] } else { NU_NAMES[i - 6] };
                push(unit, frame, format!("EKF estimate of {name} (the controller's state at this step)"));
            }
            for i in 0..12 {
                let unit = if i < 6 { SQ_ETA_UNITS[i] } else { SQ_NU_UNITS[i - 6] };
                let name = if i < 6 { ETA_NAMES[i] } else { NU_NAMES[i - 6] };
                push(unit, "-", format!("EKF covariance diagonal P_{name}{name}: variance of the estimate of {name}"));
            }
            push(
                "-",
                "-",
                "normalised estimation error squared (x - x_hat)^T P^-1 (x - x_hat), angles wrapped; chi-square with 12 degrees of freedom for a consistent filter".into(),
            );
        }
        Schema {
            file: "timeseries.csv",
            rows: "one per step, t = 0 first and the last step always; with --record-every N every N-th step (see provenance.record_every in summary.json)",
            conventions: "SI units; NED earth frame (x north, y east, z down, z = 0 at the free surface); body axes x forward, y starboard, z down; zyx Euler angles phi, theta, psi; SNAME names and signs",
            columns: cols,
        }
    }
}

/// How much of the per-vehicle and per-connection detail a recorder of `layout` needs.
pub fn detail_need(layout: &ColumnLayout) -> DetailNeed {
    if !layout.vehicles.is_empty() {
        DetailNeed::Full
    } else if !layout.connections.is_empty() {
        DetailNeed::ConnectionLoads
    } else {
        DetailNeed::Nothing
    }
}
