//! The closed loop on the paper's experiments: requirements measured, not eyeballed.

use std::path::Path;

use hauv::model::perturbation::Perturbation;
use hauv::scenario::{Scenario, load};
use hauv::sim::run::{RunOptions, run_scenario};
use serde_json::Value;

fn scenario(name: &str) -> Scenario {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)).unwrap()
}

fn axis_error(summary: &Value, axis: &str) -> f64 {
    summary["requirements"]["tracking_within_5pct"][axis]["max_abs_error"].as_f64().unwrap()
}

#[test]
fn paper_trajectory_meets_all_three_requirements() {
    let s = scenario("paper-trajectory.toml");
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    let r = &out.summary["requirements"];
    assert_eq!(out.requirements_pass, Some(true), "{r:#}");
    // the moving axes are x (4 m) and z (2 m): bands 0.2 m and 0.1 m
    for (axis, band) in [("x", 0.2), ("z", 0.1)] {
        let a = &r["tracking_within_5pct"][axis];
        assert!((a["tolerance"].as_f64().unwrap() - band).abs() < 1e-6);
        assert!(a["max_abs_error"].as_f64().unwrap() < band);
    }
    // y and psi do not move: they must hold within the hold bands (0.10 m, 5 deg)
    assert_eq!(r["tracking_within_5pct"]["y"]["moving"], Value::Bool(false));
    assert!((r["tracking_within_5pct"]["y"]["tolerance"].as_f64().unwrap() - 0.1).abs() < 1e-6);
    assert!((r["tracking_within_5pct"]["psi"]["tolerance"].as_f64().unwrap() - 5f64.to_radians()).abs() < 1e-12);
    for arm in ["arm1", "arm2"] {
        let c = &r["connection_intact"][arm];
        assert!(c["peak_force_N"].as_f64().unwrap() < c["rated_force_N"].as_f64().unwrap());
        assert!(c["peak_moment_Nm"].as_f64().unwrap() < c["rated_moment_Nm"].as_f64().unwrap());
        assert!(c["peak_force_N"].as_f64().unwrap() > 10.0, "the arms do carry load");
    }
    assert!(r["attitude_stable"]["max_abs_pitch_deg"].as_f64().unwrap() < 2.0);
    assert!(r["attitude_stable"]["max_abs_roll_deg"].as_f64().unwrap() < 2.0);
    // the run reached the end of the mission
    let fin = &out.summary["final"];
    assert!((fin["x"].as_f64().unwrap() - 4.0).abs() < 0.02 && fin["z"].as_f64().unwrap().abs() < 0.02);
    // the time series has the documented columns
    for c in ["x_d", "e_z", "tol_x", "X", "Z_d", "V1.lat", "V2.axial_stbd", "V1.x", "V2.psi", "arm1.Fz", "arm2.My"] {
        assert!(out.series.index(c).is_some(), "missing column {c}");
    }
    // each vehicle's own thrust wrench (its axes, about its origin) adds up to the applied tau:
    // V1 is turned 180 deg about z, so its x and y axes are O's -x and -y
    let col = |c: &str| out.series.column(c).unwrap();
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
    let paper = run_scenario(&scenario("paper-trajectory.toml"), &RunOptions::default()).unwrap();
    let imp = run_scenario(&scenario("improved-trajectory.toml"), &RunOptions::default()).unwrap();
    assert_eq!(imp.requirements_pass, Some(true));
    let worst = |s: &Value| axis_error(s, "x").max(axis_error(s, "z"));
    let (p, i) = (worst(&paper.summary), worst(&imp.summary));
    assert!(p >= 3.0 * i, "paper {p} m vs improved {i} m");
}

#[test]
fn paper_trajectory_is_robust_to_model_uncertainty() {
    // every hydrodynamic coefficient +-20%, payload mass +-10%, controller unchanged
    let s = scenario("paper-trajectory.toml");
    let cfg = hauv::analysis::robustness::StudyConfig { hydro: 0.2, mass: 0.1, random: 6, seed: 11 };
    let study = hauv::analysis::robustness::robustness_study(&s, &cfg, &|| {}).unwrap();
    assert_eq!(study.runs.len(), 10);
    for r in &study.runs {
        let t = &r.requirements["tracking_within_5pct"];
        assert_eq!(t["pass"], Value::Bool(true), "{}: {t:#}", r.label);
    }
    // the perturbation really changes the plant: errors differ between corners
    let e: Vec<f64> = study
        .runs
        .iter()
        .map(|r| r.requirements["tracking_within_5pct"]["z"]["max_abs_error"].as_f64().unwrap())
        .collect();
    assert!(e.iter().cloned().fold(0.0, f64::max) > 1.05 * e.iter().cloned().fold(f64::INFINITY, f64::min));
}

