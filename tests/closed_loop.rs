//! The closed loop on the paper's experiments: requirements measured, not eyeballed.

use std::path::Path;

#[path = "common/run.rs"]
mod run;
use run::{Out, column, run};

use hauv::app::RunOptions;
use hauv::base::dof::Axis;
use hauv::model::perturbation::Perturbation;
use hauv::output::ColumnLayout;
use hauv::record::EventKind;
use hauv::scenario::{Scenario, load};

fn scenario(name: &str) -> Scenario {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)).unwrap()
}

fn axis_error(out: &Out, axis: Axis) -> f64 {
    out.cl().requirements.tracking_within_tolerance.axis(axis).judged_max_error
}

#[test]
fn paper_trajectory_meets_all_three_requirements() {
    let s = scenario("paper-trajectory.toml");
    let out = run(&s, &RunOptions::default()).unwrap();
    let r = &out.cl().requirements;
    assert_eq!(out.requirements_pass, Some(true), "{r:#?}");
    let t = &r.tracking_within_tolerance;
    assert_eq!(t.tolerance_fraction, 0.05);
    // the moving axes are x (4 m) and z (2 m): bands 0.2 m and 0.1 m
    for (axis, band) in [(Axis::X, 0.2), (Axis::Z, 0.1)] {
        let a = t.axis(axis);
        assert!((a.tolerance - band).abs() < 1e-6);
        assert!(a.judged_max_error < band);
    }
    // y and psi do not move: they must hold within the hold bands (0.10 m, 5 deg)
    assert!(!t.axis(Axis::Y).moving);
    assert!((t.axis(Axis::Y).tolerance - 0.1).abs() < 1e-6);
    assert!((t.axis(Axis::Psi).tolerance - 5f64.to_radians()).abs() < 1e-12);
    assert_eq!(r.connection_intact.connections.len(), 2);
    for c in &r.connection_intact.connections {
        assert!(c.peak_force < c.rated_force.unwrap());
        assert!(c.peak_moment < c.rated_moment.unwrap());
        assert!(c.peak_force > 10.0, "the arms do carry load");
    }
    // each vehicle's surge drag acts at its hydro origin 0.15 m above O: about 3 deg of pitch
    assert!(r.attitude_stable.max_abs_pitch_deg < 4.0);
    assert!(r.attitude_stable.max_abs_roll_deg < 2.0);
    // the run reached the end of the mission
    let fin = &out.summary.final_state;
    assert!((fin.x - 4.0).abs() < 0.02 && (fin.z - 3.0).abs() < 0.02, "back at the 3 m datum: {fin:?}");
    // at the datum every part stays well under the free surface
    let sub = r.submerged.as_ref().expect("free surface on by default");
    assert!(sub.pass && sub.min_clearance_m > 2.0, "{sub:?}");
    // the time series has the documented columns
    for c in ["x_d", "e_z", "tol_x", "X", "Z_d", "V1.lat", "V2.axial_stbd", "V1.x", "V2.psi", "arm1.Fz", "arm2.My"] {
        assert!(column(&out.series, c).is_some(), "missing column {c}");
    }
    // each vehicle's own thrust wrench (its axes, about its origin) adds up to the applied tau:
    // V1 is turned 180 deg about z, so its x and y axes are O's -x and -y
    let col = |c: &str| column(&out.series, c).unwrap();
    let (x, v1, v2) = (col("X"), col("V1.tau_X"), col("V2.tau_X"));
    let (z, v1z, v2z) = (col("Z"), col("V1.tau_Z"), col("V2.tau_Z"));
    for i in [500, 1500, 2500] {
        assert!((x[i] - (v2[i] - v1[i])).abs() < 1e-9 * x[i].abs().max(1.0), "row {i}");
        assert!((z[i] - (v2z[i] + v1z[i])).abs() < 1e-9 * z[i].abs().max(1.0), "row {i}");
    }
    // the turned vehicle moves backwards in its own axes while the body advances
    let (u, u1) = (col("u"), col("V1.u"));
    assert!(u[1500] > 0.3 && (u1[1500] + u[1500]).abs() < 1e-9);
}

