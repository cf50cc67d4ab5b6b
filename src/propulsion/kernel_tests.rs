//! The thruster kernels ([`ThrustKernel`]) and the thrust state's steps against the
//! one-thruster model, bit for bit (NaN: both NaN), on every target; on x86_64 they run the SIMD
//! pairs of `motor_pairs`, elsewhere the kernels one by one.
use crate::base::math::{Vector3, Vector6};
use crate::propulsion::thrust_model::ThrustKernel;
use crate::propulsion::{KtCurve, Propulsion, ThrustModel, Thruster};

/// Equal bits, or both NaN (the tests of the propulsion layer's kernels share it).
pub(super) fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// A deterministic generator of values in `[-1, 1)`.
pub(super) struct Lcg(pub(super) u64);
impl Lcg {
    pub(super) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Thruster `i`'s model: every constant differs from its neighbours' (so a lane that read its
/// pair partner's diameter, density, limit or losses fails).
fn model(i: usize, kt_forward: KtCurve, kt_reverse: KtCurve, wake: f64) -> ThrustModel {
    ThrustModel {
        diameter: 0.22 + 0.01 * (i % 4) as f64,
        rho: if i % 2 == 0 { 1025.0 } else { 1000.0 },
        kt_forward,
        kt_reverse,
        loss_forward: 0.72 + 0.03 * (i % 3) as f64,
        loss_reverse: 0.53 + 0.02 * (i % 5) as f64,
        max_shaft_speed: 35.0 - 2.0 * (i % 3) as f64,
        motor_time_constant: 0.2 + 0.05 * (i % 2) as f64,
        wake_fraction: wake,
        max_voltage: None,
    }
}

fn cubic() -> (KtCurve, KtCurve) {
    (KtCurve::Polynomial(vec![0.5, -0.66, -0.25, 0.24]), KtCurve::Polynomial(vec![-0.025, -0.28, -0.17, 0.15]))
}

/// Thruster `i`'s cubic curves: every coefficient but one differs from its neighbours' (so a
/// lane that read its pair partner's `K_T` fails).
fn varied_cubic(i: usize) -> (KtCurve, KtCurve) {
    let d = 0.01 * i as f64;
    (
        KtCurve::Polynomial(vec![0.5 + d, -0.66, -0.25 - d, 0.24 + d]),
        KtCurve::Polynomial(vec![-0.025 - d, -0.28 + d, -0.17, 0.15 + d]),
    )
}

/// `count` thrusters at assorted places and directions; `curves(i)` gives thruster i's curves.
fn propulsion(count: usize, curves: impl Fn(usize) -> (KtCurve, KtCurve)) -> Propulsion {
    let mut g = Lcg(7);
    let thrusters = (0..count)
        .map(|i| {
            let (f, r) = curves(i);
            let l = Vector3::new(g.next(), g.next(), g.next());
            let d = Vector3::new(g.next(), g.next(), 0.5 + g.next().abs());
            Thruster::new(&format!("V.t{i}"), l, d, model(i, f, r, 0.1 * (i % 3) as f64)).unwrap()
        })
        .collect();
    Propulsion::new(thrusters).unwrap()
}

/// Commands that probe every branch: zeros of both signs, the limits, beyond, NaN, inf.
fn command(g: &mut Lcg, k: usize, i: usize) -> f64 {
    match (k + 3 * i) % 23 {
        0 => 0.0,
        1 => -0.0,
        2 => 35.0,
        3 => -35.0,
        4 => 1e3,
        5 => -1e3,
        6 => f64::NAN,
        7 => f64::INFINITY,
        8 => 1e-310,
        _ => 40.0 * g.next(),
    }
}

/// The one-thruster step as the scalar code runs it.
fn reference(
    p: &Propulsion,
    n: &mut [f64],
    failed: &[bool],
    n_cmd: &[f64],
    nu: &Vector6,
    vc: &Vector3,
    dt: f64,
) -> Vec<f64> {
    p.thrusters()
        .iter()
        .enumerate()
        .map(|(i, th)| {
            let va = th.advance_speed(nu, vc);
            let nmax = th.model.max_shaft_speed;
            let cmd = if failed[i] { 0.0 } else { n_cmd[i].clamp(-nmax, nmax) };
            n[i] += th.model.lag_factor(dt) * (cmd - n[i]);
            th.model.thrust(n[i], va)
        })
        .collect()
}

fn check_steps(p: &Propulsion) {
    let count = p.len();
    let mut g = Lcg(11);
    let mut state = p.thrust_state();
    let mut n_ref = vec![0.0; count];
    let mut failed = vec![false; count];
    let dt = 0.01;
    for k in 0..400 {
        if k == 100 || k == 150 {
            // first the first lane alone, then more: both lanes of the second pair, the middle
            // and the last thruster
            failed[0] = true;
            if k == 150 {
                failed[count / 2] = true;
                failed[count - 1] = true;
                if count >= 4 {
                    failed[2] = true;
                    failed[3] = true;
                }
            }
            state.set_failed(&failed);
            for (n, f) in n_ref.iter_mut().zip(&failed) {
                if *f {
                    *n = 0.0;
                }
            }
        }
        if k == 250 {
            failed.fill(false);
            state.set_failed(&failed);
        }
        let n_cmd: Vec<f64> = (0..count).map(|i| command(&mut g, k, i)).collect();
        let scale = if k % 50 == 0 { 0.0 } else { 3.0 };
        let nu = Vector6::from_fn(|_, _| scale * g.next());
        let vc = Vector3::new(g.next(), g.next(), 0.1 * g.next());
        let expected = reference(p, &mut n_ref, &failed, &n_cmd, &nu, &vc, dt);
        let mut f = vec![f64::NAN; count];
        state.step_shaft_speed(&n_cmd, &nu, &vc, dt, &mut f);
        for i in 0..count {
            assert!(same(f[i], expected[i]), "step {k} thruster {i}: thrust {} != {}", f[i], expected[i]);
            let n = state.shaft_speeds()[i];
            assert!(same(n, n_ref[i]), "step {k} thruster {i}: shaft speed {n} != {}", n_ref[i]);
        }
        // a NaN command leaves a NaN shaft speed: start the reference and the state afresh
        for n in n_ref.iter_mut().take(count) {
            if n.is_nan() {
                *n = 0.0;
            }
        }
        let reset: Vec<bool> = (0..count).map(|i| state.shaft_speeds()[i].is_nan()).collect();
        if reset.iter().any(|r| *r) {
            state.set_failed(&reset);
            state.set_failed(&failed);
        }
    }
}

#[test]
fn paired_steps_equal_the_one_thruster_step_bit_for_bit() {
    for count in [1, 2, 3, 10, 15] {
        let p = propulsion(count, varied_cubic);
        #[cfg(target_arch = "x86_64")]
        assert!(p.thrust_state().pairs.is_some(), "{count} cubic thrusters run in pairs");
        check_steps(&p);
    }
    // shorter polynomials are padded; a table keeps the model's own evaluation
    let short = propulsion(5, |i| match i % 3 {
        0 => (KtCurve::Polynomial(vec![0.3]), KtCurve::Polynomial(vec![-0.1, 0.2])),
        1 => (KtCurve::Polynomial(vec![0.0, 0.1, 0.3]), cubic().1),
        _ => cubic(),
    });
    #[cfg(target_arch = "x86_64")]
    assert!(short.thrust_state().pairs.is_some());
    check_steps(&short);
    let table = KtCurve::Table { j: vec![-1.0, 0.0, 0.5, 1.0], kt: vec![0.1, 0.3, 0.2, 0.0] };
    let mixed = propulsion(4, |i| if i == 2 { (table.clone(), cubic().1) } else { cubic() });
    #[cfg(target_arch = "x86_64")]
    assert!(mixed.thrust_state().pairs.is_none(), "a table curve keeps the scalar step");
    check_steps(&mixed);
}

/// A NaN or negative `n_max` makes the scalar `clamp` panic; the pairs must not run such a model
/// (their `maxpd`/`minpd` would pass the command on unclamped), so the step panics as before.
#[test]
fn a_nan_or_negative_shaft_speed_limit_keeps_the_scalar_step() {
    for bad in [f64::NAN, -1.0] {
        let mut thrusters: Vec<Thruster> = propulsion(4, |_| cubic()).thrusters().to_vec();
        thrusters[1].model.max_shaft_speed = bad;
        let p = Propulsion::new(thrusters).unwrap();
        let mut state = p.thrust_state();
        #[cfg(target_arch = "x86_64")]
        assert!(state.pairs.is_none(), "n_max {bad}: no pairs");
        let n_cmd = vec![10.0; 4];
        let mut f = vec![0.0; 4];
        let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            state.step_shaft_speed(&n_cmd, &Vector6::zeros(), &Vector3::zeros(), 0.01, &mut f)
        }));
        assert!(stepped.is_err(), "n_max {bad}: the scalar clamp panics");
    }
}