#[test]
fn heavier_plant_changes_the_run_but_the_controller_is_unchanged() {
    let s = scenario("paper-trajectory.toml");
    let nominal = run_scenario(&s, &RunOptions::default()).unwrap();
    let heavy = run_scenario(
        &s,
        &RunOptions {
            perturbation: Some(Perturbation::Uniform { hydro_factor: 1.0, mass_factor: 1.1 }),
            allow_infeasible: false,
        },
    )
    .unwrap();
    assert_ne!(axis_error(&nominal.summary, "z"), axis_error(&heavy.summary, "z"));
}

#[test]
fn thruster_failure_mid_mission_is_survived_and_its_cost_reported() {
    let s = scenario("failure-trajectory.toml");
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    assert_eq!(out.requirements_pass, Some(true), "{:#}", out.summary["requirements"]);
    let ev = out.summary["events"].as_array().unwrap();
    assert_eq!(ev.len(), 2, "{ev:?}");
    for e in ev {
        assert!(e["what"].as_str().unwrap().contains("V1.vert_a"));
        assert!((e["time"].as_f64().unwrap() - 22.0).abs() < 1e-9);
    }
    // the failed thruster gives no thrust afterwards
    let f = out.series.column("V1.vert_a").unwrap();
    let t = out.series.column("t").unwrap();
    assert!(t.iter().zip(&f).filter(|(t, _)| **t > 22.01).all(|(_, f)| *f == 0.0));
    assert!(t.iter().zip(&f).any(|(t, f)| *t < 22.0 && f.abs() > 1.0), "it worked before");
    // the pre-run check saw it coming: after the failure the lift demand cannot be met in full
    let after = &out.summary["feasibility"]["after_failures"];
    assert!(after["unachieved"][2].as_f64().unwrap() < -50.0, "{after:#}");
    assert_eq!(out.summary["feasibility"]["feasible"], Value::Bool(true));
    // losing a vertical thruster during the surfacing costs heave tolerance
    let imp = &out.summary["failure_impact"]["z"];
    let with = imp["max_abs_error_with_failure"].as_f64().unwrap();
    let without = imp["max_abs_error_without_failure"].as_f64().unwrap();
    assert!(with > 1.5 * without, "{imp:#}");
    assert!(imp["tolerance_lost_pct"].as_f64().unwrap() > 10.0, "{imp:#}");
}

#[test]
fn setpoint_run_reports_settling_and_the_bang_bang_bound() {
    let out = run_scenario(&scenario("paper-setpoint.toml"), &RunOptions::default()).unwrap();
    let bb = out.summary["bang_bang_surge"]["min_time"].as_f64().unwrap();
    let x = &out.summary["metrics"]["axes"][0];
    assert_eq!(x["axis"], "x");
    let settle = x["settling_time"].as_f64().unwrap();
    assert!(bb > 5.0 && bb < 20.0, "bang-bang {bb} s");
    let entry = out.summary["bang_bang_surge"]["band_entry_time"].as_f64().unwrap();
    assert!(entry < bb, "entering the band comes before stopping at the target");
    assert!(settle >= entry && settle < 1.3 * entry, "settling {settle} s vs the bound {entry} s");
    assert!((out.summary["final"]["x"].as_f64().unwrap() - 10.0).abs() < 0.05);
    // with the constrained allocation the same step keeps the body level and the arms within rating
    let imp = run_scenario(&scenario("improved-setpoint.toml"), &RunOptions::default()).unwrap();
    assert_eq!(imp.requirements_pass, Some(true), "{:#}", imp.summary["requirements"]);
}

