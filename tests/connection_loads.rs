//! Each vehicle's state from the combined state, and the loads in the connections.

#[path = "common/parts.rs"]
mod parts;

use hauv::base::math::{Vector3, Vector6, Vector12};
use hauv::environment::Environment;
use hauv::model::composition::{Coupling, compose};
use hauv::model::connection::{PartDynamics, connection_load, wrench_about};
use hauv::model::kinematics::rzyx;
use hauv::model::member_state::member_state;
use hauv::scenario::assembly::parse_assembly;
use hauv::sim::step::{DivergenceBounds, step_body};

fn assembly() -> hauv::scenario::assembly::Assembly {
    let p = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/params/minerva.toml"));
    parse_assembly(p, &std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn part_wrenches_sum_to_the_combined_equation_of_motion() {
    let asm = assembly();
    let body = compose(asm.parts.clone(), Coupling::Full).unwrap();
    let parts: Vec<PartDynamics> = asm.parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let eta = Vector6::new(1.0, -0.5, 2.0, 0.04, -0.03, 0.7);
    let nu = Vector6::new(0.4, -0.1, 0.2, 0.02, -0.03, 0.08);
    let nu_dot = Vector6::new(0.05, 0.01, -0.02, 0.003, 0.004, -0.01);
    for current in [Vector3::zeros(), Vector3::new(0.3, -0.1, 0.05)] {
        let sum: Vector6 = parts.iter().map(|p| p.wrench(&eta, &nu, &nu_dot, &current)).sum();
        let m = &body.model;
        // the combined equation of motion without thrust: M nu_dot + C nu + D nu + g (with current)
        let combined = m.mass_matrix() * nu_dot + m.passive_forces(&eta, &nu, &current);
        let scale = combined.abs().max();
        assert!((sum - combined).abs().max() <= 1e-9 * scale, "current {current:?}: sum {sum} vs {combined}");
    }
}

#[test]
fn diagonal_reduction_leaves_a_residual_equal_to_the_dropped_couplings() {
    let asm = assembly();
    let full = compose(asm.parts.clone(), Coupling::Full).unwrap();
    let diag = compose(asm.parts.clone(), Coupling::Diagonal).unwrap();
    let parts: Vec<PartDynamics> = asm.parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let eta = Vector6::zeros();
    let nu = Vector6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.0);
    let nu_dot = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
    let sum: Vector6 = parts.iter().map(|p| p.wrench(&eta, &nu, &nu_dot, &Vector3::zeros())).sum();
    let d = diag.model.mass_matrix() * nu_dot + diag.model.passive_forces(&eta, &nu, &Vector3::zeros());
    // surge acceleration excites pitch through M_A(u,q) = -87.9 kg m (vehicles' hydro origin 0.15 m up),
    // and so does surge drag: each vehicle's quadratic drag Q u|u| acts at its hydro origin, lever z
    let drag_pitch: f64 = asm
        .parts
        .iter()
        .map(|p| p.pose.transform_point(&p.hydro_origin).z * p.hydro.quadratic_damping[(0, 0)] * 0.5 * 0.5)
        .sum();
    let expected_pitch =
        full.model.hydro.added_mass[(4, 0)] * 0.1 + full.model.hydro.linear_damping[(4, 0)] * 0.5 + drag_pitch;
    assert!(((sum - d)[4] - expected_pitch).abs() < 1e-6, "{} vs {expected_pitch}", (sum - d)[4]);
    assert!(drag_pitch.abs() > 10.0, "the vehicles' surge drag 0.15 m above O pitches the body: {drag_pitch}");
}

#[test]
fn connection_load_at_rest_carries_the_net_weight_of_vehicle_and_arm() {
    let asm = assembly();
    let parts: Vec<PartDynamics> = asm.parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let w: Vec<Vector6> = parts
        .iter()
        .map(|p| p.wrench(&Vector6::zeros(), &Vector6::zeros(), &Vector6::zeros(), &Vector3::zeros()))
        .collect();
    for c in &asm.connections {
        let vehicle_part = asm.vehicles[c.vehicle].part_index;
        let load = connection_load(&w, vehicle_part, c.arm_part, &Vector6::zeros(), &c.root);
        // Vehicle is 20 N light, arm neutral: the payload side must pull it down with 20 N
        // (g_z = -(W - B) = +20 N on the left-hand side: the required force is +20 N, down).
        let v = &asm.parts[vehicle_part];
        assert!((load[2] - (v.buoyancy - v.weight)).abs() < 1e-9, "{}", load[2]);
        // root at +-0.30 m (sphere surface); vehicle CB 1.52 m out: moment about y
        let x_root = c.root.x;
        assert!((x_root.abs() - 0.30).abs() < 1e-12);
        let expected = wrench_about(&w[vehicle_part], &c.root)[4] + wrench_about(&w[c.arm_part], &c.root)[4];
        assert!((load[4] - expected).abs() < 1e-9);
        assert!(load[4].abs() > 20.0, "lever arm of the vehicle's buoyancy excess gives a pitch moment");
    }
}

#[test]
fn vehicle_state_follows_the_combined_state_including_the_turned_vehicle() {
    let asm = assembly();
    let body = compose(asm.parts.clone(), Coupling::Full).unwrap();
    let tau = Vector6::new(200.0, 50.0, -60.0, 5.0, 20.0, 80.0);
    let dt = 0.01;
    let mut x = Vector12::zeros();
    let mut traj = Vec::new();
    for k in 0..400 {
        traj.push(x);
        x = step_body(&body.model, &x, &tau, &Environment::still(), k as f64 * dt, dt, &DivergenceBounds::default())
            .unwrap();
    }
    for v in &asm.vehicles {
        for k in [100usize, 250, 390] {
            let state = |i: usize| {
                let s = traj[i];
                let eta = s.fixed_rows::<6>(0).into_owned();
                let nu = s.fixed_rows::<6>(6).into_owned();
                let nu_dot = body.model.nu_dot(&eta, &nu, &tau, &Vector3::zeros());
                member_state(&v.pose, &eta, &nu, &nu_dot)
            };
            let (a, b, c) = (state(k - 1), state(k), state(k + 1));
            // NED velocity of the vehicle by central differences vs R_vehicle * [u v w]
            let ned_vel = (c.eta.fixed_rows::<3>(0) - a.eta.fixed_rows::<3>(0)) / (2.0 * dt);
            let rv = rzyx(b.eta[3], b.eta[4], b.eta[5]);
            let from_state = rv * Vector3::new(b.nu[0], b.nu[1], b.nu[2]);
            assert!(
                (ned_vel - from_state).norm() < 1e-4 * from_state.norm().max(1e-3),
                "{}: {ned_vel} vs {from_state}",
                v.name
            );
            // body-axis acceleration: d/dt of the NED velocity, rotated into vehicle axes
            let va = rzyx(a.eta[3], a.eta[4], a.eta[5]) * Vector3::new(a.nu[0], a.nu[1], a.nu[2]);
            let vc = rzyx(c.eta[3], c.eta[4], c.eta[5]) * Vector3::new(c.nu[0], c.nu[1], c.nu[2]);
            let acc = rv.transpose() * (vc - va) / (2.0 * dt);
            let from = Vector3::new(b.acceleration[0], b.acceleration[1], b.acceleration[2]);
            assert!((acc - from).norm() < 1e-3 * from.norm().max(1e-2), "{}: {acc} vs {from}", v.name);
        }
    }
    // The turned vehicle V1 heads opposite to the combined body.
    let s = traj[0];
    let v1 =
        member_state(&asm.vehicles[0].pose, &s.fixed_rows::<6>(0).into_owned(), &Vector6::zeros(), &Vector6::zeros());
    assert!((v1.eta[5].abs() - std::f64::consts::PI).abs() < 1e-12 && (v1.eta[0] - 1.52).abs() < 1e-12);
}

#[test]
fn in_a_steady_heave_the_root_moment_is_the_lever_times_each_force() {
    // pure heave w = 0.5 m/s, level, no rotation, no acceleration, no thrust: every vertical force
    // on the vehicle acts on the vehicle's vertical line (CG, CB and hydro origin share its x), the
    // arm's at the arm's centre; so about the root the moment is sum(lever_i x F_i) with those
    // levers, not the (much larger) moment of a drag put at O
    let asm = assembly();
    let w = 0.5;
    let nu = Vector6::new(0.0, 0.0, w, 0.0, 0.0, 0.0);
    let eta = Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0);
    let parts: Vec<PartDynamics> = asm.parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let wrench: Vec<Vector6> =
        parts.iter().map(|p| p.wrench(&eta, &nu, &Vector6::zeros(), &Vector3::zeros())).collect();
    for c in &asm.connections {
        let (veh, arm) = (&asm.parts[asm.vehicles[c.vehicle].part_index], &asm.parts[c.arm_part]);
        // the vertical force the structure must give each part (z down) from its own coefficients:
        // its drag D_L w + Q_zz w|w| (at its hydro origin; for the arm its strip drag) plus its
        // buoyancy excess B - W (Fossen's g_z = -(W - B)), both resisting the downward motion
        let fz = |p: &hauv::model::part::Part| {
            p.hydro.linear_damping[(2, 2)] * w
                + p.hydro.quadratic_damping[(2, 2)] * w * w.abs()
                + (p.buoyancy - p.weight)
        };
        let (fv, fa) = (fz(veh), fz(arm));
        let (xv, xa) = (veh.pose.position.x, arm.pose.position.x);
        let load = connection_load(&wrench, asm.vehicles[c.vehicle].part_index, c.arm_part, &Vector6::zeros(), &c.root);
        assert!((load[2] - (fv + fa)).abs() < 1e-9 * (fv + fa).abs(), "{}: shear {} vs {}", c.name, load[2], fv + fa);
        // M_y about the root of a vertical force F at x: -(x - x_root) F
        let expect_my = -(xv - c.root.x) * fv - (xa - c.root.x) * fa;
        assert!((load[4] - expect_my).abs() < 1e-6 * expect_my.abs(), "{}: M_y {} vs {expect_my}", c.name, load[4]);
        // the lever of the vehicle's forces is 1.22 m: the moment stays within that lever's reach
        assert!(load[4].abs() <= 1.23 * load[2].abs(), "{}: {} N m for {} N", c.name, load[4], load[2]);
    }
}

