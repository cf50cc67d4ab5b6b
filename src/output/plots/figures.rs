//! The figures, described backend-independently from the recorded columns (found by layout
//! index, never by name). A closed-loop layout gives `tracking`, `tracking_error`, `attitude`,
//! `thrusters`, `connections` and `path` (and `navigation` for an EKF run); an open-loop one (no
//! desired values) gives `states`, `tau`, `thrusters` and `path`. Nothing here assumes one row per simulation step: times come
//! from the `t` column.

use super::data::{decimate_minmax, min_max, padded_range, thin_path};
use super::model::{
    ALERT, Band, EVENT, FRAME, FigureSpec, HLine, INK, Line, Mark, Panel, Stroke, VLine, color, pattern,
};
use super::{FormationRole, FormationShape, PlotSpec, PlotThruster};
use crate::analysis::navigation_metrics::nees_bounds_95;
use crate::base::dof::{Axis, TAU_NAMES};
use crate::base::math::Vector3;
use crate::model::kinematics::{rzyx, wrap_to_pi};
use crate::output::{ColumnLayout, TimeSeries};

/// Most points drawn per time line (min/max decimation keeps the extrema).
const MAX_POINTS: usize = 1600;
/// Path thinning tolerance, fraction of the bounding-box diagonal.
const PATH_TOL: f64 = 0.0015;
/// Width of every figure, px.
const WIDTH: u32 = 1400;
/// Height added per line of figure notes, px.
const NOTE_H: u32 = 20;
/// An error panel shows its band to scale when the band is at most this many times the error's
/// largest magnitude; a wider band is clipped (the whole panel is inside it) and its value given
/// in the legend, so that a 1 cm error under a 10 cm band is not drawn flat.
const BAND_IN_VIEW: f64 = 4.0;
/// An error whose largest magnitude is below this fraction of its band is numerically zero (a
/// symmetric mission's sway): its panel shows the band instead of magnifying round-off.
const ZERO_ERROR: f64 = 1e-6;
/// Two thrust traces are the same (one legend entry `a = b`) when they differ nowhere by more
/// than this fraction of the larger thrust limit (or of the larger trace magnitude if the limits
/// are not finite), non-finite samples agreeing in place.
const SAME_TRACE: f64 = 1e-6;
/// Formation snapshots in the path view, evenly spaced in time from start to end (plus one at
/// each event).
const SNAPSHOTS: usize = 5;

/// Every figure of the run.
pub(crate) fn build_all(ts: &TimeSeries, spec: &PlotSpec) -> Vec<FigureSpec> {
    let c = Cols::new(ts, spec);
    let figs = if c.layout().closed_loop {
        vec![
            tracking(&c),
            tracking_error(&c),
            attitude(&c),
            thrusters(&c),
            connections(&c),
            path(&c),
            water(&c),
            navigation(&c),
        ]
    } else {
        vec![states(&c), tau(&c), thrusters(&c), path(&c), water(&c)]
    };
    figs.into_iter().flatten().collect()
}

/// Column access by layout index, with the time vector fetched once.
struct Cols<'a> {
    ts: &'a TimeSeries,
    spec: &'a PlotSpec,
    t: Option<Vec<f64>>,
}

/// A quantity of the combined body, a vehicle or the reference.
#[derive(Debug, Clone, Copy)]
enum Col {
    /// State component `i` of the combined body (0..12).
    State(usize),
    /// Desired value of an axis.
    Desired(Axis),
    /// Error of an axis.
    Error(Axis),
    /// Band of an axis.
    Band(Axis),
    /// Applied generalized force component `k` (0..6).
    Tau(usize),
    /// Field `k` of vehicle `v` ([`crate::output::columns::VEHICLE_FIELDS`]).
    Vehicle(usize, usize),
    /// Thrust of thruster `j`.
    Thruster(usize),
    /// Component `k` of connection `c`.
    Connection(usize, usize),
    /// Water field `k` at `O` ([`crate::output::columns::WATER_FIELDS`]).
    Water(usize),
    /// The filter's estimate of state component `i` (0..12).
    Estimate(usize),
    /// The variance `P_ii` of state component `i` (0..12).
    Variance(usize),
    /// The NEES.
    Nees,
}

impl<'a> Cols<'a> {
    fn new(ts: &'a TimeSeries, spec: &'a PlotSpec) -> Self {
        let t = (!ts.is_empty()).then(|| ts.column(ColumnLayout::T));
        Self { ts, spec, t }
    }

    fn layout(&self) -> &ColumnLayout {
        self.ts.layout()
    }

    /// The column of `c`, if the layout records it.
    fn get(&self, c: Col) -> Option<Vec<f64>> {
        let l = self.layout();
        let j = match c {
            Col::State(i) => Some(l.state(i)),
            Col::Desired(a) => l.desired(a),
            Col::Error(a) => l.error(a),
            Col::Band(a) => l.band(a),
            Col::Tau(k) => (k < 6).then(|| l.tau(k)),
            Col::Vehicle(v, k) => (v < l.vehicles.len()).then(|| l.vehicle(v, k)),
            Col::Thruster(j) => (j < l.thrusters.len()).then(|| l.thruster(j)),
            Col::Connection(c, k) => (c < l.connections.len()).then(|| l.connection(c, k)),
            Col::Water(k) => (k < 4).then(|| l.water(k)),
            Col::Estimate(i) => l.estimate(i),
            Col::Variance(i) => l.variance(i),
            Col::Nees => l.nees(),
        }?;
        (!self.ts.is_empty()).then(|| self.ts.column(j))
    }

    /// A column in plot units: angles in degrees (unwrapped when `unwrap`).
    fn get_axis(&self, c: Col, angle: bool, unwrap: bool) -> Option<Vec<f64>> {
        let mut v = self.get(c)?;
        if angle {
            if unwrap {
                unwrap_angles(&mut v);
            }
            v.iter_mut().for_each(|a| *a = a.to_degrees());
        }
        Some(v)
    }

    /// A decimated line against time.
    fn tline(&self, ys: &[f64], label: &str, color: plotters::style::RGBColor, stroke: Stroke) -> Option<Line> {
        let t = self.t.as_ref()?;
        let (xs, ys) = decimate_minmax(t, ys, MAX_POINTS);
        Some(Line { label: label.to_string(), xs, ys, color, stroke })
    }