#[test]
fn improved_controller_is_at_least_three_times_more_accurate() {
    let paper = run(&scenario("paper-trajectory.toml"), &RunOptions::default()).unwrap();
    let imp = run(&scenario("improved-trajectory.toml"), &RunOptions::default()).unwrap();
    assert_eq!(imp.requirements_pass, Some(true));
    let worst = |o: &Out| axis_error(o, Axis::X).max(axis_error(o, Axis::Z));
    let (p, i) = (worst(&paper), worst(&imp));
    assert!(p >= 3.0 * i, "paper {p} m vs improved {i} m");
}

#[test]
fn paper_trajectory_is_robust_to_model_uncertainty() {
    // every hydrodynamic coefficient +-20%, payload mass +-10%, controller unchanged
    let s = scenario("paper-trajectory.toml");
    let cfg = hauv::app::StudyConfig { hydro: 0.2, mass: 0.1, random: 6, seed: 11 };
    let study = hauv::app::robustness_study(&s, &cfg, &|| {}).unwrap();
    assert_eq!(study.runs.len(), 10);
    for r in &study.runs {
        let t = &r.requirements.tracking_within_tolerance;
        assert!(t.pass, "{}: {t:#?}", r.label);
    }
    // the perturbation really changes the plant: errors differ between corners
    let e: Vec<f64> =
        study.runs.iter().map(|r| r.requirements.tracking_within_tolerance.axis(Axis::Z).max_abs_error).collect();
    assert!(e.iter().cloned().fold(0.0, f64::max) > 1.05 * e.iter().cloned().fold(f64::INFINITY, f64::min));
}

#[test]
fn heavier_plant_changes_the_run_but_the_controller_is_unchanged() {
    let s = scenario("paper-trajectory.toml");
    let nominal = run(&s, &RunOptions::default()).unwrap();
    let heavy = run(
        &s,
        &RunOptions {
            perturbation: Some(Perturbation::Uniform { hydro_factor: 1.0, mass_factor: 1.1 }),
            allow_infeasible: false,
        },
    )
    .unwrap();
    assert_ne!(axis_error(&nominal, Axis::Z), axis_error(&heavy, Axis::Z));
}

#[test]
fn thruster_failure_mid_mission_is_survived_and_its_cost_reported() {
    let s = scenario("failure-trajectory.toml");
    let out = run(&s, &RunOptions::default()).unwrap();
    assert_eq!(out.requirements_pass, Some(true), "{:#?}", out.cl().requirements);
    let ev = &out.cl().events;
    assert_eq!(ev.len(), 2, "{ev:?}");
    assert!(matches!(ev[0].kind, EventKind::ThrusterFailed { .. }));
    assert!(matches!(ev[1].kind, EventKind::AllocationReconfigured { .. }));
    for e in ev {
        assert_eq!(e.subject, "V1.vert_a");
        assert!(e.describe().contains("V1.vert_a"));
        assert!((e.time - 22.0).abs() < 1e-9);
    }
    // the failed thruster gives no thrust afterwards
    let f = column(&out.series, "V1.vert_a").unwrap();
    let t = out.series.column(ColumnLayout::T);
    assert!(t.iter().zip(&f).filter(|(t, _)| **t > 22.01).all(|(_, f)| *f == 0.0));
    assert!(t.iter().zip(&f).any(|(t, f)| *t < 22.0 && f.abs() > 1.0), "it worked before");
    // the pre-run check saw it coming: after the failure the lift demand cannot be met in full
    let feas = out.cl().feasibility.as_ref().unwrap();
    let after = feas.after_failures.as_ref().unwrap();
    assert!(after.unachieved[2] < -50.0, "{after:#?}");
    assert!(feas.feasible);
    // losing a vertical thruster during the surfacing costs heave tolerance
    let imp = out.cl().failure_impact.as_ref().unwrap().iter().find(|i| i.axis == Axis::Z).unwrap();
    assert!(imp.max_abs_error_with_failure > 1.5 * imp.max_abs_error_without_failure, "{imp:#?}");
    assert!(imp.tolerance_lost_pct > 10.0, "{imp:#?}");
}