#[test]
fn an_asymmetric_fleet_s_part_wrenches_sum_to_the_plant() {
    // three unlike parts at unlike places and turns: the sum of the per-part wrenches (what the
    // connection loads use) equals the plant's own equation of motion, drag included
    let parts = parts::asymmetric_parts(hauv::model::shapes::Fluid { rho: 1025.0, gravity: 9.81 }, 0.0);
    let body = compose(parts.clone(), Coupling::Full).unwrap();
    let dyns: Vec<PartDynamics> = parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let eta = Vector6::new(0.5, 1.0, 4.0, 0.1, -0.05, 0.8);
    let nu = Vector6::new(0.6, -0.3, 0.25, 0.15, -0.2, 0.3);
    let nu_dot = Vector6::new(0.1, 0.05, -0.02, 0.01, 0.03, -0.04);
    for current in [Vector3::zeros(), Vector3::new(0.2, -0.3, 0.05)] {
        let sum: Vector6 = dyns.iter().map(|p| p.wrench(&eta, &nu, &nu_dot, &current)).sum();
        let m = &body.model;
        let plant = m.mass_matrix() * nu_dot + m.passive_forces(&eta, &nu, &current);
        assert!((sum - plant).norm() <= 1e-9 * plant.norm(), "current {current:?}: {sum} vs {plant}");
    }
}