    fn title(&self, what: &str) -> String {
        if self.spec.title.is_empty() { what.to_string() } else { format!("{what} — {}", self.spec.title) }
    }

    /// Names of the vehicles whose poses are recorded.
    fn vehicles(&self) -> &[String] {
        &self.layout().vehicles
    }

    /// A panel against time, with a marker at each event.
    fn time_panel(&self, title: String, y_label: &str) -> Panel {
        let vlines =
            self.spec.events.iter().map(|e| VLine { label: e.label.clone(), x: e.time, color: EVENT }).collect();
        Panel { title, x_label: T_LABEL.into(), y_label: y_label.into(), tight_x: true, vlines, ..Panel::default() }
    }
}

/// Remove 2 pi jumps between consecutive finite samples.
fn unwrap_angles(v: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for a in v.iter_mut() {
        if !a.is_finite() {
            continue;
        }
        let raw = *a;
        if let Some(p) = prev {
            let d = raw - p;
            if d > std::f64::consts::PI {
                offset -= tau;
            } else if d < -std::f64::consts::PI {
                offset += tau;
            }
        }
        prev = Some(raw);
        *a = raw + offset;
    }
}

/// Plot metadata of a tracked axis.
struct PlotAxis {
    axis: Axis,
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    angle: bool,
}

const AXES: [PlotAxis; 4] = [
    PlotAxis { axis: Axis::X, key: "x", label: "x (north) [m]", unit: "m", angle: false },
    PlotAxis { axis: Axis::Y, key: "y", label: "y (east) [m]", unit: "m", angle: false },
    PlotAxis { axis: Axis::Z, key: "z", label: "z (depth, down) [m]", unit: "m", angle: false },
    PlotAxis { axis: Axis::Psi, key: "psi", label: "psi (yaw) [deg]", unit: "deg", angle: true },
];

const T_LABEL: &str = "t [s]";

/// Figure 1: combined body x, y, z, psi against desired; each vehicle's beside it.
fn tracking(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let vehicles = c.vehicles();
    let any_vehicle = !vehicles.is_empty();
    let mut panels = Vec::new();
    for a in &AXES {
        let eta = a.axis.eta_index();
        let mut left = c.time_panel(format!("Combined body: {} vs desired", a.key), a.label);
        if let Some(d) = c.get_axis(Col::Desired(a.axis), a.angle, true) {
            left.lines.extend(c.tline(&d, &format!("{}_d desired", a.key), ALERT, Stroke::Dashed(2)));
        } else {
            left.title = format!("Combined body: {} (desired not recorded)", a.key);
        }
        let actual = c.get_axis(Col::State(eta), a.angle, true);
        if let Some(x) = &actual {
            left.lines.extend(c.tline(x, &format!("{} actual", a.key), INK, Stroke::Solid(2)));
        }
        let mut right = c.time_panel(format!("Vehicles: {}", a.key), a.label);
        for (i, v) in vehicles.iter().enumerate() {
            if let Some(y) = c.get_axis(Col::Vehicle(i, eta), a.angle, true) {
                right.lines.extend(c.tline(&y, &format!("{v}.{}", a.key), color(i), Stroke::Solid(2)));
            }
        }
        if !right.is_empty()
            && let Some(x) = &actual
        {
            right.lines.extend(c.tline(x, "combined body", color(7), Stroke::Dashed(1)));
        }
        if left.is_empty() && right.is_empty() {
            continue;
        }
        if left.is_empty() {
            left.title = format!("Combined body: {} (not recorded)", a.key);
        }
        if right.is_empty() {
            right.title = format!("Vehicles: {} (not recorded)", a.key);
        }
        panels.push(left);
        if any_vehicle {
            panels.push(right);
        }
    }
    if panels.is_empty() {
        return None;
    }
    let cols = if any_vehicle { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols) as u32;
    Some(FigureSpec {
        name: "tracking".into(),
        title: c.title("Trajectory tracking: combined body and vehicles"),
        cols,
        panels,
        size: (WIDTH, 60 + 270 * rows),
        notes: Vec::new(),
    })
}

