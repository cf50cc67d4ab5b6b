//! Build a fleet in code (no files): two box-shaped vehicles with six thrusters each, holding a
//! sphere between them on two cylindrical arms; compose the body, generate `T_a`, tune the PID by
//! pole placement on the composed mass, and fly the paper's mission with the engine, measuring
//! the requirements as it runs.
//!
//! ```sh
//! cargo run --release --example custom_fleet
//! ```

use hauv::analysis::Requirements;
use hauv::analysis::metrics::{Judging, MetricsSpec, RunMetrics, ThrusterSpec};
use hauv::app::axes::{Tracked, tracked_axes};
use hauv::base::math::{Matrix3, Vector3};
use hauv::control::{Controller, DerivativeSource, Feedforward, Gains, PidGains};
use hauv::fleet::{Connection, Fleet, Rating, Vehicle};
use hauv::guidance::mission::{Mission, Reading};
use hauv::model::composition::{Coupling, compose};
use hauv::model::part::{PartKind, Pose};
use hauv::model::shapes::{DragOverrides, Fluid, cuboid, cylinder, sphere};
use hauv::propulsion::{AllocationMethod, AllocationSettings, KtCurve, Propulsion, ThrustMap, ThrustModel, Thruster};
use hauv::sim::{Clock, ClosedLoopDriver, ClosedLoopSetup, Plant, Reference, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let env = Fluid { rho: 1025.0, gravity: 9.80665 };
    let drag = DragOverrides::default();
    let at = |x: f64| Pose { position: Vector3::new(x, 0.0, 0.0), rotation: Matrix3::identity() };

    // parts: vehicle A (fore), vehicle B (aft), two arms, the payload at O
    let mut parts = Vec::new();
    for (name, x) in [("A", 1.4), ("B", -1.4)] {
        // a 1.2 x 0.8 x 0.6 m box, 20 N buoyant
        let buoyancy = 1.2 * 0.8 * 0.6 * env.rho * env.gravity;
        let mut v = cuboid(name, PartKind::Vehicle, [1.2, 0.8, 0.6], (buoyancy - 20.0) / env.gravity, env, drag);
        v.pose = at(x);
        parts.push(v);
    }
    for (name, x) in [("armA", 0.55), ("armB", -0.55)] {
        // neutrally buoyant: mass = rho V
        let neutral = env.rho * std::f64::consts::PI * 0.05 * 0.05 * 0.5;
        let mut a = cylinder(name, PartKind::Manipulator, 0.05, 0.5, neutral, env, drag);
        a.pose = at(x);
        parts.push(a);
    }
    let mut payload = sphere("payload", PartKind::Payload, 0.3, 150.0, 0.4, env, drag);
    payload.pose = Pose::identity();
    parts.push(payload);
    let body = compose(parts.clone(), Coupling::Full)?;

    // thrusters: per vehicle two surge, two heave, one sway, one more heave offset in x
    let model = ThrustModel {
        diameter: 0.2,
        rho: env.rho,
        kt_forward: KtCurve::Polynomial(vec![-0.1, 0.3]),
        // J_a = V_a / (n D) > 0 when advancing along the thrust, for n < 0 too: K_T falls with J
        kt_reverse: KtCurve::Polynomial(vec![-0.1, 0.25]),
        loss_forward: 1.0,
        loss_reverse: 1.0,
        max_shaft_speed: 40.0,
        motor_time_constant: 0.1,
        wake_fraction: 0.0,
        max_voltage: None,
    };
    let layout: [(&str, [f64; 3], [f64; 3]); 6] = [
        ("surge_port", [0.0, -0.3, 0.0], [1.0, 0.0, 0.0]),
        ("surge_stbd", [0.0, 0.3, 0.0], [1.0, 0.0, 0.0]),
        ("heave_fore", [0.4, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ("heave_port", [-0.3, -0.3, 0.0], [0.0, 0.0, 1.0]),
        ("heave_stbd", [-0.3, 0.3, 0.0], [0.0, 0.0, 1.0]),
        ("sway", [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    let mut thrusters = Vec::new();
    let mut vehicles = Vec::new();
    for (k, name) in ["A", "B"].iter().enumerate() {
        let pose = parts[k].pose;
        let start = thrusters.len();
        for (label, p, d) in layout {
            let t = Thruster::new(
                &format!("{name}.{label}"),
                pose.transform_point(&Vector3::from(p)),
                pose.transform_vector(&Vector3::from(d)),
                model.clone(),
            )?;
            thrusters.push(t.with_label(label));
        }
        vehicles.push(Vehicle { name: name.to_string(), pose, part: k, thrusters: start..thrusters.len() });
    }
    let connections = vec![
        Connection {
            name: "armA".into(),
            arm_part: 2,
            vehicle: 0,
            root: Vector3::new(0.3, 0.0, 0.0),  // sphere surface
            joint: Vector3::new(0.8, 0.0, 0.0), // vehicle A's aft face
            rating: Rating { force: Some(1000.0), moment: Some(400.0) },
        },
        Connection {
            name: "armB".into(),
            arm_part: 3,
            vehicle: 1,
            root: Vector3::new(-0.3, 0.0, 0.0),
            joint: Vector3::new(-0.8, 0.0, 0.0),
            rating: Rating { force: Some(1000.0), moment: Some(400.0) },
        },
    ];
    let fleet = Fleet::new(vehicles, connections, Propulsion::new(thrusters)?, parts.len())?;
    let prop = &fleet.propulsion;
    println!(
        "composed: mass {:.1} kg, W - B {:+.1} N, T_a rank {}",
        body.model.mass,
        body.model.weight - body.model.buoyancy,
        prop.rank()
    );

    // gains: pole placement on each axis's total mass, w = 1.5 rad/s, damping 0.9
    let m = body.model.mass_matrix().diagonal();
    let w = 1.5;
    let pid = |mass: f64| PidGains {
        kp: mass * w * w,
        ki: mass * w * w * w / 8.0,
        kd: 1.8 * mass * w,
        integral_limit: 300.0,
        derivative_filter: 0.0,
    };
    let gains = Gains { x: pid(m[0]), y: pid(m[1]), z: pid(m[2]), psi: pid(m[5]), roll: None, pitch: None };
    let controller = Controller::new(
        &gains,
        Feedforward { restoring: true, model: true },
        DerivativeSource::Trajectory,
        body.model.clone(),
    );

    // the paper's mission (dive 2 m, advance 4 m, surface; 10 s each) at dt = 0.01 s
    let mission = Mission::paper(Reading::RestAtCorners);
    let dt = 0.01;
    let clock = Clock { dt, steps: (mission.end_time() / dt).round() as usize };
    // the motion segments of each axis from the mission, bands of 5% of travel, default holds
    let axes = tracked_axes(Tracked::Mission(&mission, dt, mission.end_time()), 0.05, None, None);
    let spec = MetricsSpec {
        tolerance: 0.05,
        judging: Judging::EverySample,
        thrusters: ThrusterSpec::of(prop),
        connections: fleet.connections.clone(),
        attitude_limit_deg: 10.0,
        parts: Vec::new(), // no free surface in this example
        dt,
        axes,
    };
    let band = std::array::from_fn(|i| spec.axes[i].tolerance(spec.tolerance));
    let water = hauv::environment::Environment::still();
    let mut driver = ClosedLoopDriver::new(ClosedLoopSetup {
        propulsion: prop,
        allocator: prop.allocator(&AllocationSettings::with_method(AllocationMethod::Constrained))?,
        controller,
        reference: Reference::Trajectory(&mission),
        water: &water,
        controller_current: hauv::sim::closed_loop::ControllerCurrent::Fixed(Vector3::zeros()),
        dt,
        steps: clock.steps,
        ctrl_every: 1,
        band,
        thrust_map: ThrustMap::Bollard,
        plant_failures: Vec::new(),
    });
    // deeply submerged: the mission runs at depth 0-2 m below a datum, no free surface modelled here
    let plant = Plant {
        model: body.model.clone(),
        parts,
        parts_at_o: body.parts_at_o.clone(),
        environment: water.clone(),
        free_surface: false,
    };
    let mut metrics = RunMetrics::new(spec);
    let x = simulate(&plant, Some(&fleet), clock, &hauv::base::math::Vector12::zeros(), &mut driver, &mut metrics)?;
    let r = Requirements::judge(&metrics.finish()?, metrics.spec());
    println!("final position x {:.3} m, z {:.3} m", x[0], x[2]);
    for (name, pass) in r.verdicts() {
        println!("  {} {name}", if pass { "PASS" } else { "FAIL" });
    }
    for a in &r.tracking_within_tolerance.axes {
        println!("    {}: max |e| {:.4} of band {:.4}", a.axis, a.judged_max_error, a.tolerance);
    }
    for c in &r.connection_intact.connections {
        println!(
            "    {}: root |F| {:.1} N, |M| {:.1} N m; joint |F| {:.1} N, |M| {:.1} N m; utilisation {:.0}%",
            c.name,
            c.peak_force,
            c.peak_moment,
            c.joint_peak_force,
            c.joint_peak_moment,
            c.utilisation.unwrap_or(0.0) * 100.0
        );
    }
    Ok(())
}
