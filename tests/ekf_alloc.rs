//! The EKF's steady-state work does not touch the heap: predictions, updates of every kind,
//! late fixes with their replays, the gate and both ways of forming `F`, counted with a global
//! allocator. Also: its prediction is the simulator's RK4 step, bit for bit.

use hauv::base::math::{Matrix3, Vector3, Vector6, Vector12};
use hauv::model::kinematics::rzyx;
use hauv::navigation::ekf::{
    Ekf, EkfSettings, Gate, Matrix12, Observation, ObserveOutcome, ProcessNoise, TransitionJacobian, rk4,
};

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

const DT: f64 = 0.01;
const DELAY: usize = 70;

fn model() -> hauv::model::BodyModel {
    hauv::scenario::builtin_default().unwrap().body.model().clone()
}

/// `steps` filter steps with 2 vehicles x (attitude + rate) every step, depth at 10 Hz, DVL at
/// 5 Hz and a USBL fix per second arriving 0.7 s late; truths kept in a fixed ring.
fn run(ekf: &mut Ekf, truth: &mut Vector12, ring: &mut [Vector12; 128], steps: usize, m: &hauv::model::BodyModel) {
    let points = [Vector3::new(1.5, 0.8, -0.2), Vector3::new(-1.3, -0.9, 0.1)];
    let mounts = [rzyx(0.02, -0.03, 0.5), Matrix3::identity()];
    let tau = Vector6::new(80.0, 0.0, -30.0, 0.0, 0.0, 10.0);
    let cur = Vector3::new(0.1, -0.05, 0.0);
    let s3 = Vector3::repeat(0.01);
    for _ in 0..steps {
        *truth = rk4(m, truth, &tau, &cur, DT);
        ekf.predict(&tau, &cur).unwrap();
        let k = ekf.step_index() as usize;
        ring[k % 128] = *truth;
        let t = ekf.time();
        for v in 0..2 {
            let a = Observation::attitude(t, mounts[v], Vector3::zeros(), s3).unwrap();
            let a = Observation::attitude(t, mounts[v], a.h(truth), s3).unwrap();
            assert_eq!(ekf.observe(&a), ObserveOutcome::AppliedNow);
            let r = Observation::angular_rate(t, mounts[v], Vector3::zeros(), s3).unwrap();
            let r = Observation::angular_rate(t, mounts[v], r.h(truth), s3).unwrap();
            assert_eq!(ekf.observe(&r), ObserveOutcome::AppliedNow);
            if k % 10 == 0 {
                let d = Observation::depth(t, points[v], 0.0, 0.02).unwrap();
                let d = Observation::depth(t, points[v], d.h(truth)[0], 0.02).unwrap();
                assert_eq!(ekf.observe(&d), ObserveOutcome::AppliedNow);
            }
            if k % 20 == 0 {
                let d = Observation::velocity(t, points[v], mounts[v], Vector3::zeros(), s3).unwrap();
                let d = Observation::velocity(t, points[v], mounts[v], d.h(truth), s3).unwrap();
                assert_eq!(ekf.observe(&d), ObserveOutcome::AppliedNow);
            }
        }
        if k % 100 == DELAY {
            let j = k - DELAY;
            let tv = j as f64 * DT;
            let s = Vector3::repeat(0.3);
            let f = Observation::position(tv, Vector3::new(0.3, 0.0, -0.5), Vector3::zeros(), s).unwrap();
            let f = Observation::position(tv, Vector3::new(0.3, 0.0, -0.5), f.h(&ring[j % 128]), s).unwrap();
            assert_eq!(ekf.observe(&f), ObserveOutcome::AppliedLate { steps_replayed: DELAY as u64 });
        }
    }
}

#[test]
fn ekf_steps_allocate_nothing() {
    let m = model();
    for (jacobian, gate) in [
        (TransitionJacobian::MidpointAnalytic, None),
        (TransitionJacobian::Rk4CentralDifference, Some(Gate::chi2_999())),
    ] {
        let mut truth = Vector12::zeros();
        truth[2] = 5.0;
        let p0 = Matrix12::identity() * 0.01;
        let settings = EkfSettings { jacobian, gate, ..EkfSettings::new(DT, 1.0) };
        let noise = ProcessNoise::new(1e-3, 1e-4).unwrap();
        let mut ekf = Ekf::with_settings(m.clone(), truth, p0, noise, settings).unwrap();
        let mut ring = [truth; 128];
        run(&mut ekf, &mut truth, &mut ring, 200, &m);
        let before = allocations();
        run(&mut ekf, &mut truth, &mut ring, 500, &m);
        let after = allocations();
        assert_eq!(after - before, 0, "{jacobian:?}: heap allocations in 500 EKF steps");
        assert_eq!(ekf.counters().applied_late, 7);
        assert!(ekf.nees(&truth).unwrap().is_finite());
    }
}

#[test]
fn ekf_prediction_is_the_simulators_rk4_step_bit_for_bit() {
    // the filter's step is the simulator's RK4 on the same model, with the same sines and cosines
    // (`kinematics::angle_sin_cos`): bit for bit the same state, step after step over 100 steps
    // (a different model, stage order or trigonometry would not be)
    let m = model();
    let mut x = Vector12::from_column_slice(&[1.0, 2.0, 8.0, 0.05, -0.04, 0.7, 0.4, 0.1, -0.05, 0.02, -0.03, 0.1]);
    let mut x_sim = x;
    let tau = Vector6::new(120.0, 10.0, -98.0, 1.0, 5.0, 20.0);
    let cur = Vector3::new(0.2, 0.1, 0.0);
    for k in 0..100 {
        let mut f = |_t: f64, y: &Vector12| m.state_derivative(y, &tau, &cur);
        let sim = hauv::sim::integrator::rk4_step(&mut f, 0.0, &x, DT);
        let ekf = rk4(&m, &x, &tau, &cur, DT);
        for i in 0..12 {
            assert_eq!(sim[i].to_bits(), ekf[i].to_bits(), "step {k}, component {i}: {} vs {}", sim[i], ekf[i]);
        }
        x_sim = hauv::sim::integrator::rk4_step(&mut f, 0.0, &x_sim, DT);
        x = ekf;
    }
    assert_eq!(x.map(f64::to_bits), x_sim.map(f64::to_bits), "after 100 steps");
    assert!(
        (x - Vector12::from_column_slice(&[1.0, 2.0, 8.0, 0.05, -0.04, 0.7, 0.4, 0.1, -0.05, 0.02, -0.03, 0.1]))
            .abs()
            .max()
            > 0.01
    );
}
