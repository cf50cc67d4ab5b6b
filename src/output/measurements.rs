//! `measurements.csv`: every sensor sample of an EKF run in tidy long format, one row per
//! component, written as the run goes ([`MeasurementsCsv`] is a [`Recorder`] over a buffered
//! writer, so memory does not grow with the run).
//!
//! Columns: `t_valid,t_available,vehicle,sensor,instance,quantity,value,std`: the time the
//! value refers to and the time from which it may be used (s), the carrying vehicle's display
//! name, the sensor kind (`depth`, `ahrs`, `dvl`, `usbl`, `gnss`) and its instance on that
//! vehicle, the component ([`quantities`]), the measured value and the 1-sigma a filter should
//! use (same unit). Units: depth m (positive down); AHRS `phi theta psi` rad, `p q r` rad/s,
//! `f_x f_y f_z` m/s^2 (specific force, sensor axes); DVL `u v w` m/s (sensor axes); USBL and
//! GNSS `x y z` m (NED). Rows are in the order the sensors took the samples (step, then vehicle
//! and sensor order), before any latency or link.

use std::path::{Path, PathBuf};

use crate::base::error::Error;
use crate::navigation::{Measurement, MeasurementValue};
use crate::output::timeseries::csv_value;
use crate::record::{Recorder, StepRecord};

/// The header line of `measurements.csv` (without its newline).
pub const MEASUREMENTS_HEADER: &str = "t_valid,t_available,vehicle,sensor,instance,quantity,value,std";

/// The component names of a value, in [`MeasurementValue::components`] order.
pub fn quantities(v: &MeasurementValue) -> &'static [&'static str] {
    match v {
        MeasurementValue::Depth(_) => &["depth"],
        MeasurementValue::Ahrs { .. } => &["phi", "theta", "psi", "p", "q", "r", "f_x", "f_y", "f_z"],
        MeasurementValue::Velocity(_) => &["u", "v", "w"],
        MeasurementValue::Position(_) => &["x", "y", "z"],
    }
}

/// A [`Recorder`] writing the measurements of every step to `out` as CSV (header first).
#[derive(Debug)]
pub struct MeasurementsCsv<W: std::io::Write> {
    out: W,
    dest: PathBuf,
    vehicles: Vec<String>,
    line: String,
    rows: u64,
}

impl<W: std::io::Write> MeasurementsCsv<W> {
    /// A writer into `out` (named `dest` in errors); `vehicles` are the display names by index.
    pub fn new(mut out: W, dest: &Path, vehicles: Vec<String>) -> Result<Self, Error> {
        out.write_all(MEASUREMENTS_HEADER.as_bytes()).map_err(|e| Error::io(dest, e))?;
        out.write_all(b"\n").map_err(|e| Error::io(dest, e))?;
        Ok(Self { out, dest: dest.to_path_buf(), vehicles, line: String::with_capacity(256), rows: 0 })
    }

    /// Rows written so far (one per component).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush and return the writer.
    pub fn finish(mut self) -> Result<W, Error> {
        self.out.flush().map_err(|e| Error::io(&self.dest, e))?;
        Ok(self.out)
    }

    /// Append the rows of `m` to the line buffer; an error for an unknown vehicle, a `std` of
    /// another kind than the value, or a non-finite number.
    fn format(&mut self, m: &Measurement) -> Result<usize, Error> {
        let where_ =
            || format!("{} measurement of vehicle {} at t_valid = {} s", m.sensor.name(), m.vehicle, m.t_valid);
        let vehicle = self
            .vehicles
            .get(m.vehicle)
            .ok_or_else(|| Error::Model(format!("{}: the fleet has {} vehicles", where_(), self.vehicles.len())))?;
        let (value, n) = m.value.components();
        let (std, n_std) = m.std.components();
        if n_std != n || std::mem::discriminant(&m.value) != std::mem::discriminant(&m.std) {
            return Err(Error::Model(format!("{}: its std is not of the value's kind", where_())));
        }
        if !(m.t_valid.is_finite() && m.t_available.is_finite()) {
            return Err(Error::NonFinite { what: format!("{}: time (t_available {} s)", where_(), m.t_available) });
        }
        let names = quantities(&m.value);
        for k in 0..n {
            if !(value[k].is_finite() && std[k].is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("{}: {} = {} (std {})", where_(), names[k], value[k], std[k]),
                });
            }
            let l = &mut self.line;
            csv_value(m.t_valid, l);
            l.push(',');
            csv_value(m.t_available, l);
            l.push(',');
            l.push_str(vehicle);
            l.push(',');
            l.push_str(m.sensor.name());
            l.push(',');
            // usize formatting into a String cannot fail
            let _ = std::fmt::Write::write_fmt(l, format_args!("{}", m.instance));
            l.push(',');
            l.push_str(names[k]);
            l.push(',');
            csv_value(value[k], l);
            l.push(',');
            csv_value(std[k], l);
            l.push('\n');
        }
        Ok(n)
    }
}