#[test]
fn setpoint_run_reports_settling_and_the_bang_bang_bound() {
    let s = scenario("paper-setpoint.toml");
    let out = run(&s, &RunOptions::default()).unwrap();
    let bound = out.cl().bang_bang_surge.as_ref().unwrap();
    let (bollard, bb) = (bound.bollard, bound.speed_dependent);
    let x = out.cl().metrics.axis(Axis::X);
    let settle = x.settling_time.unwrap();
    assert!(bb.min_time > 5.0 && bb.min_time < 20.0, "bang-bang {bb:?}");
    let entry = bb.band_entry_time.unwrap();
    assert!(entry < bb.min_time, "entering the band comes before stopping at the target");
    // the thrust lost at speed makes the honest bound later than the bollard one, and the run,
    // saturated, is at that bound (it cannot beat it by more than the 1-D model's round-off)
    assert!(entry > bollard.band_entry_time.unwrap() + 0.1, "{bound:#?}");
    // within 1%: the 1-D bound neglects the pitch that the vehicles' surge drag (0.15 m above O) causes
    assert!(settle >= 0.99 * entry && settle < 1.05 * entry, "settling {settle} s vs the bound {entry} s");
    assert!((out.summary.final_state.x - 10.0).abs() < 0.05);
    // the speed-dependent forces are the thrust model's at the advance speed of pure surge: the
    // surge pair is V2's axials at +n_max and V1's (turned) at -n_max, cos 10 deg along x each
    let prop = s.propulsion().unwrap();
    let th = |name: &str| prop.thrusters().iter().find(|t| t.name == name).unwrap();
    let (v2, v1) = (th("V2.axial_port"), th("V1.axial_port"));
    let nmax = v2.model.max_shaft_speed;
    let cos10 = 0.984808;
    assert!((v2.direction.x - cos10).abs() < 1e-6 && (v1.direction.x + cos10).abs() < 1e-6);
    assert!(
        bound.thrust_at_speed.iter().any(|t| t.speed == 0.5) && bound.thrust_at_speed.iter().any(|t| t.speed == 1.0)
    );
    for t in &bound.thrust_at_speed {
        let u = t.speed;
        let ahead = 2.0 * cos10 * (v2.model.thrust(nmax, cos10 * u) - v1.model.thrust(-nmax, -cos10 * u));
        let astern = 2.0 * cos10 * (v2.model.thrust(-nmax, cos10 * u) - v1.model.thrust(nmax, -cos10 * u));
        assert!((t.accelerating - ahead).abs() < 1e-6 * ahead, "{u} m/s: {} vs {ahead}", t.accelerating);
        assert!((t.braking - astern).abs() < 1e-6 * ahead, "{u} m/s: {} vs {astern}", t.braking);
    }
    let at_rest = &bound.thrust_at_speed[0];
    assert_eq!((at_rest.speed, at_rest.accelerating), (0.0, bollard.accelerating_force));
    // with the constrained allocation the same step keeps the body level and the arms within rating
    let imp = run(&scenario("improved-setpoint.toml"), &RunOptions::default()).unwrap();
    assert_eq!(imp.requirements_pass, Some(true), "{:#?}", imp.cl().requirements);
}

#[test]
fn mission_beyond_the_thrust_limits_is_refused_before_the_run() {
    let s = scenario("paper-trajectory-s1-limits.toml");
    let e = run(&s, &RunOptions::default()).err().unwrap().to_string();
    assert!(
        e.contains("X (surge force) needs 780.5") && e.contains("477.3") && e.contains("--allow-infeasible"),
        "{e}"
    );
    // the joint check (all six DOFs at once through the constrained allocation) agrees
    assert!(e.contains("cannot produce the whole demand at once") && e.contains("Z (heave force)"), "{e}");
    let out = run(&s, &RunOptions { allow_infeasible: true, perturbation: None }).unwrap();
    assert_eq!(out.requirements_pass, Some(false));
}

#[test]
fn slower_controller_rate_holds_the_command() {
    let mut s = scenario("paper-trajectory.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.ctrl_every = 5; // 20 Hz
    }
    let out = run(&s, &RunOptions::default()).unwrap();
    let zd = column(&out.series, "Z_d").unwrap();
    // the demand changes only every 5th step
    let changes = zd.windows(2).enumerate().filter(|(_, w)| w[0] != w[1]).map(|(i, _)| (i + 1) % 5).collect::<Vec<_>>();
    assert!(!changes.is_empty() && changes.iter().all(|r| *r == 0), "{:?}", &changes[..changes.len().min(10)]);
    assert!(out.cl().requirements.tracking_within_tolerance.pass);
}