#[test]
fn advance_map_steps_equal_the_one_thruster_step_bit_for_bit() {
    let table = KtCurve::Table { j: vec![-1.0, 0.0, 0.5, 1.0], kt: vec![0.1, 0.3, 0.2, 0.0] };
    for p in [propulsion(5, |_| cubic()), propulsion(3, |i| if i == 1 { (table.clone(), cubic().1) } else { cubic() })]
    {
        let count = p.len();
        let mut g = Lcg(13);
        let mut state = p.thrust_state();
        let mut n_ref = vec![0.0; count];
        for k in 0..300 {
            let f_cmd: Vec<f64> = (0..count).map(|i| 15.0 * command(&mut g, k, i)).collect();
            let nu = Vector6::from_fn(|_, _| 2.0 * g.next());
            let vc = Vector3::new(g.next(), g.next(), 0.0);
            let expected: Vec<f64> = p
                .thrusters()
                .iter()
                .enumerate()
                .map(|(i, th)| {
                    let va = th.advance_speed(&nu, &vc);
                    let nmax = th.model.max_shaft_speed;
                    let cmd = th.model.shaft_speed_for_thrust(f_cmd[i], va).clamp(-nmax, nmax);
                    n_ref[i] += th.model.lag_factor(0.01) * (cmd - n_ref[i]);
                    th.model.thrust(n_ref[i], va)
                })
                .collect();
            let mut f = vec![f64::NAN; count];
            state.step(&f_cmd, &nu, &vc, 0.01, &mut f);
            for i in 0..count {
                assert!(same(f[i], expected[i]), "step {k} thruster {i}: thrust {} != {}", f[i], expected[i]);
                assert!(same(state.shaft_speeds()[i], n_ref[i]), "step {k} thruster {i}: shaft speed");
            }
        }
    }
}