impl<W: std::io::Write> Recorder for MeasurementsCsv<W> {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        if r.measurements.is_empty() {
            return Ok(());
        }
        self.line.clear();
        let mut rows = 0;
        for m in r.measurements {
            rows += self.format(m)?;
        }
        self.out.write_all(self.line.as_bytes()).map_err(|e| Error::io(&self.dest, e))?;
        self.rows += rows as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::{Vector3, Vector6, Vector12};
    use crate::navigation::SensorKind;
    use crate::record::WaterAtO;

    fn record<'a>(x: &'a Vector12, tau: &'a Vector6, ms: &'a [Measurement]) -> StepRecord<'a> {
        StepRecord {
            step: 3,
            t: 0.3,
            state: x,
            tau,
            thrust: &[],
            saturated: &[],
            control: None,
            detail: None,
            clearance: None,
            water: WaterAtO::default(),
            navigation: None,
            measurements: ms,
        }
    }

    fn m(
        sensor: SensorKind,
        vehicle: usize,
        instance: usize,
        value: MeasurementValue,
        std: MeasurementValue,
    ) -> Measurement {
        Measurement { sensor, vehicle, instance, t_valid: 0.25, t_available: 0.75, skipped: 0, value, std }
    }

    #[test]
    fn header_and_rows_one_per_component() {
        let (x, tau) = (Vector12::zeros(), Vector6::zeros());
        let ms = [
            m(SensorKind::Depth, 0, 0, MeasurementValue::Depth(2.5), MeasurementValue::Depth(0.01)),
            m(
                SensorKind::Dvl,
                1,
                1,
                MeasurementValue::Velocity(Vector3::new(0.5, -0.125, 1e-7)),
                MeasurementValue::Velocity(Vector3::from_element(0.003)),
            ),
            m(
                SensorKind::Ahrs,
                1,
                0,
                MeasurementValue::Ahrs {
                    attitude: Vector3::new(0.1, 0.2, 0.3),
                    angular_rate: Vector3::new(0.4, 0.5, 0.6),
                    specific_force: Vector3::new(0.0, 0.0, -9.81),
                },
                MeasurementValue::Ahrs {
                    attitude: Vector3::from_element(0.001),
                    angular_rate: Vector3::from_element(0.002),
                    specific_force: Vector3::from_element(0.02),
                },
            ),
        ];
        let mut w =
            MeasurementsCsv::new(Vec::new(), Path::new("measurements.csv"), vec!["V1".into(), "V2".into()]).unwrap();
        w.record(&record(&x, &tau, &ms)).unwrap();
        w.record(&record(&x, &tau, &[])).unwrap();
        assert_eq!(w.rows(), 1 + 3 + 9);
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t_valid,t_available,vehicle,sensor,instance,quantity,value,std");
        assert_eq!(lines[1], "0.25,0.75,V1,depth,0,depth,2.5,0.01");
        assert_eq!(lines[2], "0.25,0.75,V2,dvl,1,u,0.5,0.003");
        assert_eq!(lines[4], "0.25,0.75,V2,dvl,1,w,1e-7,0.003");
        assert_eq!(lines[7], "0.25,0.75,V2,ahrs,0,psi,0.3,0.001");
        assert_eq!(lines[13], "0.25,0.75,V2,ahrs,0,f_z,-9.81,0.02");
        assert_eq!(lines.len(), 14);
    }

    #[test]
    fn bad_measurements_are_errors_naming_them() {
        let (x, tau) = (Vector12::zeros(), Vector6::zeros());
        let mut w = MeasurementsCsv::new(Vec::new(), Path::new("m.csv"), vec!["V1".into()]).unwrap();
        let unknown = [m(SensorKind::Depth, 3, 0, MeasurementValue::Depth(1.0), MeasurementValue::Depth(0.1))];
        assert!(w.record(&record(&x, &tau, &unknown)).unwrap_err().to_string().contains("vehicle 3"));
        let nan = [m(
            SensorKind::Usbl,
            0,
            0,
            MeasurementValue::Position(Vector3::new(1.0, f64::NAN, 0.0)),
            MeasurementValue::Position(Vector3::zeros()),
        )];
        let e = w.record(&record(&x, &tau, &nan)).unwrap_err().to_string();
        assert!(e.contains("usbl") && e.contains("y = NaN"), "{e}");
        let mixed =
            [m(SensorKind::Depth, 0, 0, MeasurementValue::Depth(1.0), MeasurementValue::Position(Vector3::zeros()))];
        assert!(w.record(&record(&x, &tau, &mixed)).is_err());
        assert_eq!(w.rows(), 0);
    }
}