#[test]
fn three_vehicles_carry_a_cube_along_the_paper_mission() {
    let s = scenario("three-vehicles-box.toml");
    let prop = s.propulsion().unwrap();
    assert_eq!(prop.len(), 15);
    assert_eq!(prop.rank(), 6);
    let out = run(&s, &RunOptions::default()).unwrap();
    assert_eq!(out.requirements_pass, Some(true), "{:#?}", out.cl().requirements);
    let arms = &out.cl().requirements.connection_intact.connections;
    assert_eq!(arms.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["arm1", "arm2", "arm3"]);
    assert!(arms.iter().all(|a| a.peak_force > 10.0));
    assert!(column(&out.series, "V3.axial_stbd").is_some() && column(&out.series, "V3.psi").is_some());
}

#[test]
fn failure_at_start_is_logged_and_a_slow_controller_learns_of_it_late() {
    let mut s = scenario("failure-trajectory.toml");
    s.allocation.failures[0].time = 0.0;
    let out = run(&s, &RunOptions::default()).unwrap();
    assert_eq!(out.cl().events.len(), 2, "{:?}", out.cl().events);
    assert!(column(&out.series, "V1.vert_a").unwrap().iter().all(|f| *f == 0.0));
    // 10 Hz controller: the plant loses the thruster at 22.03 s, the allocation at the next tick
    let mut s = scenario("failure-trajectory.toml");
    s.allocation.failures[0].time = 22.03;
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.ctrl_every = 10;
    }
    let out = run(&s, &RunOptions::default()).unwrap();
    let times: Vec<f64> = out.cl().events.iter().map(|e| e.time).collect();
    assert!((times[0] - 22.03).abs() < 1e-9 && (times[1] - 22.1).abs() < 1e-9, "{times:?}");
    let t = out.series.column(ColumnLayout::T);
    let f = column(&out.series, "V1.vert_a").unwrap();
    assert!(t.iter().zip(&f).filter(|(t, _)| **t >= 22.03 - 1e-9).all(|(_, f)| *f == 0.0));
}

#[test]
fn setpoint_with_the_papers_allocation_loses_depth_and_fails() {
    // pseudo-inverse + clipping under saturation: the body pitches and sinks; the verdict says so
    let out = run(&scenario("paper-setpoint.toml"), &RunOptions::default()).unwrap();
    let r = &out.cl().requirements;
    assert!(!r.attitude_stable.pass, "{r:#?}");
    assert!(!r.tracking_within_tolerance.axis(Axis::Z).pass, "{r:#?}");
    assert!(r.attitude_stable.max_abs_pitch_deg > 20.0);
}

#[test]
fn gain_sweep_backs_the_chosen_natural_frequency() {
    // the paper scenario's gains come from kp = M w^2, kd = 1.8 M w, ki = kp w / 8 with the axis
    // masses of `hauv body`; w = 1 rad/s misses the 0.20 m band in x, w = 2.5 (chosen) keeps
    // both axes inside half of their bands
    let base = scenario("paper-trajectory.toml");
    let m = base.body.model().mass_matrix().diagonal();
    let mut errors = Vec::new();
    for w in [1.0, 2.0, 2.5, 3.0] {
        let mut s = base.clone();
        if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
            for (g, mass) in
                [(&mut c.gains.x, m[0]), (&mut c.gains.y, m[1]), (&mut c.gains.z, m[2]), (&mut c.gains.psi, m[5])]
            {
                g.kp = mass * w * w;
                g.kd = 1.8 * mass * w;
                g.ki = g.kp * w / 8.0;
            }
        }
        let out = run(&s, &RunOptions::default()).unwrap();
        errors.push((w, axis_error(&out, Axis::X), axis_error(&out, Axis::Z)));
    }
    assert!(errors[0].1 > 0.2, "{errors:?}");
    assert!(errors.windows(2).all(|p| p[1].1 < p[0].1), "{errors:?}");
    let chosen = errors[2];
    assert!(chosen.1 < 0.1 && chosen.2 < 0.05, "{errors:?}");
}

