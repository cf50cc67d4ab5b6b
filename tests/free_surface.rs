//! The free surface: a floating body's equilibrium against the closed form of a sphere cap, the
//! deep-water model exactly when every part is under water, thrusters out of the water.

#[path = "common/run.rs"]
mod run;
use run::{column, run};

use hauv::app::RunOptions;
use hauv::base::math::{Vector6, Vector12};
use hauv::model::composition::{Coupling, compose, free_surface_of};
use hauv::model::part::PartKind;
use hauv::model::shapes::{DragOverrides, Fluid, sphere};
use hauv::record::NoRecorder;
use hauv::sim::{Clock, ConstantTau, Plant, simulate};

const ENV: Fluid = Fluid { rho: 1025.0, gravity: 9.80665 };

/// Depth of the centre of a floating sphere of radius `a` whose submerged volume is `v` (the cap
/// `pi h^2 (3a - h) / 3` of height `h`, solved by bisection): `h - a`.
fn floating_centre_depth(a: f64, v: f64) -> f64 {
    let cap = |h: f64| std::f64::consts::PI * h * h * (3.0 * a - h) / 3.0;
    let (mut lo, mut hi) = (0.0, 2.0 * a);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cap(mid) < v { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi) - a
}

#[test]
fn a_sphere_pushed_up_floats_where_its_wet_cap_balances_weight_and_push() {
    // a 1 m sphere of 2000 kg (B = 42.1 kN, W = 19.6 kN), pushed up by 3 kN from 3 m down
    let a = 1.0;
    let drag = DragOverrides { linear_damping: 3000.0, ..DragOverrides::default() };
    let s = sphere("ball", PartKind::Payload, a, 2000.0, 0.4, ENV, drag);
    let body = compose(vec![s.clone()], Coupling::Full).unwrap();
    let fs = free_surface_of(&body.parts, Coupling::Full).unwrap();
    let plant = Plant {
        model: body.model.clone().with_free_surface(fs),
        parts: body.parts.clone(),
        parts_at_o: body.parts_at_o.clone(),
        environment: hauv::environment::Environment::still(),
        free_surface: true,
    };
    let push = 3000.0;
    let mut x0 = Vector12::zeros();
    x0[2] = 3.0;
    let mut drive = ConstantTau(Vector6::new(0.0, 0.0, -push, 0.0, 0.0, 0.0));
    let x = simulate(&plant, None, Clock { dt: 0.01, steps: 30_000 }, &x0, &mut drive, &mut NoRecorder).unwrap();
    // equilibrium: the wet cap's buoyancy and the push carry the weight, rho g V_wet + push = W
    let v_wet = (s.weight - push) / (ENV.rho * ENV.gravity);
    let expect = floating_centre_depth(a, v_wet);
    assert!((x[2] - expect).abs() < 0.01, "centre at {} m, closed form {expect} m", x[2]);
    assert!(x[8].abs() < 1e-3, "at rest: w = {}", x[8]);
    // without the free surface the same push lifts it forever (it leaves any depth range)
    let deep = Plant { model: body.model.clone(), free_surface: false, ..plant };
    let x = simulate(&deep, None, Clock { dt: 0.01, steps: 3000 }, &x0, &mut drive, &mut NoRecorder).unwrap();
    assert!(x[2] < -5.0, "deep-water model: {} m", x[2]);
}

#[test]
fn at_depth_the_free_surface_changes_nothing() {
    // every part stays > 2 m under: the free-surface plant is the deep-water one, bit for bit
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let s = hauv::scenario::load(&dir.join("paper-trajectory.toml")).unwrap();
    assert!(s.free_surface, "on by default");
    let mut deep = s.clone();
    deep.free_surface = false;
    let (a, b) = (run(&s, &RunOptions::default()).unwrap(), run(&deep, &RunOptions::default()).unwrap());
    assert_eq!(a.series.to_csv(), b.series.to_csv());
    assert!(b.cl().requirements.submerged.is_none(), "no free surface, no submerged requirement");
}

#[test]
fn the_literal_paper_mission_breaks_the_surface() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let s = hauv::scenario::load(&dir.join("paper-trajectory-literal-surface.toml")).unwrap();
    let out = run(&s, &RunOptions::default()).unwrap();
    let sub = out.cl().requirements.submerged.clone().unwrap();
    assert!(!sub.pass && sub.min_clearance_m < -0.3, "{sub:?}");
    assert!(!out.cl().all_requirements_met);
    // at t = 0 (z(O) = 0) the vertical thrusters sit 0.15 m above O: out of the water, no thrust
    let t = out.series.column(hauv::output::ColumnLayout::T);
    let f = column(&out.series, "V1.vert_a").unwrap();
    assert_eq!((t[0], f[0]), (0.0, 0.0));
    // under water later in the dive they work
    assert!(f.iter().any(|v| v.abs() > 10.0));
}

#[test]
fn at_depth_zero_the_paper_body_loses_the_buoyancy_an_independent_derivation_gives() {
    // independent derivation (hull boxes 1.44 x 0.82 x 0.80 m centred 0.15 m above each vehicle
    // origin, spherical cap, circular segments of the arms): at z(O) = 0 the body loses
    // 6840.49 N of buoyancy and W - B_wet = +6938.47 N; at 1 m and 3 m nothing is lost
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let s = hauv::scenario::load(&dir.join("paper-trajectory.toml")).unwrap();
    let plant = hauv::app::plant(&s, None).unwrap();
    let at = |z: f64| plant.model.immersion(&Vector6::new(0.0, 0.0, z, 0.0, 0.0, 0.0)).unwrap();
    let surface = at(0.0);
    // g_z = -(W - B_wet) in Fossen's sign (the restoring force is its negative)
    assert!((-surface.restoring[2] - 6938.47).abs() < 1.0, "W - B_wet = {}", -surface.restoring[2]);
    let deep = at(3.0);
    assert!(deep.all_submerged && (-deep.restoring[2] - 97.99).abs() < 0.01, "{}", -deep.restoring[2]);
    assert!(at(1.0).all_submerged);
    assert!((surface.fractions[0] - 0.3125).abs() < 1e-9, "vehicle hull fraction {}", surface.fractions[0]);
}