#[test]
fn mission_beyond_the_thrust_limits_is_refused_before_the_run() {
    let s = scenario("paper-trajectory-s1-limits.toml");
    let e = run_scenario(&s, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("X (surge) needs 780.5") && e.contains("477.3") && e.contains("--allow-infeasible"), "{e}");
    // the joint check (all six DOFs at once through the constrained allocation) agrees
    assert!(e.contains("cannot produce the whole demand at once") && e.contains("Z (heave)"), "{e}");
    let out = run_scenario(&s, &RunOptions { allow_infeasible: true, perturbation: None }).unwrap();
    assert_eq!(out.requirements_pass, Some(false));
}

#[test]
fn slower_controller_rate_holds_the_command() {
    let mut s = scenario("paper-trajectory.toml");
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.ctrl_every = 5; // 20 Hz
    }
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    let zd = out.series.column("Z_d").unwrap();
    // the demand changes only every 5th step
    let changes = zd.windows(2).enumerate().filter(|(_, w)| w[0] != w[1]).map(|(i, _)| (i + 1) % 5).collect::<Vec<_>>();
    assert!(!changes.is_empty() && changes.iter().all(|r| *r == 0), "{:?}", &changes[..changes.len().min(10)]);
    assert_eq!(out.summary["requirements"]["tracking_within_5pct"]["pass"], Value::Bool(true));
}

#[test]
fn three_vehicles_carry_a_cube_along_the_paper_mission() {
    let s = scenario("three-vehicles-box.toml");
    let prop = s.propulsion.as_ref().unwrap();
    assert_eq!(prop.len(), 15);
    assert_eq!(prop.rank(), 6);
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    assert_eq!(out.requirements_pass, Some(true), "{:#}", out.summary["requirements"]);
    for arm in ["arm1", "arm2", "arm3"] {
        assert!(out.summary["requirements"]["connection_intact"][arm]["peak_force_N"].as_f64().unwrap() > 10.0);
    }
    assert!(out.series.index("V3.axial_stbd").is_some() && out.series.index("V3.psi").is_some());
}

#[test]
fn failure_at_start_is_logged_and_a_slow_controller_learns_of_it_late() {
    let mut s = scenario("failure-trajectory.toml");
    s.allocation.failures[0].time = 0.0;
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    let ev = out.summary["events"].as_array().unwrap();
    assert_eq!(ev.len(), 2, "{ev:?}");
    assert!(out.series.column("V1.vert_a").unwrap().iter().all(|f| *f == 0.0));
    // 10 Hz controller: the plant loses the thruster at 22.03 s, the allocation at the next tick
    let mut s = scenario("failure-trajectory.toml");
    s.allocation.failures[0].time = 22.03;
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.ctrl_every = 10;
    }
    let out = run_scenario(&s, &RunOptions::default()).unwrap();
    let times: Vec<f64> =
        out.summary["events"].as_array().unwrap().iter().map(|e| e["time"].as_f64().unwrap()).collect();
    assert!((times[0] - 22.03).abs() < 1e-9 && (times[1] - 22.1).abs() < 1e-9, "{times:?}");
    let t = out.series.column("t").unwrap();
    let f = out.series.column("V1.vert_a").unwrap();
    assert!(t.iter().zip(&f).filter(|(t, _)| **t >= 22.03 - 1e-9).all(|(_, f)| *f == 0.0));
}

#[test]
fn setpoint_with_the_papers_allocation_loses_depth_and_fails() {
    // pseudo-inverse + clipping under saturation: the body pitches and sinks; the verdict says so
    let out = run_scenario(&scenario("paper-setpoint.toml"), &RunOptions::default()).unwrap();
    let r = &out.summary["requirements"];
    assert_eq!(r["attitude_stable"]["pass"], Value::Bool(false), "{r:#}");
    assert_eq!(r["tracking_within_5pct"]["z"]["pass"], Value::Bool(false), "{r:#}");
    assert!(r["attitude_stable"]["max_abs_pitch_deg"].as_f64().unwrap() > 20.0);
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
        let out = run_scenario(&s, &RunOptions::default()).unwrap();
        errors.push((w, axis_error(&out.summary, "x"), axis_error(&out.summary, "z")));
    }
    assert!(errors[0].1 > 0.2, "{errors:?}");
    assert!(errors.windows(2).all(|p| p[1].1 < p[0].1), "{errors:?}");
    let chosen = errors[2];
    assert!(chosen.1 < 0.1 && chosen.2 < 0.05, "{errors:?}");
}