#[test]
fn the_tracking_requirement_is_named_for_its_fraction() {
    // regression: with `tolerance = 0.10` the band was 0.40 m but the requirement was still
    // called `tracking_within_5pct` and its text said 5%
    let mut s = scenario("paper-trajectory.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.tolerance = 0.10;
    }
    let out = run(&s, &RunOptions::default()).unwrap();
    let t = &out.cl().requirements.tracking_within_tolerance;
    assert_eq!(t.tolerance_fraction, 0.10);
    assert!((t.axis(Axis::X).tolerance - 0.40).abs() < 1e-9, "{t:#?}");
    assert!(t.definition.contains("10%") && !t.definition.contains("5%"), "{}", t.definition);
    // what summary.json says
    let json = serde_json::to_value(&out.summary).unwrap();
    let r = &json["requirements"];
    assert!(r.get("tracking_within_5pct").is_none(), "{r:#}");
    assert_eq!(r["tracking_within_tolerance"]["tolerance_fraction"], 0.1);
    assert_eq!(r["tracking_within_tolerance"]["axes"][0]["axis"], "x");
    assert_eq!(json["all_requirements_met"], true);
    assert_eq!(json["mode"], "closed_loop");
}

#[test]
fn non_finite_results_are_errors_naming_where_they_arose() {
    // a set point at 1e300 m: the error and its RMS overflow; never `null` in summary.json
    let mut s = scenario("paper-setpoint.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.setpoint[0] = 1e300;
    }
    let e = run(&s, &RunOptions { allow_infeasible: true, perturbation: None }).err().expect("refused").to_string();
    assert!(e.contains("non-finite") || e.contains("diverged"), "{e}");
    // a gain of 1e308 on a 3 m error: the demand overflows at the first step, also without a
    // time series
    let mut s = scenario("paper-trajectory.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.gains.x.kp = 1e308;
    }
    s.initial[0] = -3.0;
    let e = hauv::app::run_scenario(&s, &RunOptions::default(), &mut hauv::record::NoRecorder).unwrap_err().to_string();
    assert!(e.contains("non-finite") && e.contains("t = 0 s"), "{e}");
    let study =
        hauv::app::robustness_study(&s, &hauv::app::StudyConfig { hydro: 0.2, mass: 0.1, random: 0, seed: 1 }, &|| {});
    assert!(study.is_err(), "a robustness study of it is refused too");
}

#[test]
fn a_setpoint_never_reached_reports_its_error_and_a_heading_step_is_wrapped() {
    // 1000 m away in 40 s: never settles; the error reported is the largest over the run
    let mut s = scenario("improved-setpoint.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.setpoint[0] = 1000.0;
    }
    let out = run(&s, &RunOptions { allow_infeasible: true, perturbation: None }).unwrap();
    let x = out.cl().metrics.axis(Axis::X);
    assert!(x.settling_time.is_none() && !x.within_tolerance);
    assert!(x.max_abs_error > 900.0, "{x:#?}");
    // starting at psi = 2 pi + 0.01 with a set point of psi = 0 is a 0.01 rad step, not 6.29 rad
    let mut s = scenario("improved-setpoint.toml");
    s.initial[5] = std::f64::consts::TAU + 0.01;
    let cfg = s.closed_loop().unwrap().clone();
    let axes = hauv::app::axes::reference_axes(&s, &cfg);
    assert!((axes[3].travel() - 0.01).abs() < 1e-12, "{:?}", axes[3]);
}

#[test]
fn every_shipped_scenario_has_unique_column_names() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let s = load(&p).unwrap();
        let names = ColumnLayout::for_scenario(&s).names();
        let unique: std::collections::BTreeSet<&String> = names.iter().collect();
        assert_eq!(unique.len(), names.len(), "{}: duplicate column names", p.display());
        n += 1;
    }
    assert!(n >= 10, "{n} scenarios");
}