#[test]
fn thrust_kernel_equals_the_model() {
    let mut g = Lcg(3);
    let table = KtCurve::Table { j: vec![-1.0, 0.0, 1.0], kt: vec![0.2, 0.3, 0.1] };
    let curves = [
        cubic(),
        (KtCurve::Polynomial(vec![0.3]), KtCurve::Polynomial(vec![0.1, -0.2])),
        (KtCurve::Polynomial(vec![0.0, 0.0, 0.0, 0.0]), KtCurve::Polynomial(vec![-0.0, 0.3])),
        (table.clone(), table),
        (KtCurve::Polynomial(vec![-0.3, 0.1]), KtCurve::Polynomial(vec![-0.2, -0.1])),
    ];
    for (f, r) in curves {
        let m = model(0, f, r, 0.0);
        let k = ThrustKernel::new(&m);
        for i in 0..2000 {
            let n = match i % 11 {
                0 => 0.0,
                1 => -0.0,
                2 => 1e-300,
                _ => 40.0 * g.next(),
            };
            let va = match i % 7 {
                0 => 0.0,
                1 => -0.0,
                2 => 50.0,
                _ => 3.0 * g.next(),
            };
            if k.is_polynomial() {
                assert!(same(k.thrust(n, va), m.thrust(n, va)), "thrust({n}, {va})");
            }
            let force = match i % 13 {
                0 => 0.0,
                1 => -0.0,
                2 => f64::NAN,
                3 => f64::NEG_INFINITY,
                4 => 1e9,
                5 => 1e-320,
                _ => 600.0 * g.next(),
            };
            assert!(
                same(k.bollard_shaft_speed(force), m.shaft_speed_for_thrust(force, 0.0)),
                "bollard shaft speed of {force}"
            );
            if k.is_polynomial() {
                assert!(
                    same(k.shaft_speed_for_thrust(force, va), m.shaft_speed_for_thrust(force, va)),
                    "shaft speed of {force} at {va}"
                );
            }
        }
    }
}