#[test]
fn the_joint_load_is_the_vehicle_alone_about_the_joint_and_utilisation_combines_force_and_moment() {
    // steady heave as above: the joint carries only the vehicle's own vertical force, at the
    // lever from the vehicle's line to the joint (the arm end nearer the vehicle)
    let asm = assembly();
    let w = 0.5;
    let nu = Vector6::new(0.0, 0.0, w, 0.0, 0.0, 0.0);
    let eta = Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0);
    let parts: Vec<PartDynamics> = asm.parts.iter().map(|p| PartDynamics::from_part(p, false).unwrap()).collect();
    let wrench: Vec<Vector6> =
        parts.iter().map(|p| p.wrench(&eta, &nu, &Vector6::zeros(), &Vector3::zeros())).collect();
    for c in &asm.connections {
        let vp = asm.vehicles[c.vehicle].part_index;
        let veh = &asm.parts[vp];
        let fv = veh.hydro.linear_damping[(2, 2)] * w
            + veh.hydro.quadratic_damping[(2, 2)] * w * w
            + (veh.buoyancy - veh.weight);
        let j = hauv::model::connection::joint_load(&wrench, vp, &Vector6::zeros(), &c.joint);
        assert!((j[2] - fv).abs() < 1e-9 * fv.abs(), "{}: {} vs {fv}", c.name, j[2]);
        let expect = -(veh.pose.position.x - c.joint.x) * fv;
        assert!((j[4] - expect).abs() < 1e-6 * expect.abs(), "{}: {} vs {expect}", c.name, j[4]);
        // the joint is 0.72 m from the vehicle's line (the arm ends 0.80 m from O)
        assert!(((veh.pose.position.x - c.joint.x).abs() - 0.72).abs() < 1e-9);
    }
    // the interaction rule: 522.5 N and 432.1 N m against 1500 N and 600 N m is 106.85% (over)
    let r = hauv::fleet::Rating { force: Some(1500.0), moment: Some(600.0) };
    let u = hauv::analysis::metrics::interaction(522.5, 432.1, r).unwrap();
    assert!((u - 1.06850).abs() < 1e-4, "{u}");
}