/// Figure 2: tracking error with the allowed band. The vertical axis follows the error: the band
/// is drawn to scale (shaded, with its edges) when it is at most [`BAND_IN_VIEW`] times the
/// error's largest magnitude; a wider band is clipped to the panel (all of it is inside the band)
/// and its value stated in the legend. A numerically zero error shows the band.
fn tracking_error(c: &Cols) -> Option<FigureSpec> {
    let t = c.t.as_ref()?;
    let mut panels = Vec::new();
    for a in &AXES {
        let Some(mut e) = c.get(Col::Error(a.axis)) else { continue };
        let mut tol = c.get(Col::Band(a.axis));
        if a.angle {
            e.iter_mut().for_each(|v| *v = v.to_degrees());
            if let Some(tol) = &mut tol {
                tol.iter_mut().for_each(|v| *v = v.to_degrees());
            }
        }
        let y_label = format!("e_{} [{}]", a.key, a.unit);
        let mut title = format!("Error e_{0} = {0}_d - {0}", a.key);
        let mut p = c.time_panel(String::new(), &y_label);
        let e_range = min_max(e.iter().copied());
        let e_mag = e_range.map_or(0.0, |(lo, hi)| lo.abs().max(hi.abs()));
        if let Some(tol) = &tol {
            title.push_str(&format!(": {}", band_verdict(t, &e, tol, a.unit)));
            let band_range = min_max(tol.iter().map(|v| v.abs()));
            let (xs, hi) = decimate_band(t, tol);
            let lo: Vec<f64> = hi.iter().map(|v| -v.abs()).collect();
            let hi: Vec<f64> = hi.iter().map(|v| v.abs()).collect();
            if let Some((b_lo, b_hi)) = band_range.filter(|r| r.1 > 0.0) {
                let value = if b_hi - b_lo <= 1e-9 * b_hi {
                    format!("{} {}", num_sig(b_hi), a.unit)
                } else {
                    format!("{} to {} {}", num_sig(b_lo), num_sig(b_hi), a.unit)
                };
                let mut label = format!("band ±tol_{} = ±{value}", a.key);
                if e_mag <= ZERO_ERROR * b_hi {
                    p.y_range = Some((-1.15 * b_hi, 1.15 * b_hi));
                } else if b_hi > BAND_IN_VIEW * e_mag {
                    // the error's own range, a little wider so that its extremes are not on the frame
                    p.y_range = Some(padded_range(e.iter().copied()));
                    label.push_str(&format!(" (off scale: {:.0}x the largest error)", b_hi / e_mag));
                }
                p.bands.push(Band { label, xs: xs.clone(), lo: lo.clone(), hi: hi.clone(), color: color(2) });
                for edge in [hi, lo] {
                    p.lines.push(Line {
                        label: String::new(),
                        xs: xs.clone(),
                        ys: edge,
                        color: color(2),
                        stroke: Stroke::Solid(1),
                    });
                }
            }
        }
        p.title = title;
        p.lines.extend(c.tline(&e, &format!("e_{}", a.key), INK, Stroke::Solid(2)));
        if let Some(tol) = &tol {
            let out: Vec<f64> =
                e.iter().zip(tol).map(|(e, tol)| if e.abs() > tol.abs() { *e } else { f64::NAN }).collect();
            if out.iter().any(|v| v.is_finite()) {
                p.lines.extend(c.tline(&out, "outside band", ALERT, Stroke::Solid(3)));
            }
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    let cols = if panels.len() > 2 { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols) as u32;
    Some(FigureSpec {
        name: "tracking_error".into(),
        title: c.title(&match c.spec.tolerance {
            Some(f) => {
                format!("Tracking error, band ±{}% of travel (hold band on axes that do not move)", num_sig(f * 100.0))
            }
            None => "Tracking error".to_string(),
        }),
        cols,
        panels,
        size: (WIDTH, 60 + 330 * rows),
        notes: Vec::new(),
    })
}

/// A band edge decimated like a line, keeping its narrowest points (so that excursions are never
/// hidden by a wider drawn band).
fn decimate_band(t: &[f64], tol: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let neg: Vec<f64> = tol.iter().map(|v| -v.abs()).collect();
    let (xs, ys) = decimate_minmax(t, &neg, MAX_POINTS);
    // a constant stretch needs only its two ends (a constant band is a 4-corner polygon)
    let n = xs.len();
    let keep = |i: usize| i == 0 || i + 1 == n || !(ys[i - 1] == ys[i] && ys[i] == ys[i + 1]);
    (0..n).filter(|&i| keep(i)).map(|i| (xs[i], -ys[i])).unzip()
}

/// "inside the band" or how long and how far the error left it.
fn band_verdict(t: &[f64], e: &[f64], tol: &[f64], unit: &str) -> String {
    let n = t.len().min(e.len()).min(tol.len());
    let mut outside = 0.0;
    let mut any = false;
    let mut worst = 0.0_f64;
    for i in 0..n {
        if !(e[i].is_finite() && tol[i].is_finite()) {
            continue;
        }
        let excess = e[i].abs() - tol[i].abs();
        if excess > 0.0 {
            any = true;
            worst = worst.max(excess);
            let dt = if i + 1 < n {
                t[i + 1] - t[i]
            } else if i > 0 {
                t[i] - t[i - 1]
            } else {
                0.0
            };
            if dt.is_finite() {
                outside += dt.abs();
            }
        }
    }
    if any {
        format!("OUTSIDE band for {outside:.2} s (worst by {worst:.3} {unit})")
    } else {
        "inside band throughout".to_string()
    }
}

/// Figure 3: roll and pitch.
fn attitude(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let vehicles = c.vehicles();
    let mut panels = Vec::new();
    for (k, key, name) in [(3, "phi", "roll"), (4, "theta", "pitch")] {
        let mut p = c.time_panel(format!("{} {key}", capitalise(name)), &format!("{key} ({name}) [deg]"));
        if let Some(v) = c.get_axis(Col::State(k), true, false) {
            p.lines.extend(c.tline(&v, "combined body", INK, Stroke::Solid(2)));
        }
        for (i, veh) in vehicles.iter().enumerate() {
            if let Some(v) = c.get_axis(Col::Vehicle(i, k), true, false) {
                p.lines.extend(c.tline(&v, &format!("{veh}.{key}"), color(i), Stroke::Dashed(1)));
            }
        }
        if !p.is_empty() {
            panels.push(p);
        }
    }
    if panels.is_empty() {
        return None;
    }
    let rows = panels.len() as u32;
    let notes: Vec<String> = c
        .spec
        .vehicles
        .iter()
        .filter(|v| vehicles.contains(&v.name))
        .filter_map(|v| mount_note(&v.name, v.mount_rpy_deg))
        .collect();
    Some(FigureSpec {
        name: "attitude".into(),
        title: c.title("Attitude: roll and pitch"),
        cols: 1,
        panels,
        size: (WIDTH, 60 + 320 * rows + NOTE_H * notes.len() as u32),
        notes,
    })
}

/// Angles within this of each other (deg) count as equal in the mounting note.
const MOUNT_EPS_DEG: f64 = 0.5;

/// The attitude figure's note for a vehicle mounted with roll, pitch and yaw `rpy` (deg) in the
/// body: how its own roll and pitch relate to the body's. For a mounting yaw `a` only, small
/// angles give `phi_v = cos(a) phi + sin(a) theta`, `theta_v = -sin(a) phi + cos(a) theta` (the
/// body's small rotation `(phi, theta)` seen in axes turned by `a` about z); `None` when the
/// vehicle is mounted as the body (its angles are the body's).
fn mount_note(name: &str, rpy: [f64; 3]) -> Option<String> {
    let wrap = |a: f64| (a + 180.0).rem_euclid(360.0) - 180.0;
    let [r, p, y] = rpy.map(wrap);
    if !(r.is_finite() && p.is_finite() && y.is_finite()) {
        return None;
    }
    if r.abs() > MOUNT_EPS_DEG || p.abs() > MOUNT_EPS_DEG {
        return Some(format!(
            "{name} is mounted at roll {r:.0}, pitch {p:.0}, yaw {y:.0} deg in the body: its roll and pitch are in its own axes."
        ));
    }
    if y.abs() <= MOUNT_EPS_DEG {
        return None;
    }
    if 180.0 - y.abs() <= MOUNT_EPS_DEG {
        return Some(format!(
            "{name} is mounted turned 180 deg about z (facing the other way): in its own axes it sees the body's pitch and roll \
             with the opposite sign ({name}.theta = -theta, {name}.phi = -phi)."
        ));
    }
    let (sa, ca) = y.to_radians().sin_cos();
    let term = |k: f64, v: &str| format!("{}{:.2} {v}", if k < 0.0 { "- " } else { "+ " }, k.abs());
    let lead = |k: f64, v: &str| format!("{}{:.2} {v}", if k < 0.0 { "-" } else { "" }, k.abs());
    Some(format!(
        "{name} is mounted turned {y:.0} deg about z: in its own axes, for small angles, {name}.phi = {} {} and {name}.theta = {} {}.",
        lead(ca, "phi"),
        term(sa, "theta"),
        lead(-sa, "phi"),
        term(ca, "theta")
    ))
}

fn capitalise(s: &str) -> String {
    let mut ch = s.chars();
    match ch.next() {
        Some(f) => f.to_uppercase().chain(ch).collect(),
        None => String::new(),
    }
}

/// Figure 4: thruster forces, one panel per vehicle, with limits (faint lines in the thruster's
/// colour). Within a vehicle each thruster has its own dash pattern, so traces on top of each
/// other show both colours in turn; traces equal within [`SAME_TRACE`] over the whole run are
/// drawn once with one legend entry `vert_a = vert_b`.
fn thrusters(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let mut panels = Vec::new();
    for veh in &c.spec.vehicles {
        let mut p = c.time_panel(format!("Vehicle {}: thruster forces (faint lines: limits)", veh.name), "thrust [N]");
        let traces: Vec<(usize, &PlotThruster, Vec<f64>)> = veh
            .thrusters
            .iter()
            .enumerate()
            .filter_map(|(i, th)| c.get(Col::Thruster(th.index)).map(|y| (i, th, y)))
            .collect();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for k in 0..traces.len() {
            match groups.iter_mut().find(|g| same_trace(&traces[g[0]], &traces[k])) {
                Some(g) => g.push(k),
                None => groups.push(vec![k]),
            }
        }
        let mut drawn: Vec<(f64, f64)> = Vec::new();
        for g in &groups {
            let (i, th, y) = &traces[g[0]];
            let members: Vec<&PlotThruster> = g.iter().map(|&k| traces[k].1).collect();
            let same_limits = members.iter().all(|m| m.min == th.min && m.max == th.max);
            let label = if same_limits {
                let names: Vec<&str> = members.iter().map(|m| m.label.as_str()).collect();
                format!("{} [{}, {}] N", names.join(" = "), num(th.min), num(th.max))
            } else {
                let names: Vec<String> =
                    members.iter().map(|m| format!("{} [{}, {}]", m.label, num(m.min), num(m.max))).collect();
                format!("{} N", names.join(" = "))
            };
            p.lines.extend(c.tline(y, &label, color(*i), pattern(*i, 2)));
            for m in members {
                let l = (m.min, m.max);
                if !drawn.contains(&l) {
                    drawn.push(l);
                    for y in [l.1, l.0] {
                        p.hlines.push(HLine { label: String::new(), y, color: color(*i), faint: true });
                    }
                }
            }
        }
        if p.is_empty() {
            continue;
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    let rows = panels.len() as u32;
    Some(FigureSpec {
        name: "thrusters".into(),
        title: c.title("Thruster forces and limits"),
        cols: 1,
        panels,
        size: (WIDTH, 60 + 380 * rows),
        notes: Vec::new(),
    })
}

/// Whether two thrust traces are the same over the whole run: equal lengths, non-finite samples
/// at the same places, and every finite pair within [`SAME_TRACE`] of the scale (the larger
/// finite thrust limit of the two, else the larger finite magnitude of the traces).
fn same_trace(a: &(usize, &PlotThruster, Vec<f64>), b: &(usize, &PlotThruster, Vec<f64>)) -> bool {
    let (ya, yb) = (&a.2, &b.2);
    if ya.len() != yb.len() {
        return false;
    }
    let limits =
        [a.1.min, a.1.max, b.1.min, b.1.max].iter().filter(|v| v.is_finite()).fold(0.0_f64, |m, v| m.max(v.abs()));
    let scale = if limits > 0.0 {
        limits
    } else {
        ya.iter().chain(yb).filter(|v| v.is_finite()).fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let tol = SAME_TRACE * scale;
    ya.iter().zip(yb).all(|(&u, &v)| match (u.is_finite(), v.is_finite()) {
        (true, true) => (u - v).abs() <= tol,
        (false, false) => u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()),
        _ => false,
    })
}

/// A compact number for labels.
fn num(v: f64) -> String {
    if v == v.round() && v.abs() < 1e9 { format!("{v:.0}") } else { format!("{v:.3}") }
}

/// Figure 5: connection force and moment per manipulator, with ratings.
fn connections(c: &Cols) -> Option<FigureSpec> {
    let t = c.t.as_ref()?;
    let arms: Vec<(usize, &String, Option<f64>, Option<f64>)> = c
        .layout()
        .connections
        .iter()
        .enumerate()
        .map(|(i, name)| (i, name, c.spec.ratings[i].force, c.spec.ratings[i].moment))
        .collect();
    let mut panels = Vec::new();
    for (ci, arm, rf, rm) in &arms {
        for (base, kind, letter, unit, rating) in [(0, "force", 'F', "N", rf), (3, "moment", 'M', "N m", rm)] {
            let comps: Vec<Option<Vec<f64>>> = (0..3).map(|k| c.get(Col::Connection(*ci, base + k))).collect();
            let joint: Vec<Option<Vec<f64>>> = (0..3).map(|k| c.get(Col::Connection(*ci, 6 + base + k))).collect();
            if comps.iter().all(Option::is_none) {
                continue;
            }
            let n = t.len();
            let magnitude = |cs: &[Option<Vec<f64>>]| -> Vec<f64> {
                (0..n)
                    .map(|i| {
                        cs.iter().flatten().map(|v| v.get(i).copied().unwrap_or(f64::NAN).powi(2)).sum::<f64>().sqrt()
                    })
                    .collect()
            };
            let (mag, mag_joint) = (magnitude(&comps), magnitude(&joint));
            let peak_of = |m: &[f64]| m.iter().copied().filter(|v| v.is_finite()).fold(f64::NAN, f64::max);
            let (peak, peak_joint) = (peak_of(&mag), peak_of(&mag_joint));
            let mut title = format!("{arm}: {kind}");
            if peak.is_finite() {
                title.push_str(&format!(", peak |{letter}| root {} {unit}", num_sig(peak)));
                if peak_joint.is_finite() {
                    title.push_str(&format!(", joint {} {unit}", num_sig(peak_joint)));
                }
                if let Some(r) = rating
                    && *r > 0.0
                {
                    title.push_str(&format!(" ({:.0}% of rating)", 100.0 * peak.max(peak_joint) / r));
                }
            }
            let mut p = c.time_panel(title, &format!("{kind} [{unit}]"));
            p.lines.extend(c.tline(&mag, &format!("|{letter}| root"), INK, Stroke::Solid(2)));
            if peak_joint.is_finite() {
                p.lines.extend(c.tline(&mag_joint, &format!("|{letter}| joint"), color(4), Stroke::Dashed(2)));
            }
            for (i, (k, comp)) in ['x', 'y', 'z'].iter().zip(&comps).enumerate() {
                if let Some(v) = comp {
                    p.lines.extend(c.tline(v, &format!("{letter}{k} root"), color(i), Stroke::Solid(1)));
                }
            }
            if let Some(r) = rating {
                p.hlines.push(HLine {
                    label: format!("rating {} {unit}", num_sig(*r)),
                    y: *r,
                    color: ALERT,
                    faint: false,
                });
            }
            panels.push(p);
        }
    }
    if panels.is_empty() {
        return None;
    }
    let rows = panels.len().div_ceil(2) as u32;
    Some(FigureSpec {
        name: "connections".into(),
        title: c.title("Connection loads per manipulator"),
        cols: 2,
        panels,
        size: (WIDTH, 60 + 320 * rows),
        notes: Vec::new(),
    })
}

/// A number with about four significant digits.
fn num_sig(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{v:.3e}")
    } else {
        let d = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    }
}

/// A view of the path: which NED components go across and up.
#[derive(Debug, Clone, Copy)]
struct View {
    /// NED index drawn horizontally.
    h: usize,
    /// NED index drawn vertically.
    v: usize,
}

/// Side view: x across, z up the page (drawn reversed: depth increases downward).
const SIDE: View = View { h: 0, v: 2 };
/// Top view: y (east) across, x (north) up.
const TOP: View = View { h: 1, v: 0 };

/// Figure 6: side view (x-z, depth down) and top view (north up, east right), with the
/// formation (payload, arms, vehicles) drawn at a few instants and a marker at each event.
fn path(c: &Cols) -> Option<FigureSpec> {
    let vehicles = c.vehicles();
    let mut side = Panel {
        title: "Side view (x-z)".into(),
        x_label: "x (north) [m]".into(),
        y_label: "z (depth, positive down) [m]".into(),
        flip_y: true,
        equal_aspect: true,
        ..Panel::default()
    };
    let mut top = Panel {
        title: "Top view (north up, east right)".into(),
        x_label: "y (east) [m]".into(),
        y_label: "x (north) [m]".into(),
        equal_aspect: true,
        ..Panel::default()
    };
    let add = |h: Col, v: Col, label: &str, col, stroke, p: &mut Panel| {
        if let (Some(a), Some(b)) = (c.get(h), c.get(v)) {
            let (xs, ys) = thin_path(&a, &b, PATH_TOL);
            if !xs.is_empty() {
                p.lines.push(Line { label: label.into(), xs, ys, color: col, stroke });
            }
        }
    };
    add(Col::Desired(Axis::X), Col::Desired(Axis::Z), "desired", ALERT, Stroke::Dashed(2), &mut side);
    add(Col::State(0), Col::State(2), "combined body", INK, Stroke::Solid(2), &mut side);
    add(Col::Desired(Axis::Y), Col::Desired(Axis::X), "desired", ALERT, Stroke::Dashed(2), &mut top);
    add(Col::State(1), Col::State(0), "combined body", INK, Stroke::Solid(2), &mut top);
    for (i, v) in vehicles.iter().enumerate() {
        add(Col::Vehicle(i, 0), Col::Vehicle(i, 2), v, color(i), Stroke::Solid(1), &mut side);
        add(Col::Vehicle(i, 1), Col::Vehicle(i, 0), v, color(i), Stroke::Solid(1), &mut top);
    }
    let poses = snapshots(c);
    for (p, view) in [(&mut side, SIDE), (&mut top, TOP)] {
        draw_formation(c, &poses, view, p);
        mark_events(c, view, p);
    }
    let panels: Vec<Panel> = [side, top].into_iter().filter(|p| !p.is_empty()).collect();
    if panels.is_empty() {
        return None;
    }
    let cols = panels.len();
    let what = if c.layout().closed_loop { ", desired and actual" } else { "" };
    let title = if c.spec.formation.is_empty() || poses.is_empty() {
        format!("Path: side view and top view{what}")
    } else {
        format!("Path: side and top view{what}, with the formation at a few instants")
    };
    Some(FigureSpec {
        name: "path".into(),
        title: c.title(&title),
        cols,
        panels,
        size: (WIDTH, 640),
        notes: Vec::new(),
    })
}

/// The body's pose at the formation instants: `(t, position NED, phi, theta, psi)` at the rows
/// nearest (by the `t` column) to [`SNAPSHOTS`] evenly spaced times and to each event inside the
/// run; rows with a non-finite pose are skipped, a row is used once.
fn snapshots(c: &Cols) -> Vec<(f64, Vector3, [f64; 3])> {
    let Some(t) = c.t.as_ref() else { return Vec::new() };
    if c.spec.formation.is_empty() {
        return Vec::new();
    }
    let Some((t0, t1)) = min_max(t.iter().copied()) else { return Vec::new() };
    let eta: Vec<Vec<f64>> = (0..6).filter_map(|k| c.get(Col::State(k))).collect();
    if eta.len() != 6 {
        return Vec::new();
    }
    let mut wanted: Vec<f64> = (0..SNAPSHOTS).map(|k| t0 + (t1 - t0) * k as f64 / (SNAPSHOTS - 1) as f64).collect();
    wanted.extend(c.spec.events.iter().map(|e| e.time).filter(|&x| x >= t0 && x <= t1));
    let mut rows: Vec<usize> = Vec::new();
    for w in wanted {
        let nearest = t
            .iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .min_by(|a, b| (a.1 - w).abs().total_cmp(&(b.1 - w).abs()))
            .map(|(i, _)| i);
        if let Some(i) = nearest
            && !rows.contains(&i)
        {
            rows.push(i);
        }
    }
    rows.sort_unstable();
    rows.into_iter()
        .filter_map(|i| {
            let e: Vec<f64> = eta.iter().map(|col| col[i]).collect();
            e.iter().all(|v| v.is_finite()).then(|| (t[i], Vector3::new(e[0], e[1], e[2]), [e[3], e[4], e[5]]))
        })
        .collect()
}

/// The 2-D convex hull (counter-clockwise, closed) of `pts` (Andrew's monotone chain).
fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.retain(|p| p.0.is_finite() && p.1.is_finite());
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if let Some(&first) = hull.first() {
        hull.push(first);
    }
    hull
}

/// Draw the formation at each snapshot into `p` (outlines without legend entries, one legend
/// entry for the whole formation and the snapshot time beside the payload).
fn draw_formation(c: &Cols, poses: &[(f64, Vector3, [f64; 3])], view: View, p: &mut Panel) {
    if poses.is_empty() {
        return;
    }
    let to_2d = |q: &Vector3| (q[view.h], q[view.v]);
    // snapshot times closer than 4% of the body's excursion in this view share one label
    let (hs, vs): (Vec<f64>, Vec<f64>) = poses.iter().map(|(_, q, _)| to_2d(q)).unzip();
    let extent = |v: &[f64]| min_max(v.iter().copied()).map_or(0.0, |(a, b)| b - a);
    let merge_dist = (0.04 * extent(&hs).hypot(extent(&vs))).max(0.05);
    let mut placed: Vec<((f64, f64), usize)> = Vec::new();
    let mut first = true;
    let times: Vec<String> = poses.iter().map(|(t, ..)| num_sig(*t)).collect();
    for (k, (t, pos, [phi, theta, psi])) in poses.iter().enumerate() {
        let r = rzyx(*phi, *theta, *psi);
        let ned = |q: &Vector3| pos + r * q;
        for part in &c.spec.formation {
            let (col, stroke) = match part.role {
                FormationRole::Vehicle(i) => (color(i), Stroke::Solid(1)),
                FormationRole::Arm => (FRAME, Stroke::Solid(2)),
                FormationRole::Payload => (FRAME, Stroke::Solid(1)),
            };
            let outline: Vec<(f64, f64)> = match &part.shape {
                FormationShape::Sphere { centre, radius } => {
                    let (cx, cy) = to_2d(&ned(centre));
                    (0..=32)
                        .map(|j| {
                            let a = std::f64::consts::TAU * f64::from(j) / 32.0;
                            (cx + radius * a.cos(), cy + radius * a.sin())
                        })
                        .collect()
                }
                FormationShape::Hull(pts) => convex_hull(pts.iter().map(|q| to_2d(&ned(q))).collect()),
                FormationShape::Segment(a, b) => vec![to_2d(&ned(a)), to_2d(&ned(b))],
                FormationShape::Point(q) => {
                    let (x, y) = to_2d(&ned(q));
                    vec![(x - 0.05, y), (x + 0.05, y), (x, y), (x, y - 0.05), (x, y + 0.05)]
                }
            };
            // the legend: the formation once (on its first grey part), each vehicle by name
            let label = match part.role {
                FormationRole::Vehicle(i) if k == 0 => {
                    c.spec.vehicles.get(i).map(|v| v.name.clone()).unwrap_or_default()
                }
                FormationRole::Vehicle(_) => String::new(),
                _ if first => {
                    first = false;
                    format!("formation at t = {} s", times.join(", "))
                }
                _ => String::new(),
            };
            let (xs, ys) = outline.into_iter().unzip();
            p.lines.push(Line { label, xs, ys, color: col, stroke });
            if let Some((from, to)) = &part.bow {
                let (a, b) = (to_2d(&ned(from)), to_2d(&ned(to)));
                p.lines.push(Line {
                    label: String::new(),
                    xs: vec![a.0, b.0],
                    ys: vec![a.1, b.1],
                    color: col,
                    stroke: Stroke::Solid(2),
                });
            }
        }
        // one time label per place: snapshots at (nearly) the same place share it
        let here = to_2d(pos);
        let near = |q: (f64, f64)| (q.0 - here.0).hypot(q.1 - here.1) <= merge_dist;
        match placed.iter_mut().find(|(q, _)| near(*q)) {
            Some((_, m)) => {
                let mark: &mut Mark = &mut p.marks[*m];
                mark.text.push_str(&format!(", {} s", num_sig(*t)));
            }
            None => {
                placed.push((here, p.marks.len()));
                p.marks.push(Mark {
                    text: format!("t = {} s", num_sig(*t)),
                    x: here.0,
                    y: here.1,
                    color: FRAME,
                    below: false,
                });
            }
        }
    }
}

/// A cross and the event's label on the body's path at each event time (the nearest row).
fn mark_events(c: &Cols, view: View, p: &mut Panel) {
    let (Some(t), Some(h), Some(v)) = (c.t.as_ref(), c.get(Col::State(view.h)), c.get(Col::State(view.v))) else {
        return;
    };
    let Some((t0, t1)) = min_max(t.iter().copied()) else { return };
    let mut first = true;
    for e in c.spec.events.iter().filter(|e| e.time >= t0 && e.time <= t1) {
        let Some(i) = t
            .iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .min_by(|a, b| (a.1 - e.time).abs().total_cmp(&(b.1 - e.time).abs()))
            .map(|(i, _)| i)
        else {
            continue;
        };
        let (x, y) = (h[i], v[i]);
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let d = 0.08;
        let label = if first { "event".to_string() } else { String::new() };
        first = false;
        p.lines.push(Line {
            label,
            xs: vec![x - d, x + d, f64::NAN, x - d, x + d],
            ys: vec![y - d, y + d, f64::NAN, y + d, y - d],
            color: EVENT,
            stroke: Stroke::Solid(2),
        });
        p.marks.push(Mark {
            text: format!("{} (t = {} s)", e.label, num_sig(e.time)),
            x: x + d,
            y,
            color: EVENT,
            below: true,
        });
    }
}

/// Open-loop figure 1: the combined body's pose (left) and velocity (right) against time.
fn states(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let pose = [
        ("x (north) [m]", false),
        ("y (east) [m]", false),
        ("z (depth, down) [m]", false),
        ("phi (roll) [deg]", true),
        ("theta (pitch) [deg]", true),
        ("psi (yaw) [deg]", true),
    ];
    let vel = [
        "u (surge) [m/s]",
        "v (sway) [m/s]",
        "w (heave) [m/s]",
        "p (roll rate) [deg/s]",
        "q (pitch rate) [deg/s]",
        "r (yaw rate) [deg/s]",
    ];
    let mut panels = Vec::new();
    for k in 0..6 {
        let (label, angle) = pose[k];
        let mut left = c.time_panel(format!("Combined body: {}", label.split(' ').next().unwrap_or(label)), label);
        if let Some(v) = c.get_axis(Col::State(k), angle, k == 5) {
            left.lines.extend(c.tline(&v, "combined body", INK, Stroke::Solid(2)));
        }
        let mut right = c.time_panel(format!("Combined body: {}", vel[k].split(' ').next().unwrap_or(vel[k])), vel[k]);
        if let Some(v) = c.get_axis(Col::State(6 + k), k >= 3, false) {
            right.lines.extend(c.tline(&v, "combined body", INK, Stroke::Solid(2)));
        }
        panels.push(left);
        panels.push(right);
    }
    Some(FigureSpec {
        name: "states".into(),
        title: c.title("States of the combined body: pose (NED) and velocity (body axes)"),
        cols: 2,
        panels,
        size: (WIDTH, 60 + 230 * 6),
        notes: Vec::new(),
    })
}

/// Open-loop figure 2: the applied generalized force, forces and moments.
fn tau(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let mut panels = Vec::new();
    for (base, what, unit) in
        [(0, "Forces X, Y, Z (body axes)", "force [N]"), (3, "Moments K, M, N (about O)", "moment [N m]")]
    {
        let mut p = c.time_panel(format!("Applied {what}"), unit);
        for k in 0..3 {
            if let Some(v) = c.get(Col::Tau(base + k)) {
                p.lines.extend(c.tline(&v, TAU_NAMES[base + k], color(k), pattern(k, 2)));
            }
        }
        panels.push(p);
    }
    Some(FigureSpec {
        name: "tau".into(),
        title: c.title("Applied generalized force tau"),
        cols: 2,
        panels,
        size: (WIDTH, 60 + 360),
        notes: Vec::new(),
    })
}

/// The water at `O`: the current's components and the surface elevation above `O` (drawn only
/// when the spec says the water is not still).
fn water(c: &Cols) -> Option<FigureSpec> {
    c.t.as_ref()?;
    let note = c.spec.water.clone()?;
    let mut current = c.time_panel("Current at O (NED; without the waves' orbital velocity)".into(), "current [m/s]");
    for (k, name) in ["north", "east", "down"].iter().enumerate() {
        if let Some(v) = c.get(Col::Water(k)) {
            current.lines.extend(c.tline(&v, &format!("current {name}"), color(k), Stroke::Solid(2)));
        }
    }
    let mut elevation = c.time_panel("Surface elevation above O (positive up)".into(), "elevation [m]");
    if let Some(v) = c.get(Col::Water(3)) {
        elevation.lines.extend(c.tline(&v, "wave elevation", INK, Stroke::Solid(2)));
    }
    elevation.hlines.push(HLine { label: "still-water level".into(), y: 0.0, color: FRAME, faint: true });
    Some(FigureSpec {
        name: "water".into(),
        title: c.title("Water at O: current and wave elevation"),
        cols: 1,
        panels: vec![current, elevation],
        size: (WIDTH, 60 + 320 * 2 + NOTE_H),
        notes: vec![note],
    })
}

/// The components the `navigation` figure shows (state index, key, axis label, plot unit,
/// angle).
const NAV_AXES: [(usize, &str, &str, &str, bool); 6] = [
    (0, "x", "x (north) [m]", "m", false),
    (1, "y", "y (east) [m]", "m", false),
    (2, "z", "z (depth, down) [m]", "m", false),
    (5, "psi", "psi (yaw) [deg]", "deg", true),
    (6, "u", "u (surge) [m/s]", "m/s", false),
    (8, "w", "w (heave) [m/s]", "m/s", false),
];

/// Keep every k-th sample (and the last) so that at most about `max` remain: for bands whose
/// both edges move (min/max decimation keeps one edge's extrema only).
fn stride<const N: usize>(t: &[f64], cols: [&[f64]; N], max: usize) -> (Vec<f64>, [Vec<f64>; N]) {
    let n = cols.iter().map(|c| c.len()).fold(t.len(), usize::min);
    let k = n.div_ceil(max.max(1)).max(1);
    let keep: Vec<usize> = (0..n).filter(|i| i % k == 0 || i + 1 == n).collect();
    let xs = keep.iter().map(|&i| t[i]).collect();
    (xs, cols.map(|c| keep.iter().map(|&i| c[i]).collect()))
}

/// The filter of an EKF run: for x, y, z, psi, u and w the estimate against the truth inside
/// its +-3 sigma band (left) and the error `x_hat - x` against +-3 sigma (right, angles
/// wrapped); last, the NEES with the two-sided 95% chi-square bounds for 12 degrees of freedom.
/// Drawn only when the spec says the run is an EKF run and the layout records the estimate.
fn navigation(c: &Cols) -> Option<FigureSpec> {
    let t = c.t.as_ref()?;
    let note = c.spec.navigation.clone()?;
    let mut panels = Vec::new();
    for (i, key, label, unit, angle) in NAV_AXES {
        let (Some(mut truth), Some(mut est), Some(var)) =
            (c.get(Col::State(i)), c.get(Col::Estimate(i)), c.get(Col::Variance(i)))
        else {
            continue;
        };
        let mut err: Vec<f64> =
            est.iter().zip(&truth).map(|(e, x)| if angle { wrap_to_pi(e - x) } else { e - x }).collect();
        let mut sig3: Vec<f64> = var.iter().map(|v| 3.0 * v.max(0.0).sqrt()).collect();
        if angle {
            unwrap_angles(&mut truth);
            unwrap_angles(&mut est);
            for v in truth.iter_mut().chain(est.iter_mut()).chain(err.iter_mut()).chain(sig3.iter_mut()) {
                *v = v.to_degrees();
            }
        }
        let mut left = c.time_panel(format!("{key}: estimate vs truth"), label);
        let lo: Vec<f64> = est.iter().zip(&sig3).map(|(e, s)| e - s).collect();
        let hi: Vec<f64> = est.iter().zip(&sig3).map(|(e, s)| e + s).collect();
        let (xs, [lo, hi]) = stride(t, [&lo, &hi], MAX_POINTS);
        left.bands.push(Band { label: format!("{key}_hat ± 3 sigma"), xs, lo, hi, color: color(0) });
        left.lines.extend(c.tline(&truth, &format!("{key} true"), INK, Stroke::Solid(2)));
        left.lines.extend(c.tline(&est, &format!("{key}_hat estimate"), color(1), Stroke::Dashed(2)));
        panels.push(left);
        let inside = err.iter().zip(&sig3).filter(|(e, s)| e.abs() <= **s).count();
        let n = err.len().min(sig3.len()).max(1);
        let mut right = c.time_panel(
            format!("{key}_hat - {key}: {:.1}% of samples inside ± 3 sigma", 100.0 * inside as f64 / n as f64),
            &format!("error [{unit}]"),
        );
        let (xs, hi) = decimate_band(t, &sig3);
        let lo = hi.iter().map(|v| -v).collect();
        right.bands.push(Band { label: "± 3 sigma".into(), xs, lo, hi, color: color(2) });
        right.lines.extend(c.tline(&err, &format!("{key}_hat - {key}"), ALERT, Stroke::Solid(2)));
        right.hlines.push(HLine { label: "zero error".into(), y: 0.0, color: FRAME, faint: true });
        panels.push(right);
    }
    if let Some(nees) = c.get(Col::Nees) {
        let (lo, hi) = nees_bounds_95();
        let inside = nees.iter().filter(|v| **v >= lo && **v <= hi).count();
        let mut p = c.time_panel(
            format!(
                "NEES (12 degrees of freedom): {:.1}% of samples inside the 95% bounds",
                100.0 * inside as f64 / nees.len().max(1) as f64
            ),
            "NEES [-]",
        );
        p.lines.extend(c.tline(&nees, "NEES", INK, Stroke::Solid(2)));
        p.hlines.push(HLine { label: format!("chi2_12(0.025) = {lo:.3}"), y: lo, color: ALERT, faint: false });
        p.hlines.push(HLine { label: format!("chi2_12(0.975) = {hi:.3}"), y: hi, color: ALERT, faint: false });
        p.hlines.push(HLine { label: "12 (expected mean)".into(), y: 12.0, color: FRAME, faint: true });
        // a diverged filter's NEES would flatten the band: clip at 10x the upper bound
        if min_max(nees.iter().copied()).is_some_and(|(_, m)| m > 10.0 * hi) {
            p.y_range = Some((0.0, 10.0 * hi));
            p.title.push_str(" (clipped at 10x the upper bound)");
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    let rows = panels.len().div_ceil(2) as u32;
    Some(FigureSpec {
        name: "navigation".into(),
        title: c.title("Navigation: EKF estimate, error and consistency"),
        cols: 2,
        panels,
        size: (WIDTH, 60 + 300 * rows + NOTE_H),
        notes: vec![note],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_removes_jumps() {
        let mut v = vec![3.0, 3.1, -3.1, -3.0];
        unwrap_angles(&mut v);
        assert!(v.windows(2).all(|w| (w[1] - w[0]).abs() < 1.0));
    }

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = convex_hull(vec![(0.0, 0.0), (1.0, 0.0), (0.5, 0.5), (1.0, 1.0), (0.0, 1.0), (f64::NAN, 0.0)]);
        assert_eq!(h.len(), 5, "{h:?}");
        assert_eq!(h.first(), h.last());
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn mounting_notes() {
        assert_eq!(mount_note("V2", [0.0, 0.0, 0.2]), None);
        assert!(mount_note("V1", [0.0, 0.0, -180.0]).unwrap().contains("V1.theta = -theta"));
        // turned 90 deg: the body's pitch is the vehicle's roll
        let n = mount_note("V3", [0.0, 0.0, 90.0]).unwrap();
        assert!(n.contains("V3.phi = 0.00 phi + 1.00 theta") && n.contains("V3.theta = -1.00 phi + 0.00 theta"), "{n}");
        assert!(mount_note("V4", [10.0, 0.0, 0.0]).unwrap().contains("roll 10"));
    }

    #[test]
    fn same_trace_needs_every_sample() {
        let th = PlotThruster { index: 0, label: "a".into(), min: -100.0, max: 100.0 };
        let a = vec![1.0, f64::NAN, 3.0];
        assert!(same_trace(&(0, &th, a.clone()), &(1, &th, vec![1.0, f64::NAN, 3.0 + 1e-5])));
        assert!(!same_trace(&(0, &th, a.clone()), &(1, &th, vec![1.0, f64::NAN, 3.001])));
        assert!(!same_trace(&(0, &th, a.clone()), &(1, &th, vec![1.0, 2.0, 3.0])));
        assert!(!same_trace(&(0, &th, a), &(1, &th, vec![1.0, f64::NAN])));
    }

    #[test]
    fn verdict_counts_time_outside() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let e = [0.0, 2.0, 2.0, 0.0];
        let tol = [1.0; 4];
        assert!(band_verdict(&t, &e, &tol, "m").contains("2.00 s"));
        assert_eq!(band_verdict(&t, &[0.0; 4], &tol, "m"), "inside band throughout");
    }
}