/// Records the thrust of the first step.
struct FirstThrust(Vec<f64>);

impl hauv::record::Recorder for FirstThrust {
    fn record(&mut self, r: &hauv::record::StepRecord<'_>) -> Result<(), hauv::base::error::Error> {
        if r.step == 0 {
            self.0 = r.thrust.to_vec();
        }
        Ok(())
    }
}

#[test]
fn a_steeply_pitched_body_below_the_surface_still_loses_the_thrusters_it_lifts_out() {
    // O at 0.5 m, pitched 80 deg: a thruster far forward rises above the surface although O is
    // deeper than any thruster's vertical offset; each thruster's depth is recomputed here
    use hauv::app::run::{clock, closed_loop_driver, plant};
    use hauv::model::kinematics::rotation_from_rpy_deg;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut s = hauv::scenario::load(&dir.join("paper-trajectory.toml")).unwrap();
    let (z, pitch): (f64, f64) = (0.5, 80.0);
    s.initial[2] = z;
    s.initial[4] = pitch.to_radians();
    s.duration = 10.0 * s.dt;
    let p = plant(&s, None).unwrap();
    let fleet = s.fleet().unwrap();
    let r = rotation_from_rpy_deg([0.0, pitch, 0.0]);
    let depth: Vec<f64> = fleet.propulsion.thrusters().iter().map(|th| z + (r * th.position).z).collect();
    let reach = fleet.propulsion.thrusters().iter().map(|th| th.position.z.abs()).fold(0.0, f64::max);
    assert!(z > reach && depth.iter().any(|d| *d <= 0.0) && depth.iter().any(|d| *d > 0.1), "{depth:?}");
    let mut d = closed_loop_driver(&s, s.closed_loop().unwrap(), fleet, &p, [0.0; 4], true).unwrap();
    let mut rec = FirstThrust(Vec::new());
    simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut rec).unwrap();
    assert_eq!(rec.0.len(), depth.len());
    for (j, (f, d)) in rec.0.iter().zip(&depth).enumerate() {
        if *d <= 0.0 {
            assert_eq!(*f, 0.0, "thruster {j} at depth {d} m gave {f} N");
        }
    }
    assert!(
        rec.0.iter().zip(&depth).any(|(f, d)| *d > 0.0 && f.abs() > 0.1),
        "no submerged thruster worked: {:?}",
        rec.0
    );
}

/// Counts the records with and without a clearance; asks for `need`.
struct ClearanceSpy {
    need: hauv::record::ClearanceNeed,
    with: usize,
    without: usize,
}

impl hauv::record::Recorder for ClearanceSpy {
    fn clearance_need(&self) -> hauv::record::ClearanceNeed {
        self.need
    }
    fn record(&mut self, r: &hauv::record::StepRecord<'_>) -> Result<(), hauv::base::error::Error> {
        if r.clearance.is_some() {
            self.with += 1
        } else {
            self.without += 1
        }
        Ok(())
    }
}

#[test]
fn the_metrics_skip_the_clearance_of_steps_provably_deeper_and_measure_the_same() {
    use hauv::record::ClearanceNeed;
    // the paper mission (deepest 2 m below its start, so most steps are skipped), the literal
    // one that breaks the surface, and sea state 4 (waves: the floor allows for the deepest trough)
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for (file, least_skipped) in [
        ("paper-trajectory.toml", 0.5),
        ("paper-trajectory-literal-surface.toml", 0.1),
        ("paper-trajectory-sea-state-4.toml", 0.0),
    ] {
        let s = hauv::scenario::load(&dir.join(file)).unwrap();
        let p = hauv::app::plant(&s, None).unwrap();
        let (fleet, cfg) = (s.fleet().unwrap(), s.closed_loop().unwrap());
        let metrics = |need: ClearanceNeed| {
            let mut m = hauv::analysis::RunMetrics::new(hauv::app::run::metrics_spec(&s, cfg, fleet));
            let mut d = hauv::app::run::closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true).unwrap();
            let mut spy = ClearanceSpy { need, with: 0, without: 0 };
            simulate(&p, Some(fleet), hauv::app::run::clock(&s), &s.initial, &mut d, &mut (&mut m, &mut spy)).unwrap();
            (m.finish().unwrap(), spy)
        };
        // the spy never asks (so the metrics decide), or asks for every step
        let (skipping, spy) = metrics(ClearanceNeed::Below(f64::NEG_INFINITY));
        let (every, all) = metrics(ClearanceNeed::Every);
        assert_eq!(all.without, 0, "{file}: a step without its clearance although one was asked for");
        let steps = spy.with + spy.without;
        assert!(
            spy.without as f64 >= least_skipped * steps as f64,
            "{file}: {} of {steps} steps skipped, expected at least {least_skipped} of them",
            spy.without
        );
        let (a, b) = (skipping.surface_clearance.as_ref().unwrap(), every.surface_clearance.as_ref().unwrap());
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{file}: the least clearance moved");
        assert_eq!(format!("{skipping:?}"), format!("{every:?}"), "{file}: the metrics moved");
    }
}
