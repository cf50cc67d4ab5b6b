//! The water acting on the body: waves and currents through the equations of motion, the free
//! surface and the run's outputs, against closed forms computed here.

#[path = "common/parts.rs"]
mod parts;

use hauv::base::math::{Matrix3, Vector3, Vector6};
use hauv::environment::current::{Current, CurrentComponent, Profile};
use hauv::environment::waves::{SeaSpec, Spectrum, WaveField};
use hauv::environment::{Environment, Water};
use hauv::model::composition::{Coupling, compose};
use hauv::model::connection::PartDynamics;
use hauv::model::part::{Part, PartKind, Pose};
use hauv::model::shapes::{DragOverrides, Fluid, sphere};

const FLUID: Fluid = Fluid { rho: 1025.0, gravity: 9.80665 };
const G: f64 = 9.80665;

/// `k` of `w^2 = g k tanh(k h)` by bisection (independent of the library's Newton solver).
fn wave_number_bisection(w: f64, h: f64) -> f64 {
    let (mut lo, mut hi) = (1e-9, 10.0 * w * w / G + 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if G * mid * (mid * h).tanh() < w * w { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

fn regular(height: f64, period: f64, depth: f64) -> Environment {
    let spec = SeaSpec {
        spectrum: Spectrum::Regular { height, period },
        direction: 0.0,
        spreading: 0.0,
        components: 1,
        seed: 3,
        water_depth: depth,
    };
    Environment::new(Current::still(), Some(WaveField::new(&spec).unwrap()), depth).unwrap()
}

fn sphere_at(a: f64, at: Vector3) -> Part {
    let mut s = sphere("s", PartKind::Payload, a, 600.0, 0.4, FLUID, DragOverrides::default());
    s.pose = Pose { position: at, rotation: Matrix3::identity() };
    s
}

#[test]
fn a_fixed_sphere_deep_below_a_regular_wave_feels_the_morison_force() {
    // Morison (1950) with Airy kinematics: F = rho V (1 + C_a) du/dt + 0.5 rho C_D A |u| u per
    // axis (the sphere's drag law is per axis), C_a = 0.5, C_D = 0.5; u from the closed form
    // a w cosh(k (h - d)) / sinh(k h) cos(theta), w_up = a w sinh(k (h - d)) / sinh(k h) sin(theta)
    let (height, period, h, d, radius) = (2.0, 8.0, 60.0, 12.0, 0.5);
    let env = regular(height, period, h);
    let model = compose(vec![sphere_at(radius, Vector3::zeros())], Coupling::Full).unwrap().model;
    let c = env.waves().unwrap().components()[0];
    let w = std::f64::consts::TAU / period;
    let k = wave_number_bisection(w, h);
    assert!((c.wave_number - k).abs() <= 1e-9 * k, "{} vs {k}", c.wave_number);
    let a = height / 2.0;
    let (ch, sh) = ((k * (h - d)).cosh() / (k * h).sinh(), (k * (h - d)).sinh() / (k * h).sinh());
    let vol = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let area = std::f64::consts::PI * radius * radius;
    let eta = Vector6::new(0.0, 0.0, d, 0.0, 0.0, 0.0);
    let mut worst = 0.0f64;
    for i in 0..40 {
        let t = 0.37 * i as f64;
        let theta = -w * t + c.phase;
        let (u, du) = (a * w * ch * theta.cos(), a * w * w * ch * theta.sin());
        // NED down = minus up
        let (wd, dwd) = (-a * w * sh * theta.sin(), a * w * w * sh * theta.cos());
        let morison = |v: f64, dv: f64| FLUID.rho * vol * 1.5 * dv + 0.5 * FLUID.rho * 0.5 * area * v.abs() * v;
        let want = -Vector6::new(morison(u, du), 0.0, morison(wd, dwd), 0.0, 0.0, 0.0);
        let got = model.passive_forces_in(&eta, &Vector6::zeros(), &env, t) - model.restoring(&eta);
        let scale = FLUID.rho * vol * 1.5 * a * w * w * ch;
        let e = (got - want).norm() / scale;
        worst = worst.max(e);
        assert!(e < 0.02, "t = {t}: {got} vs {want}");
    }
    // the fast kinematics agree with the closed form far better than the 2%
    assert!(worst < 1e-9, "worst relative error {worst:.2e}");
}

fn asymmetric_parts() -> Vec<Part> {
    parts::asymmetric_parts(FLUID, 3.0)
}

fn sea_with_shear(seed: u64) -> Environment {
    let spec = SeaSpec {
        spectrum: Spectrum::Jonswap { hs: 1.9, tp: 8.8, gamma: 3.3 },
        direction: 0.4,
        spreading: 4.0,
        components: 60,
        seed,
        water_depth: 50.0,
    };
    let profile = Profile::power_law(0.4, 1.2, 50.0, 7.0).unwrap();
    Environment::new(Current::new(vec![CurrentComponent::Profile(profile)]), Some(WaveField::new(&spec).unwrap()), 50.0)
        .unwrap()
}

#[test]
fn in_waves_and_shear_the_part_wrenches_sum_to_the_plant_deep_and_at_the_surface() {
    // the connection loads use each part's own wrench: with a flow that differs at every part the
    // sum must still be the plant's own equation of motion (the bug feared: a part sampling the
    // water at the wrong place, or the plant and the loads disagreeing about it)
    let env = sea_with_shear(5);
    let parts = asymmetric_parts();
    let body = compose(parts.clone(), Coupling::Full).unwrap();
    let nu = Vector6::new(0.6, -0.3, 0.25, 0.15, -0.2, 0.3);
    let nu_dot = Vector6::new(0.1, 0.05, -0.02, 0.01, 0.03, -0.04);
    for (depth, free_surface) in [(6.0, false), (0.3, true)] {
        let model = if free_surface {
            body.model
                .clone()
                .with_free_surface(hauv::model::composition::free_surface_of(&parts, Coupling::Full).unwrap())
        } else {
            body.model.clone()
        };
        let dyns: Vec<PartDynamics> = parts.iter().map(|p| PartDynamics::from_part(p, free_surface).unwrap()).collect();
        let eta = Vector6::new(0.5, 1.0, depth, 0.1, -0.05, 0.8);
        for t in [0.0, 2.5, 7.1] {
            let sum: Vector6 = dyns.iter().map(|p| p.wrench_in(&eta, &nu, &nu_dot, &env, t)).sum();
            let plant = model.mass_matrix_in(&eta, &env, t) * nu_dot + model.passive_forces_in(&eta, &nu, &env, t);
            assert!((sum - plant).norm() <= 1e-9 * plant.norm(), "depth {depth} t {t}: {sum} vs {plant}");
        }
        if free_surface {
            // at 0.3 m some part is out of the water at some of these instants: the surface case is exercised
            let emerged =
                [0.0, 2.5, 7.1].iter().any(|t| model.immersion_in(&eta, &env, *t).is_some_and(|im| !im.all_submerged));
            assert!(emerged, "the surface case never had a part out of the water");
        }
    }
}

#[test]
fn a_sphere_at_the_surface_floats_higher_in_the_crest_than_in_the_trough() {
    // a sphere centred on the still-water level is half submerged in calm water; under the crest
    // of a 1 m regular wave (elevation +0.5 m) more of it is under water, under the trough less
    let env = regular(1.0, 6.0, 100.0);
    let parts = vec![sphere_at(0.6, Vector3::zeros())];
    let model = compose(parts.clone(), Coupling::Full)
        .unwrap()
        .model
        .with_free_surface(hauv::model::composition::free_surface_of(&parts, Coupling::Full).unwrap());
    let eta = Vector6::zeros();
    let c = env.waves().unwrap().components()[0];
    let w = std::f64::consts::TAU / 6.0;
    // theta = -w t + eps = 0 (crest) and pi (trough)
    let crest = (c.phase / w).rem_euclid(6.0);
    let trough = crest + 3.0;
    let f = |t: f64| model.immersion_in(&eta, &env, t).unwrap().fractions[0];
    assert!((env.elevation_at(0.0, 0.0, crest) - 0.5).abs() < 1e-9);
    // spherical cap of height 0.6 + 0.5 of a 0.6 m sphere: h^2 (3 r - h) / (4 r^3)
    let cap = |h: f64, r: f64| h * h * (3.0 * r - h) / (4.0 * r.powi(3));
    assert!((f(crest) - cap(1.1, 0.6)).abs() < 1e-6, "crest {}", f(crest));
    assert!((f(trough) - cap(0.1, 0.6)).abs() < 1e-6, "trough {}", f(trough));
}

#[test]
fn the_same_seed_gives_the_same_sea_and_another_seed_another() {
    let a = sea_with_shear(5);
    let b = sea_with_shear(5);
    let c = sea_with_shear(6);
    let p = [Vector3::new(1.0, 2.0, 3.0), Vector3::new(-4.0, 0.5, 1.0)];
    let mut fa = [hauv::environment::FlowSample::default(); 2];
    let mut fb = fa;
    let mut fc = fa;
    let mut differ = false;
    for i in 0..50 {
        let t = 0.9 * i as f64;
        a.sample_many(&p, t, &mut fa);
        b.sample_many(&p, t, &mut fb);
        c.sample_many(&p, t, &mut fc);
        assert_eq!(fa, fb);
        differ |= fa != fc;
    }
    assert!(differ);
}

#[test]
fn a_tidal_profile_pitches_two_spheres_stacked_across_it() {
    // two spheres 1.5 m above and below O (at 2.5 m and 5.5 m) in the linear profile
    // u_N = 0.8 (1 - z / 10): each feels 0.5 rho C_D A u(z)^2 north, the upper one more, and the
    // pair a pitch moment sum(z_i F_i) about O; the still-water restoring force is subtracted
    let (r, depth) = (0.3, 4.0);
    let parts = vec![sphere_at(r, Vector3::new(0.0, 0.0, -1.5)), sphere_at(r, Vector3::new(0.0, 0.0, 1.5))];
    let model = compose(parts, Coupling::Full).unwrap().model;
    let profile = Profile::power_law(0.8, 0.0, 10.0, 1.0).unwrap();
    let env = Environment::new(Current::new(vec![CurrentComponent::Profile(profile)]), None, 10.0).unwrap();
    let eta = Vector6::new(0.0, 0.0, depth, 0.0, 0.0, 0.0);
    let got = model.passive_forces_in(&eta, &Vector6::zeros(), &env, 0.0) - model.restoring(&eta);
    let drag = |z: f64| {
        let u = 0.8 * (1.0 - z / 10.0);
        0.5 * FLUID.rho * 0.5 * std::f64::consts::PI * r * r * u * u
    };
    let (upper, lower) = (drag(depth - 1.5), drag(depth + 1.5));
    // fluid force north (body x): upper + lower; moment about body y: z F_x with z = -1.5, +1.5
    let want = -Vector6::new(upper + lower, 0.0, 0.0, 0.0, -1.5 * upper + 1.5 * lower, 0.0);
    assert!((got - want).norm() <= 1e-9 * want.norm(), "{got} vs {want}");
    // the shear is the moment: a uniform current of the speed at O gives none
    let uniform = Environment::constant(env.current_at(&Vector3::new(0.0, 0.0, depth), 0.0));
    let m = model.passive_forces_in(&eta, &Vector6::zeros(), &uniform, 0.0);
    assert!(m[4].abs() < 1e-9 && want[4].abs() > 10.0, "uniform {} vs sheared {}", m[4], want[4]);
}

#[test]
fn directions_in_the_scenario_file_are_degrees_toward_which_from_north() {
    // a constant current of 1 m/s toward 90 deg flows east; waves toward 90 deg travel east (their
    // elevation is the same along a north line and changes along an east line)
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-trajectory.toml");
    let text = std::fs::read_to_string(base).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let params = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/params/minerva.toml"));
    let file = dir.path().join("s.toml");
    let text = text.replace("../params/minerva.toml", &params.display().to_string().replace('\\', "/"));
    std::fs::write(
        &file,
        format!(
            "{text}\n[environment.current]\nkind = \"constant\"\nspeed = 1.0\ndirection_deg = 90.0\n[environment.waves]\nspectrum = \"regular\"\nhs = 1.0\ntp = 8.0\ndirection_deg = 90.0\n"
        ),
    )
    .unwrap();
    let s = hauv::scenario::load(&file).unwrap();
    let v = s.environment.current_at(&Vector3::new(0.0, 0.0, 3.0), 0.0);
    assert!((v - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12, "{v}");
    let w = s.environment.waves().unwrap();
    assert!((w.components()[0].direction - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let z = |x: f64, y: f64| s.environment.elevation_at(x, y, 1.0);
    assert!((z(0.0, 0.0) - z(30.0, 0.0)).abs() < 1e-9);
    assert!((z(0.0, 0.0) - z(0.0, 30.0)).abs() > 1e-3);
}

/// The paper scenario with `extra` appended, loaded from a scratch folder: its warnings.
fn warnings_of(extra: &str) -> Vec<String> {
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-trajectory.toml");
    let params = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/params/minerva.toml"));
    let text = std::fs::read_to_string(base)
        .unwrap()
        .replace("../params/minerva.toml", &params.display().to_string().replace('\\', "/"));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, format!("{text}\n{extra}")).unwrap();
    hauv::scenario::load(&file).unwrap().warnings.iter().map(|w| w.to_string()).collect()
}

#[test]
fn seas_that_break_are_warned_about_and_sea_state_4_is_not() {
    let waves = |hs: f64, tp: f64, depth: f64, spectrum: &str| {
        warnings_of(&format!(
            "[environment]\nwater_depth = {depth}\n[environment.waves]\nspectrum = \"{spectrum}\"\nhs = {hs}\ntp = {tp}\n"
        ))
        .join("\n")
    };
    assert!(waves(1.9, 8.8, 100.0, "jonswap").is_empty(), "sea state 4 warned: {}", waves(1.9, 8.8, 100.0, "jonswap"));
    // S_p = 2 pi 19 / (g 15^2) = 0.054 > 1/25 at Tp = 15 s (DNV-RP-C205)
    assert!(waves(19.0, 15.0, 1000.0, "jonswap").contains("exceeds DNV-RP-C205's limit"));
    // a regular wave of H / lambda = 0.077 does not break (Michell: 1/7); one of 0.16 does
    assert!(waves(4.8, 7.0, 1000.0, "regular").is_empty());
    assert!(waves(12.2, 7.0, 1000.0, "regular").contains("exceeds 1/7"));
    // depth-limited: 9 m waves in 10 m of water
    assert!(waves(9.0, 20.0, 10.0, "jonswap").contains("McCowan"));
}

#[test]
fn a_wide_gauss_markov_spread_is_blamed_on_sigma_not_on_an_unwritten_speed_max() {
    let w = warnings_of(
        "[environment.current]\nkind = \"gauss_markov\"\nspeed = 0.3\ndirection_deg = 0.0\nsigma = 1.0\nmu = 0.05\n",
    )
    .join("\n");
    assert!(w.contains("environment.current.sigma") && w.contains("give speed_max"), "{w}");
    assert!(!w.contains("cm/s"), "{w}");
}

#[test]
fn a_mission_that_reaches_the_seabed_is_warned_about_and_one_above_it_is_not() {
    // the paper mission dives from 3 m to 5 m and holds 5 m while it advances
    let seabed = |depth: f64| warnings_of(&format!("[environment]\nwater_depth = {depth}\n")).join("\n");
    for depth in [4.0, 5.0] {
        let w = seabed(depth);
        assert!(
            w.contains("environment.water_depth") && w.contains("goes down to 5 m") && w.contains("seabed"),
            "{depth} m: {w}"
        );
    }
    for depth in [5.01, 100.0] {
        assert!(!seabed(depth).contains("seabed"), "{depth} m: {}", seabed(depth));
    }
}