#[test]
fn shared_attitude_terms_give_every_part_wrench_and_member_state_bit_for_bit() {
    // the detail of a step computes the pose's sines, cosines and rotation once for all parts
    // (Attitude); it must be exactly each part's own evaluation, in still water and in a current,
    // deep and with a hull at the surface (where the part takes its own free-surface path)
    use hauv::model::kinematics::Attitude;
    use hauv::model::member_state::member_state_at;
    let asm = assembly();
    for free_surface in [false, true] {
        let parts: Vec<PartDynamics> =
            asm.parts.iter().map(|p| PartDynamics::from_part(p, free_surface).unwrap()).collect();
        for (k, depth) in [30.0, 0.4, 0.05].into_iter().enumerate() {
            let eta = Vector6::new(1.0, -2.0, depth, 0.07 * (k as f64 + 1.0), -0.05, 2.3);
            let nu = Vector6::new(0.6, -0.2, 0.1, 0.03, -0.02, 0.05);
            let nu_dot = Vector6::new(0.05, 0.01, -0.02, 0.003, 0.001, -0.002);
            let att = Attitude::of(&eta);
            for current in [Vector3::zeros(), Vector3::new(0.2, -0.1, 0.0)] {
                for (i, p) in parts.iter().enumerate() {
                    let own = p.wrench(&eta, &nu, &nu_dot, &current);
                    let shared = p.wrench_at(&eta, &nu, &nu_dot, &current, &att);
                    assert_eq!(own, shared, "part {i}, depth {depth} m, current {current:?}");
                    let nd_own = p.model.nu_dot(&eta, &nu, &Vector6::zeros(), &current);
                    let nd_shared = p.model.nu_dot_at(&eta, &nu, &Vector6::zeros(), &current, &att);
                    assert_eq!(nd_own, nd_shared, "part {i}: nu_dot, depth {depth} m");
                }
            }
            if free_surface && depth < 0.1 {
                // the near-surface pose does take the parts' own free-surface path
                assert!(parts.iter().any(|p| p.model.mass_matrix_at(&eta) != *p.model.mass_matrix()));
            }
            for p in &asm.parts {
                let a = member_state(&p.pose, &eta, &nu, &nu_dot);
                let b = member_state_at(&p.pose, &eta, &att.rotation, &nu, &nu_dot);
                assert_eq!((a.eta, a.nu, a.acceleration), (b.eta, b.nu, b.acceleration));
            }
        }
    }
}

/// Records, every `every`-th step, the state, the applied force and the engine's connection and
/// joint loads.
struct LoadProbe {
    every: usize,
    need: hauv::record::DetailNeed,
    samples: Vec<LoadSample>,
}