#[test]
fn restoring_feedforward_keeps_the_righting_moment() {
    // hold station with the restoring feedforward and no roll/pitch PD, released at 5 deg of
    // roll: the righting moment B BG sin(phi) must bring it back (cancelling it, as a full g(eta)
    // feedforward did, leaves the body without attitude stiffness and the roll stays)
    let mut s = scenario("improved-setpoint.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.setpoint = [0.0, 0.0, 3.0, 0.0];
        c.gains.roll = None;
        c.gains.pitch = None;
        c.feedforward.restoring = true;
    }
    s.initial[3] = 5f64.to_radians();
    s.duration = 20.0;
    let out = run(&s, &RunOptions::default()).unwrap();
    let phi = out.series.column(out.series.layout().state(3));
    let late = phi[phi.len() - 500..].iter().fold(0.0f64, |a, v| a.max(v.abs())).to_degrees();
    // 0.07 deg with the righting moment kept; 1.3 deg when the feedforward cancels it
    assert!(late < 0.3, "roll after 15 s: {late} deg (released at 5 deg)");
    // and the net weight is still fed forward: the heave channel holds depth
    assert!((out.summary.final_state.z - 3.0).abs() < 0.02, "{}", out.summary.final_state.z);
}

#[test]
fn the_controller_is_told_the_current_only_when_asked() {
    // improved mission in a 0.3 m/s northward current: by default the feedforward assumes still
    // water (the integrators find the drag); `current_estimate = "true"` is an ideal current sensor
    let mut s = scenario("improved-trajectory.toml");
    s.environment = hauv::environment::Environment::constant(hauv::base::math::Vector3::new(0.3, 0.0, 0.0));
    let honest = run(&s, &RunOptions::default()).unwrap();
    assert_eq!(honest.cl().current_assumed_by_controller, [0.0; 3]);
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.current_estimate = hauv::scenario::CurrentEstimate::True;
    }
    let told = run(&s, &RunOptions::default()).unwrap();
    assert_eq!(told.cl().current_assumed_by_controller, [0.3, 0.0, 0.0]);
    let (e0, e1) = (axis_error(&honest, Axis::X), axis_error(&told, Axis::X));
    assert!(e0 > 1.5 * e1, "x error without the current's estimate {e0} m, with it {e1} m");
}

#[test]
fn a_far_set_point_bound_costs_no_more_than_a_near_one() {
    // regression: the bang-bang bound of a 30 km set point took 3 min 40 s (1 ms steps over the
    // whole 24 000 s profile, 80 times); its step now scales with the switch time
    let mut s = scenario("improved-setpoint.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.setpoint[0] = 30_000.0;
    }
    s.duration = 0.1;
    let t0 = std::time::Instant::now();
    let out = run(&s, &RunOptions { allow_infeasible: true, perturbation: None }).unwrap();
    assert!(t0.elapsed().as_secs_f64() < 5.0, "{:?}", t0.elapsed());
    let bb = out.cl().bang_bang_surge.as_ref().unwrap();
    // cruising at the terminal speed: the bound is about distance / speed
    let t = bb.speed_dependent.min_time;
    assert!(
        t > 30_000.0 / bb.speed_dependent.peak_speed && t < 1.01 * 30_000.0 / bb.speed_dependent.peak_speed + 20.0,
        "{t}"
    );
}

#[test]
fn a_mission_demand_that_is_not_finite_is_an_error_not_feasible() {
    // a NaN current makes the drag of the demand NaN: every comparison with it is false, so
    // before this check it read as "no demand" and the mission as feasible
    use hauv::analysis::feasibility::mission_feasibility;
    use hauv::base::math::Vector3;
    let s = hauv::scenario::builtin_default().unwrap();
    let (mission, p) = (s.mission.as_ref().unwrap(), s.propulsion().unwrap());
    let at = |current: Vector3| {
        mission_feasibility(mission, s.body.model(), &p.attainable(), None, &current, 0.1, s.duration)
    };
    assert!(at(Vector3::zeros()).unwrap().feasible);
    let e = at(Vector3::new(f64::NAN, 0.0, 0.0)).unwrap_err().to_string();
    assert!(e.starts_with("non-finite value: the mission's demand") && e.contains("at t = 0 s is NaN"), "{e}");
}