#[test]
fn paired_bollard_map_equals_the_model() {
    let mut g = Lcg(5);
    for count in [1, 2, 7, 10] {
        // thruster 1 has a negative K_T(0) forward: no thrust that way (k0 <= 0 gives 0)
        let p = propulsion(count, |i| if i == 1 { (KtCurve::Polynomial(vec![0.1, -0.2]), cubic().1) } else { cubic() });
        let state = p.thrust_state();
        #[cfg(target_arch = "x86_64")]
        assert!(state.bollard_pairs.is_some());
        for k in 0..300 {
            let f: Vec<f64> = (0..count)
                .map(|i| match (k + i) % 9 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => f64::NAN,
                    3 => f64::INFINITY,
                    4 => -1e6,
                    _ => 700.0 * g.next(),
                })
                .collect();
            let mut n = vec![f64::NAN; count];
            state.bollard_shaft_speeds(&f, &mut n);
            for (i, th) in p.thrusters().iter().enumerate() {
                let expected = th.model.shaft_speed_for_thrust(f[i], 0.0);
                assert!(same(n[i], expected), "{count} thrusters, thruster {i}: {} != {expected}", n[i]);
            }
        }
    }
}

/// `Propulsion::wrench` against the scalar column loop it replaced (`tau[k] += T[(k, i)] f_i`
/// from `0.0`, columns in order), for odd and even counts, thrusts of both zero signs, huge,
/// infinite and NaN, and fewer thrusts than columns.
#[test]
fn the_wrench_equals_the_scalar_column_sum_bit_for_bit() {
    let mut g = Lcg(17);
    for count in [1, 2, 3, 7, 10] {
        let p = propulsion(count, |_| cubic());
        for k in 0..500 {
            let given = if k % 10 == 9 { count - 1 } else { count };
            let f: Vec<f64> = (0..given)
                .map(|i| match (k + 5 * i) % 17 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 1e308,
                    3 => f64::NEG_INFINITY,
                    4 => f64::NAN,
                    _ => 500.0 * g.next(),
                })
                .collect();
            let mut expected = [0.0; 6];
            for (i, fi) in f.iter().enumerate() {
                for (r, e) in expected.iter_mut().enumerate() {
                    *e += p.matrix()[(r, i)] * fi;
                }
            }
            let tau = p.wrench(&f);
            for r in 0..6 {
                assert!(
                    same(tau[r], expected[r]),
                    "{count} thrusters, case {k}, row {r}: {} != {}",
                    tau[r],
                    expected[r]
                );
            }
        }
    }
}

#[test]
fn a_vehicles_wrench_is_its_own_columns_alone_bit_for_bit() {
    // the scalar loop the connection loads used: each row from 0.0 over the vehicle's columns
    let mut g = Lcg(29);
    let p = propulsion(10, |_| cubic());
    for k in 0..300 {
        let f: Vec<f64> = (0..10)
            .map(|i| match (k + 3 * i) % 13 {
                0 => -0.0,
                1 => f64::INFINITY,
                _ => 400.0 * g.next(),
            })
            .collect();
        for range in [0..0, 0..1, 0..4, 4..10, 3..8, 9..10, 0..10] {
            let mut expected = [0.0; 6];
            for j in range.clone() {
                for (r, e) in expected.iter_mut().enumerate() {
                    *e += p.matrix()[(r, j)] * f[j];
                }
            }
            let tau = p.wrench_of(range.clone(), &f);
            for r in 0..6 {
                assert!(
                    same(tau[r], expected[r]),
                    "case {k}, columns {range:?}, row {r}: {} != {}",
                    tau[r],
                    expected[r]
                );
            }
        }
    }
}