/// One step as the engine recorded it.
struct LoadSample {
    t: f64,
    x: Vector12,
    tau: Vector6,
    thrust: Vec<f64>,
    loads: Vec<Vector6>,
    joints: Vec<Vector6>,
    /// How many vehicle records the detail held.
    vehicle_records: usize,
}

impl hauv::record::Recorder for LoadProbe {
    fn detail_need(&self) -> hauv::record::DetailNeed {
        self.need
    }
    fn record(&mut self, r: &hauv::record::StepRecord<'_>) -> Result<(), hauv::base::error::Error> {
        if r.step % self.every == 0 {
            let d = r.detail.expect("the probe asked for the detail");
            self.samples.push(LoadSample {
                t: r.t,
                x: *r.state,
                tau: *r.tau,
                thrust: r.thrust.to_vec(),
                loads: d.connection_loads.to_vec(),
                joints: d.joint_loads.to_vec(),
                vehicle_records: d.vehicles.len(),
            });
        }
        Ok(())
    }
}

/// The engine's connection loads reuse each part's drag from the plant's first RK4 stage (and
/// share one attitude and relative velocity) when that is exact. Recomputed here part by part
/// with the public per-part dynamics, which evaluate every part's own drag, the loads must agree
/// bit for bit: at the mission datum (every part deep, the shared path) and flown literally at
/// the surface (parts partly out of the water, each part's own path), in a steady current.
#[test]
fn connection_loads_from_the_shared_first_stage_equal_each_parts_own_evaluation() {
    use hauv::app::run::{clock, closed_loop_driver, plant};
    use hauv::model::connection::joint_load;
    use hauv::model::kinematics::Attitude;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in ["paper-trajectory.toml", "paper-trajectory-literal-surface.toml"] {
        let mut s = hauv::scenario::load(&root.join("scenarios").join(file)).unwrap();
        s.environment = Environment::constant(Vector3::new(0.12, -0.05, 0.0));
        let p = plant(&s, None).unwrap();
        let fleet = s.fleet().unwrap();
        let cfg = s.closed_loop().unwrap();
        let mut d = closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true).unwrap();
        let mut probe = LoadProbe { every: 97, need: hauv::record::DetailNeed::Full, samples: Vec::new() };
        hauv::sim::simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut probe).unwrap();
        assert!(probe.samples.len() > 20, "{file}: {} samples", probe.samples.len());
        let parts: Vec<PartDynamics> =
            p.parts.iter().map(|q| PartDynamics::from_part(q, p.free_surface).unwrap()).collect();
        let vc = Vector3::new(0.12, -0.05, 0.0);
        let m = fleet.propulsion.matrix();
        for LoadSample { t, x, tau, thrust, loads, joints, .. } in &probe.samples {
            let eta = x.fixed_rows::<6>(0).into_owned();
            let nu = x.fixed_rows::<6>(6).into_owned();
            let nu_dot = p.model.state_derivative_in(x, tau, &p.environment, *t).fixed_rows::<6>(6).into_owned();
            let att = Attitude::of(&eta);
            let wrenches: Vec<Vector6> = parts.iter().map(|q| q.wrench_at(&eta, &nu, &nu_dot, &vc, &att)).collect();
            for (i, c) in fleet.connections.iter().enumerate() {
                let v = &fleet.vehicles[c.vehicle];
                let mut wt = Vector6::zeros();
                for j in v.thrusters.clone() {
                    for r in 0..6 {
                        wt[r] += m[(r, j)] * thrust[j];
                    }
                }
                let load = connection_load(&wrenches, v.part, c.arm_part, &wt, &c.root);
                let joint = joint_load(&wrenches, v.part, &wt, &c.joint);
                assert_eq!(load.map(f64::to_bits), loads[i].map(f64::to_bits), "{file} t {t}: {} root", c.name);
                assert_eq!(joint.map(f64::to_bits), joints[i].map(f64::to_bits), "{file} t {t}: {} joint", c.name);
            }
        }
    }
}

/// A recorder that asks for the connection loads only gets them bit for bit as one that asks
/// for every vehicle's record too (the engine then skips the records, not the loads), on an
/// asymmetric current where a load that depended on a skipped record would move.
#[test]
fn connection_loads_alone_equal_the_loads_of_the_full_detail() {
    use hauv::app::run::{clock, closed_loop_driver, plant};
    use hauv::record::DetailNeed;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s = hauv::scenario::load(&root.join("scenarios").join("paper-trajectory.toml")).unwrap();
    s.environment = Environment::constant(Vector3::new(0.12, -0.05, 0.0));
    let p = plant(&s, None).unwrap();
    let fleet = s.fleet().unwrap();
    let probe = |need| {
        let mut d = closed_loop_driver(&s, s.closed_loop().unwrap(), fleet, &p, [0.0; 4], true).unwrap();
        let mut probe = LoadProbe { every: 53, need, samples: Vec::new() };
        hauv::sim::simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut probe).unwrap();
        probe.samples
    };
    let (full, loads_only) = (probe(DetailNeed::Full), probe(DetailNeed::ConnectionLoads));
    assert!(full.len() > 20 && full.len() == loads_only.len());
    let bits = |w: &[Vector6]| w.iter().flat_map(|v| v.iter().map(|c| c.to_bits())).collect::<Vec<u64>>();
    for (a, b) in full.iter().zip(&loads_only) {
        assert_eq!(a.vehicle_records, fleet.vehicles.len(), "t = {}", a.t);
        assert_eq!(b.vehicle_records, 0, "t = {}: records computed although only the loads were asked for", b.t);
        assert_eq!(a.x.map(f64::to_bits), b.x.map(f64::to_bits), "t = {}", a.t);
        assert_eq!(bits(&a.loads), bits(&b.loads), "t = {}", a.t);
        assert_eq!(bits(&a.joints), bits(&b.joints), "t = {}", a.t);
        assert!(a.loads.iter().any(|w| w.norm() > 1.0), "t = {}: no load to compare", a.t);
    }
}

#[test]
fn the_composition_s_hydrodynamics_at_o_give_the_free_surface_and_part_dynamics_bit_for_bit() {
    // the plant carries each part's hydrodynamics to O once (compose) and hands them to the free
    // surface and the connection loads' part dynamics: each must be what its own carrying gives
    use hauv::model::composition::{free_surface_at, free_surface_of, part_hydrodynamics_at_o};
    let asm = assembly();
    let eta = Vector6::new(1.0, -2.0, 0.3, 0.07, -0.05, 2.3);
    let nu = Vector6::new(0.6, -0.2, 0.1, 0.03, -0.02, 0.05);
    let nu_dot = Vector6::new(0.05, 0.01, -0.02, 0.003, 0.001, -0.002);
    let current = Vector3::new(0.2, -0.1, 0.0);
    for coupling in [Coupling::Full, Coupling::Diagonal] {
        let body = compose(asm.parts.clone(), coupling).unwrap();
        assert_eq!(body.parts_at_o.len(), asm.parts.len());
        for (p, h) in asm.parts.iter().zip(&body.parts_at_o) {
            assert_eq!(format!("{h:?}"), format!("{:?}", part_hydrodynamics_at_o(p)), "part {}", p.name);
            for free_surface in [false, true] {
                let own = PartDynamics::from_part(p, free_surface).unwrap();
                let given = PartDynamics::from_part_at(p, h, free_surface).unwrap();
                assert_eq!(format!("{:?}", own.model), format!("{:?}", given.model), "part {}", p.name);
                assert_eq!(own.wrench(&eta, &nu, &nu_dot, &current), given.wrench(&eta, &nu, &nu_dot, &current));
            }
        }
        let own = free_surface_of(&asm.parts, coupling).unwrap();
        let given = free_surface_at(&asm.parts, &body.parts_at_o, coupling).unwrap();
        assert_eq!(format!("{own:?}"), format!("{given:?}"), "{coupling:?}");
        // hydrodynamics for other parts than these are refused, not paired up
        let e = free_surface_at(&asm.parts, &body.parts_at_o[1..], coupling).unwrap_err();
        assert!(e.contains("hydrodynamics at O"), "{e}");
    }
}
