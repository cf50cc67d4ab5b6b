//! Guidance tests: closed-form septic, O(N) solver vs the paper's literal `A alpha = b`, C6
//! continuity, bad input, missions, peaks and the force check, and the `hauv trajectory` CLI end to end.

use std::process::Command;

use hauv::guidance::mission::{MissionConfig, Reading};

/// A TOML document holding only a `[trajectory]` table (as a scenario holds it).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    trajectory: MissionConfig,
}

fn mission_from_toml(s: &str) -> Result<MissionConfig, String> {
    toml::from_str::<MissionFile>(s).map(|f| f.trajectory).map_err(|e| e.to_string())
}
use hauv::guidance::paper_system::{PaperSystem, Scaling, Solver, solve_paper};
use hauv::guidance::peaks::{self, ForceLimits};
use hauv::guidance::spline::check_query;
use hauv::guidance::{GuidanceError, Mission, PiecewisePoly, Trajectory, minsnap};

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

fn random_case(n: usize, dt: f64, nonuniform: bool, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng(seed);
    let mut t = vec![0.0];
    for _ in 1..n {
        let h = if nonuniform { (0.3 + 1.4 * rng.next()) * dt } else { dt };
        t.push(t[t.len() - 1] + h);
    }
    let y = (0..n).map(|_| rng.normal()).collect();
    (t, y)
}

/// Worst difference between two polynomials over 17 points per piece, derivatives 0..6, each
/// relative to that derivative's max over `b`.
fn rel_diff(a: &PiecewisePoly, b: &PiecewisePoly) -> [f64; 7] {
    let times = b.times();
    let mut max = [0.0_f64; 7];
    let mut diff = [0.0_f64; 7];
    for i in 0..b.pieces() {
        for k in 0..17 {
            let t = times[i] + (times[i + 1] - times[i]) * k as f64 / 16.0;
            let (da, db) = (a.eval_piece(i, t), b.eval_piece(i, t));
            for o in 0..7 {
                max[o] = max[o].max(db[o].abs());
                diff[o] = diff[o].max((da[o] - db[o]).abs());
            }
        }
    }
    let mut out = [0.0; 7];
    for o in 0..7 {
        out[o] = diff[o] / max[o].max(1e-300);
    }
    out
}

#[test]
fn single_rest_to_rest_segment_is_closed_form_septic() {
    let (t0, t1, y0, step) = (2.5, 9.8, -1.25, 3.5);
    let p = minsnap::solve(&[t0, t1], &[y0, y0 + step], &[]).unwrap();
    let big_t = t1 - t0;
    // p(s) = 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7 and its s-derivatives
    let poly = [0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0];
    for k in 0..=40 {
        let s = k as f64 / 40.0;
        let t = t0 + s * big_t;
        let got = p.eval(t);
        let mut c = poly;
        for (order, g) in got.iter().take(5).enumerate() {
            let val: f64 = c.iter().enumerate().map(|(j, a)| a * s.powi(j as i32)).sum();
            let want = if order == 0 { y0 + step * val } else { step * val / big_t.powi(order as i32) };
            assert!((g - want).abs() <= 1e-12 * (1.0 + want.abs()), "order {order} s {s}: {g} vs {want}");
            // differentiate c in s
            for j in 0..7 {
                c[j] = c[j + 1] * (j + 1) as f64;
            }
            c[7] = 0.0;
        }
    }
    // v = a = j = 0 at both ends, snap is not
    for t in [t0, t1] {
        let d = p.eval(t);
        assert!(d[1].abs() < 1e-14 && d[2].abs() < 1e-14 && d[3].abs() < 1e-14);
        assert!(d[4].abs() > 1e-3);
    }
}

#[test]
fn linear_solver_matches_literal_dense_system_random_nonuniform() {
    let mut worst: f64 = 0.0;
    for (n, seed) in [(2, 1), (3, 2), (5, 3), (12, 4), (40, 5)] {
        for nonuniform in [false, true] {
            for dt in [0.01, 1.0] {
                let (t, y) = random_case(n, dt, nonuniform, seed);
                let fast = minsnap::solve(&t, &y, &[]).unwrap();
                for scaling in [Scaling::RowsByTk, Scaling::Literal] {
                    let lit = solve_paper(&t, &y, &[], scaling, Solver::Dense).unwrap();
                    let r = rel_diff(&fast, &lit);
                    worst = r.iter().fold(worst, |m, e| m.max(*e));
                    for (o, e) in r.iter().enumerate() {
                        assert!(*e < 1e-9, "N={n} nonuniform={nonuniform} dt={dt} {scaling:?} d{o}: {e:.3e}");
                    }
                }
            }
        }
    }
    println!("worst relative difference, O(N) vs literal dense: {worst:.2e}");
}

#[test]
fn linear_solver_matches_literal_system_with_stops() {
    let (t, y) = random_case(15, 0.5, true, 11);
    let stops = [4, 9];
    let fast = minsnap::solve(&t, &y, &stops).unwrap();
    let lit = solve_paper(&t, &y, &stops, Scaling::RowsByTk, Solver::Dense).unwrap();
    let r = rel_diff(&fast, &lit);
    assert!(r.iter().all(|e| *e < 1e-9), "{r:?}");
    for &s in &stops {
        let d = fast.eval(t[s]);
        let left = fast.eval_piece(s - 1, t[s]);
        for k in 1..4 {
            assert!(d[k].abs() < 1e-9 && left[k].abs() < 1e-9, "stop {s} derivative {k}");
        }
    }
}

#[test]
fn paper_n1000_uniform_case_matches_banded_literal_system() {
    // The paper: 1000 waypoints at dt = 0.01 s, 999 septics, 7992 unknowns.
    let (t, y) = random_case(1000, 0.01, false, 42);
    let sys = PaperSystem::assemble(&t, &y, Scaling::RowsByTk).unwrap();
    assert_eq!(sys.n, 7992);
    assert_eq!(sys.rows.len(), 7992);
    assert_eq!(sys.bandwidths(), (4, 4));
    let fast = minsnap::solve(&t, &y, &[]).unwrap();
    for scaling in [Scaling::RowsByTk, Scaling::Literal] {
        let lit = solve_paper(&t, &y, &[], scaling, Solver::Banded).unwrap();
        let r = rel_diff(&fast, &lit);
        assert!(r.iter().all(|e| *e < 1e-9), "{scaling:?}: {r:?}");
    }
    // and non-uniform times at the same size
    let (t, y) = random_case(1000, 0.01, true, 43);
    let fast = minsnap::solve(&t, &y, &[]).unwrap();
    let lit = solve_paper(&t, &y, &[], Scaling::RowsByTk, Solver::Banded).unwrap();
    let r = rel_diff(&fast, &lit);
    assert!(r.iter().all(|e| *e < 1e-9), "non-uniform: {r:?}");
}

#[test]
fn banded_and_dense_literal_solves_agree() {
    let (t, y) = random_case(30, 0.2, true, 7);
    let a = solve_paper(&t, &y, &[], Scaling::RowsByTk, Solver::Banded).unwrap();
    let b = solve_paper(&t, &y, &[], Scaling::RowsByTk, Solver::Dense).unwrap();
    assert!(rel_diff(&a, &b).iter().all(|e| *e < 1e-10));
}

#[test]
fn c6_continuity_and_interpolation_at_knots() {
    let (t, y) = random_case(200, 0.05, true, 99);
    let p = minsnap::solve(&t, &y, &[]).unwrap();
    let mut max = [0.0_f64; 7];
    for (i, &ti) in t.iter().enumerate().take(p.pieces()) {
        let d = p.eval_piece(i, ti);
        for o in 0..7 {
            max[o] = max[o].max(d[o].abs());
        }
    }
    for i in 1..t.len() - 1 {
        let (l, r) = (p.eval_piece(i - 1, t[i]), p.eval_piece(i, t[i]));
        assert!((l[0] - y[i]).abs() < 1e-12 && (r[0] - y[i]).abs() < 1e-12, "interpolation at {i}");
        for o in 1..7 {
            assert!((l[o] - r[o]).abs() < 1e-9 * max[o], "jump of d{o} at knot {i}: {} vs {}", l[o], r[o]);
        }
        // the seventh derivative does jump (the spline is not a single polynomial)
    }
    let end = p.eval(t[t.len() - 1]);
    let start = p.eval(t[0]);
    for k in 1..4 {
        assert!(start[k].abs() < 1e-9 * max[k] && end[k].abs() < 1e-9 * max[k]);
    }
}

#[test]
fn sequential_sampler_matches_binary_search() {
    let (t, y) = random_case(300, 0.1, true, 5);
    let rows: Vec<Vec<f64>> = y.iter().map(|v| vec![*v, 2.0 * v]).collect();
    let tr = Trajectory::new(&t, &rows, &[]).unwrap();
    let mut s = tr.sampler();
    let mut out = [[0.0; 7]; 2];
    let end = tr.end();
    for k in 0..5000 {
        let q = end * k as f64 / 4999.0;
        s.eval_into(q, &mut out);
        assert_eq!(out[0], tr.eval_axis(0, q));
        assert_eq!(out[1], tr.eval_axis(1, q));
    }
    // backwards jump
    s.eval_into(0.5, &mut out);
    assert_eq!(out[0], tr.eval_axis(0, 0.5));
}

// ---------- bad input ----------

#[test]
fn bad_input_fewer_than_two_waypoints() {
    for (t, y) in [(vec![], vec![]), (vec![1.0], vec![2.0])] {
        let e = minsnap::solve(&t, &y, &[]).unwrap_err();
        assert_eq!(e, GuidanceError::TooFewWaypoints { count: t.len() });
        assert!(e.to_string().contains("at least 2 waypoints"), "{e}");
    }
}

#[test]
fn bad_input_times_not_strictly_increasing() {
    for bad in [1.0, 0.5] {
        let e = minsnap::solve(&[0.0, 1.0, bad, 3.0], &[0.0; 4], &[]).unwrap_err();
        assert!(matches!(e, GuidanceError::TimesNotIncreasing { index: 2, prev_index: 1, .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains("time[2]") && msg.contains(&format!("{bad}")), "{msg}");
    }
}

#[test]
fn bad_input_nan_and_infinity() {
    let e = minsnap::solve(&[0.0, f64::NAN, 2.0], &[0.0; 3], &[]).unwrap_err();
    assert!(matches!(&e, GuidanceError::NonFinite { what, index: 1, .. } if what == "times"), "{e:?}");
    assert!(e.to_string().contains("times[1]"), "{e}");
    let e = minsnap::solve(&[0.0, 1.0, 2.0], &[0.0, 1.0, f64::INFINITY], &[]).unwrap_err();
    assert!(matches!(&e, GuidanceError::NonFinite { what, index: 2, .. } if what == "values"), "{e:?}");
    let e = Trajectory::new(&[0.0, 1.0], &[vec![0.0, f64::NAN], vec![1.0, 1.0]], &[]).unwrap_err();
    assert!(matches!(&e, GuidanceError::NonFinite { index: 0, .. }), "{e:?}");
    let e = minsnap::rest_indices(&[0.0, 1.0], &[f64::NAN]).unwrap_err();
    assert!(matches!(&e, GuidanceError::NonFinite { what, .. } if what == "rest_at"), "{e:?}");
}

#[test]
fn values_too_large_to_represent_are_errors_naming_axis_piece_and_time() {
    // 1e308 over one piece: the s^4 coefficient is 35e308 = inf (it used to sample as NaN)
    let e = minsnap::solve(&[0.0, 1.0], &[0.0, 1e308], &[]).unwrap_err();
    let want = GuidanceError::TooLarge {
        axis: None,
        quantity: "s^4 coefficient".into(),
        piece: 0,
        start: 0.0,
        end: 1.0,
        time: None,
        value: f64::INFINITY,
    };
    assert_eq!(e, want);
    assert_eq!(
        e.to_string(),
        "piece 0 (0 s to 1 s): the s^4 coefficient is inf: the values are too large to represent in double precision"
    );
    // on a trajectory the error names the axis
    let e = Trajectory::new(&[0.0, 1.0, 2.0], &[vec![0.0, 0.0], vec![1.0, 1e308], vec![2.0, 0.0]], &[]).unwrap_err();
    assert!(matches!(e, GuidanceError::TooLarge { axis: Some(1), .. }), "{e:?}");
    assert!(e.to_string().starts_with("axis 1, piece "), "{e}");
    // solve_into leaves its output unchanged, and works again afterwards
    let mut ws = minsnap::Workspace::default();
    let mut out = minsnap::solve(&[0.0, 1.0], &[0.0, 1.0], &[]).unwrap();
    let before = out.clone();
    let e = minsnap::solve_into(&[0.0, 1.0, 2.0], &[0.0, 1e308, 0.0], &[], &mut ws, &mut out).unwrap_err();
    assert!(matches!(e, GuidanceError::TooLarge { axis: None, .. }), "{e:?}");
    assert_eq!(out, before, "unchanged on error");
    let (t, y) = ([0.0, 2.0, 3.0], [0.0, 1.0, 5.0]);
    minsnap::solve_into(&t, &y, &[], &mut ws, &mut out).unwrap();
    assert_eq!(out, minsnap::solve(&t, &y, &[]).unwrap());

    // finite coefficients, overflowing derivatives: 1e306 over 0.5 s, jerk above f64::MAX
    let tr = Trajectory::new(&[0.0, 0.5], &[vec![0.0], vec![1e306]], &[]).unwrap();
    let e = peaks::peaks(&tr).unwrap_err();
    assert!(
        matches!(&e, GuidanceError::TooLarge { axis: Some(0), quantity, piece: 0, time: Some(t), value, .. }
            if quantity == "jerk" && *t > 0.0 && *t < 0.5 && !value.is_finite()),
        "{e:?}"
    );
    // 1e306 over 1 s: peaks of v, a, j are finite but the snap at t = 0 is 840e306 = inf
    let tr = Trajectory::new(&[0.0, 1.0], &[vec![0.0], vec![1e306]], &[]).unwrap();
    assert!(peaks::peaks(&tr).is_ok());
    assert!(tr.check_samples(&[0.0, 0.5, 1.0], 3).is_ok());
    let e = tr.check_samples(&[0.5, 0.0, 1.0], 4).unwrap_err();
    assert_eq!(
        e,
        GuidanceError::TooLarge {
            axis: Some(0),
            quantity: "snap".into(),
            piece: 0,
            start: 0.0,
            end: 1.0,
            time: Some(0.0),
            value: f64::INFINITY
        }
    );
    assert!(e.to_string().contains("the snap at t = 0 s is inf"), "{e}");

    // a force demand m_eff * a that overflows is an error, not a silent pass
    let m = Mission::paper(Reading::PaperLinearSamples);
    let huge = ForceLimits { force: [(-f64::MAX, f64::MAX); 6], effective_mass: [f64::MAX; 6] };
    let e = peaks::check_mission(&m, &huge, 0.01).unwrap_err();
    assert!(
        matches!(&e, GuidanceError::TooLarge { quantity, time: Some(_), .. } if quantity.contains("force demand")),
        "{e:?}"
    );
}

#[test]
fn bad_input_length_mismatch_and_ragged_rows() {
    let e = minsnap::solve(&[0.0, 1.0, 2.0], &[0.0, 1.0], &[]).unwrap_err();
    assert_eq!(e, GuidanceError::LengthMismatch { times: 3, values: 2 });
    assert!(e.to_string().contains("values has 2 entries but times has 3"), "{e}");
    let e = Trajectory::new(&[0.0, 1.0, 2.0], &[vec![0.0, 1.0], vec![1.0], vec![2.0, 2.0]], &[]).unwrap_err();
    assert_eq!(e, GuidanceError::RaggedValues { index: 1, expected: 2, found: 1 });
}

#[test]
fn bad_input_rest_at_not_a_waypoint() {
    let e = Trajectory::new(&[0.0, 1.0, 2.0], &[vec![0.0], vec![1.0], vec![0.0]], &[1.0, 1.5]).unwrap_err();
    assert_eq!(e, GuidanceError::RestNotWaypoint { index: 1, time: 1.5 });
    assert!(e.to_string().contains("rest_at[1] = 1.5 s"), "{e}");
    // an exact waypoint time is accepted
    assert!(Trajectory::new(&[0.0, 1.0, 2.0], &[vec![0.0], vec![1.0], vec![0.0]], &[1.0]).is_ok());
}

#[test]
fn bad_input_query_time_out_of_range() {
    let p = minsnap::solve(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], &[]).unwrap();
    let e = p.eval_checked(2.5).unwrap_err();
    assert!(
        matches!(e, GuidanceError::QueryOutOfRange { time, start, end, .. } if time == 2.5 && start == 0.0 && end == 2.0)
    );
    assert!(e.to_string().contains("outside"), "{e}");
    assert!(p.eval_checked(-0.1).is_err());
    assert!(p.eval_checked(2.0).is_ok());
    let e = check_query(3, f64::NAN, 0.0, 1.0).unwrap_err();
    assert!(matches!(e, GuidanceError::NonFinite { index: 3, .. }));
}

// ---------- missions ----------

#[test]
fn paper_mission_reading_a_peaks() {
    let m = Mission::paper_default();
    assert_eq!(m.duration(), 30.0);
    let pk = peaks::peaks(m.trajectory()).unwrap();
    // reading A: max |v| x 0.875, z 0.4375; |jerk| x 0.21; |a| x 0.30053
    assert!((pk[0].vel.value - 0.875).abs() < 1e-12, "{:?}", pk[0]);
    assert!((pk[0].vel.time - 15.0).abs() < 1e-9);
    assert!((pk[2].vel.value - 0.4375).abs() < 1e-12);
    assert!((pk[0].jerk.value - 0.21).abs() < 1e-9);
    assert!((pk[0].acc.value - 0.300_527_536).abs() < 1e-6);
    assert_eq!(pk[1].vel.value, 0.0);
    // corners and holding
    let s = m.sample(10.0);
    assert!((s.pos[2] - 2.0).abs() < 1e-12 && s.vel.iter().all(|v| v.abs() < 1e-12));
    let s = m.sample(25.0);
    assert!((s.pos[0] - 4.0).abs() < 1e-12 && (s.pos[2] - 1.0).abs() < 1e-12);
    assert_eq!(m.sample(100.0), m.sample(30.0));
    assert_eq!(m.sample(-1.0), m.sample(0.0));
    // sequential sampler equals sample()
    let mut sm = m.sampler();
    for k in 0..=3000 {
        let t = k as f64 * 0.01;
        assert_eq!(sm.sample(t), m.sample(t));
    }
}

#[test]
fn paper_mission_other_readings() {
    let b = Mission::paper(Reading::SingleSpline);
    let pb = peaks::peaks(b.trajectory()).unwrap();
    assert!((pb[0].vel.value - 0.520_131).abs() < 1e-5, "{:?}", pb[0]);
    let zmax = (0..=30_000).map(|k| b.sample(k as f64 * 1e-3).pos[2]).fold(f64::MIN, f64::max);
    assert!((zmax - 3.1805).abs() < 1e-3, "overshoot {zmax}");
    let c = Mission::paper(Reading::PaperLinearSamples);
    assert_eq!(c.trajectory().times().len(), 3 * 999 + 1);
    let pc = peaks::peaks(c.trajectory()).unwrap();
    assert!(pc[0].acc.value > 140.0 && pc[0].acc.value < 150.0, "{:?}", pc[0]);
    assert!(pc[2].acc.value > 70.0 && pc[2].acc.value < 76.0, "{:?}", pc[2]);
}

#[test]
fn mission_toml_round_trip_and_errors() {
    let text = r#"
[trajectory]
reading = "rest_at_corners"
start = [0.0, 0.0, 0.0, 0.0]
[[trajectory.waypoints]]
duration = 10.0
position = [0.0, 0.0, 2.0]
psi = 0.0
stop = true
[[trajectory.waypoints]]
time = 20.0
position = [4.0, 0.0, 2.0]
[[trajectory.waypoints]]
duration = 10.0
position = [4.0, 0.0, 0.0]
"#;
    let cfg = mission_from_toml(text).unwrap();
    let m: Mission = Mission::try_from(&cfg).unwrap();
    assert_eq!(m, Mission::paper_default());

    let unknown = text.replace("psi = 0.0", "heading = 0.0");
    let e = mission_from_toml(&unknown).unwrap_err();
    assert!(e.contains("heading"), "{e}");

    let both = text.replace("time = 20.0", "time = 20.0\nduration = 10.0");
    let e = mission_from_toml(&both).unwrap().build().unwrap_err();
    assert!(matches!(&e, GuidanceError::InvalidWaypoint { index: 1, reason } if reason.contains("not both")), "{e:?}");

    let back = text.replace("time = 20.0", "time = 5.0");
    let e = mission_from_toml(&back).unwrap().build().unwrap_err();
    assert!(e.to_string().starts_with("waypoint 1: time = 5 s"), "{e}");

    let neg = text.replacen("duration = 10.0", "duration = -1.0", 1);
    let e = mission_from_toml(&neg).unwrap().build().unwrap_err();
    assert!(matches!(e, GuidanceError::InvalidWaypoint { index: 0, .. }), "{e:?}");

    let mut empty = cfg.clone();
    empty.waypoints.clear();
    assert!(matches!(empty.build(), Err(GuidanceError::TooFewWaypoints { .. })));
}

#[test]
fn feasibility_reports_violations_with_axis_time_and_numbers() {
    let m = Mission::paper_default();
    // surge needs 1000 kg * 0.3005 m/s^2 = 300.5 N; allow only 100 N
    let limits = ForceLimits {
        force: [(-100.0, 100.0), (-1e4, 1e4), (-1e4, 1e4), (-1e4, 1e4), (-1e4, 1e4), (-1e4, 1e4)],
        effective_mass: [1000.0; 6],
    };
    let r = peaks::check_mission(&m, &limits, 0.01).unwrap();
    assert!(!r.is_feasible());
    assert_eq!(r.violations.len(), 1);
    let v = r.violations[0];
    assert_eq!(v.dof, 0);
    assert!((v.required.abs() - 300.527_536).abs() < 1e-2, "{v:?}");
    assert!(v.time > 10.0 && v.time < 20.0);
    println!("{r}");
    assert!(r.to_string().contains("INFEASIBLE: surge X"), "{r}");
    let ok = ForceLimits { force: [(-1e4, 1e4); 6], effective_mass: [1000.0; 6] };
    assert!(peaks::check_mission(&m, &ok, 0.01).unwrap().is_feasible());
    let bad = ForceLimits { effective_mass: [0.0; 6], ..ok };
    assert!(matches!(peaks::check_mission(&m, &bad, 0.01), Err(GuidanceError::InvalidParameter { .. })));
    assert!(peaks::sampled_peaks(m.trajectory(), 0.0).is_err());
}

// ---------- CLI ----------

/// A scratch folder for one test, removed when dropped (also when the test fails).
fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new().prefix("hauv-guidance-cli-").tempdir().unwrap()
}

fn hauv(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hauv")).args(args).output().expect("run hauv")
}

#[test]
fn cli_writes_csv_and_refuses_overwrite() {
    let dir = scratch();
    let tmp = |n: &str| dir.path().join(n);
    let input = tmp("mission.json");
    std::fs::write(
        &input,
        r#"{"times": [0, 10, 20, 30], "values": [[0,0],[0,2],[4,2],[4,0]], "rest_at": [10, 20],
            "names": ["x", "z"]}"#,
    )
    .unwrap();
    let out = tmp("mission.csv");
    let _ = std::fs::remove_file(&out);
    let o = hauv(&[
        "trajectory".as_ref(),
        input.as_os_str(),
        "--dt".as_ref(),
        "0.5".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("x: |v| 8.750000e-1"), "{stdout}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t,x,x_v,x_a,x_j,x_s,z,z_v,z_a,z_j,z_s");
    assert_eq!(lines.len(), 1 + 61);
    // t = 15 s: x = 2, v = 0.875
    let row: Vec<f64> = lines[31].split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(row[0], 15.0);
    assert!((row[1] - 2.0).abs() < 1e-12 && (row[2] - 0.875).abs() < 1e-12);
    // at the stop time 10 s the piece that starts there is used: snap is +0.168 for z going 2->2
    // (z constant) and +0.336 * ... for x starting to move: x_s = 4 * 35 * 24 / 10^4 = 0.336
    let row: Vec<f64> = lines[21].split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(row[0], 10.0);
    assert!((row[5] - 0.336).abs() < 1e-12, "{row:?}");
    assert!(!tmp("mission.csv.tmp").exists());

    // second run without --force is refused, with --force it works
    let o = hauv(&["trajectory".as_ref(), input.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    let o = hauv(&["trajectory".as_ref(), input.as_os_str(), "--out".as_ref(), out.as_os_str(), "--force".as_ref()]);
    assert!(o.status.success());
}

#[test]
fn cli_query_times_to_stdout() {
    let dir = scratch();
    let tmp = |n: &str| dir.path().join(n);
    let input = tmp("q.json");
    std::fs::write(&input, r#"{"times": [0, 10], "values": [0, 2], "query_times": [5, 0, 10]}"#).unwrap();
    let o = hauv(&["trajectory".as_ref(), input.as_os_str()]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines, ["t,q0,q0_v,q0_a,q0_j,q0_s", "5,1,0.4375,0,-0.10500000000000002,0", lines[2], lines[3]]);
    assert!(lines[2].starts_with("0,0,0,0,0,"));
    assert!(lines[3].starts_with("10,2,"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("feasibility summary"));
}

#[test]
fn cli_bad_inputs_exit_1_with_clear_messages() {
    let dir = scratch();
    let tmp = |n: &str| dir.path().join(n);
    let cases = [
        (r#"{"times": [0], "values": [1]}"#, "key `times`: need at least 2 waypoints"),
        (r#"{"times": [0, 2, 1], "values": [1, 2, 3]}"#, "key `times[2]`: times must be strictly increasing"),
        (r#"{"times": [0, 1, 2], "values": [1, 2]}"#, "key `values`: values has 2 entries but times has 3"),
        (r#"{"times": [0, 1, 2], "values": [1, NaN, 3]}"#, "invalid JSON"),
        (
            r#"{"times": [0, 1, 2], "values": [1, 2, 3], "rest_at": [1.5]}"#,
            "key `rest_at[0]`: rest_at[0] = 1.5 s is not a waypoint time",
        ),
        (r#"{"times": [0, 1, 2], "values": [1, 2, 3], "query_times": [0, 3]}"#, "key `query_times[1]`"),
        (r#"{"times": [0, 1], "values": [[1, 2], [1]]}"#, "key `values[1]`"),
        (r#"{"times": [0, 1], "values": [1, 2], "nmes": []}"#, "key `nmes`: unknown key"),
        (r#"{"times": [0, 1], "values": [1, 2], "names": ["a", "b"]}"#, "key `names`"),
        (r#"{"times": [0, "x"], "values": [1, 2]}"#, "key `times[1]`: must be a number"),
    ];
    for (i, (json, want)) in cases.iter().enumerate() {
        let input = tmp(&format!("bad{i}.json"));
        std::fs::write(&input, json).unwrap();
        let o = hauv(&["trajectory".as_ref(), input.as_os_str()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "case {i}: {err}");
        assert!(err.starts_with("error: "), "case {i}: {err}");
        assert!(err.contains(&format!("bad{i}.json")), "case {i} must name the file: {err}");
        assert!(err.contains(want), "case {i}: expected `{want}` in: {err}");
        assert!(!err.contains("panicked"), "case {i}: {err}");
    }
    // missing file
    let o = hauv(&["trajectory".as_ref(), tmp("does-not-exist.json").as_os_str()]);
    assert_eq!(o.status.code(), Some(1));
    // bad --dt
    let input = tmp("bad0.json");
    std::fs::write(&input, r#"{"times": [0, 1], "values": [1, 2]}"#).unwrap();
    let o = hauv(&["trajectory".as_ref(), input.as_os_str(), "--dt=0".as_ref()]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--dt"));
}

#[test]
fn cli_values_too_large_exit_1_with_nothing_written() {
    let dir = scratch();
    let tmp = |n: &str| dir.path().join(n);
    // `{"times":[0,1],"values":[0,1e308]}` used to exit 0 with NaN in every row and `|v| 0`
    let input = tmp("too-large.json");
    std::fs::write(&input, r#"{"times":[0,1],"values":[0,1e308]}"#).unwrap();
    let out = tmp("too-large.csv");
    let _ = std::fs::remove_file(&out);
    let want = "too-large.json: key `values`: axis `q0`, piece 0 (0 s to 1 s): the s^4 coefficient is inf: the \
                values are too large to represent in double precision";
    for with_out in [false, true] {
        let mut args = vec!["trajectory".as_ref(), input.as_os_str()];
        if with_out {
            args.extend(["--out".as_ref(), out.as_os_str()]);
        }
        let o = hauv(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "one line: {err}");
        assert!(lines[0].starts_with("error: ") && lines[0].ends_with(want), "{err}");
        assert!(o.stdout.is_empty(), "nothing on stdout: {}", String::from_utf8_lossy(&o.stdout));
        assert!(!out.exists() && !tmp("too-large.csv.tmp").exists(), "no output file");
    }
}

#[test]
fn solve_into_reuses_buffers_and_matches_solve() {
    let (t, y) = random_case(50, 0.1, true, 3);
    let mut ws = minsnap::Workspace::default();
    let mut out = minsnap::solve(&[0.0, 1.0], &[0.0, 1.0], &[]).unwrap();
    minsnap::solve_into(&t, &y, &[7], &mut ws, &mut out).unwrap();
    assert_eq!(out, minsnap::solve(&t, &y, &[7]).unwrap());
    let before = out.clone();
    assert!(minsnap::solve_into(&t, &y[..10], &[], &mut ws, &mut out).is_err());
    assert_eq!(out, before, "unchanged on error");
}

#[test]
fn strongly_nonuniform_times_still_match_literal_system() {
    // Short intervals next to long ones (neighbour ratio up to `ratio`). The error grows with the
    // ratio (measured 2.5e-11 at 10x, 3.9e-10 at 100x; see docs/guidance.md).
    for (ratio, tol) in [(10.0, 1e-10), (100.0, 1e-9)] {
        let mut rng = Rng(2024);
        let mut t = vec![0.0];
        for i in 1..25 {
            let h = if i % 3 == 0 { 1.0 } else { (1.0 + 4.0 * rng.next()) / ratio * 0.2 };
            t.push(t[i - 1] + h);
        }
        let y: Vec<f64> = (0..25).map(|_| rng.normal()).collect();
        let fast = minsnap::solve(&t, &y, &[]).unwrap();
        let lit = solve_paper(&t, &y, &[], Scaling::RowsByTk, Solver::Dense).unwrap();
        let r = rel_diff(&fast, &lit);
        println!("neighbour ratio up to {ratio}: {r:?}");
        assert!(r.iter().all(|e| *e < tol), "ratio {ratio}: {r:?}");
    }
}

// ---------- exact peaks (issue 11) ----------

/// Peak |d^k p / dt^k| (k = 1, 2, 3) of `p` sampled at `m + 1` evenly spaced points of every
/// piece (both ends included), with the time of each: the dense-sampling oracle.
fn dense_peaks(p: &PiecewisePoly, m: usize) -> [(f64, f64); 3] {
    let mut out = [(0.0f64, 0.0f64); 3];
    let t = p.times();
    for i in 0..p.pieces() {
        for j in 0..=m {
            let ti = t[i] + (t[i + 1] - t[i]) * j as f64 / m as f64;
            let d = p.eval_piece(i, ti);
            for k in 0..3 {
                if d[k + 1].abs() > out[k].0 {
                    out[k] = (d[k + 1].abs(), ti);
                }
            }
        }
    }
    out
}

/// Checks the exact peaks of `p` against the dense oracle: never below a sample (up to the tie
/// margin `peaks::TIE_RELATIVE` and rounding), and within `rtol` of the finest sampling.
fn check_against_oracle(p: &PiecewisePoly, m: usize, rtol: f64, what: &str) {
    let exact = peaks::poly_peaks(p).unwrap();
    let dense = dense_peaks(p, m);
    for (k, (e, (d, dt))) in [exact.vel, exact.acc, exact.jerk].iter().zip(dense).enumerate() {
        assert!(
            e.value >= d * (1.0 - peaks::TIE_RELATIVE - 1e-14),
            "{what}: order {}: exact {} < sampled {d} at {dt}",
            k + 1,
            e.value
        );
        assert!(e.value - d <= rtol * d.max(1e-300), "{what}: order {}: exact {} vs sampled {d}", k + 1, e.value);
        // the reported time holds the reported value
        let at = p.eval(e.time)[k + 1].abs();
        let left = p.locate(e.time).saturating_sub(1);
        let at_left = p.eval_piece(left, e.time)[k + 1].abs();
        assert!(
            (at - e.value).abs() <= 1e-12 * e.value || (at_left - e.value).abs() <= 1e-12 * e.value,
            "{what}: order {}: value {} at t = {} but p there gives {at}",
            k + 1,
            e.value,
            e.time
        );
    }
}

/// Random single pieces (random coefficients of mixed sizes, random start and duration), a
/// Chebyshev piece with the most extrema a septic can have, and random minimum-snap splines:
/// the exact peaks are never below a dense sampling and agree with 200 000 samples per piece to
/// 1e-9 relative.
#[test]
fn exact_peaks_match_a_dense_sampling() {
    let mut rng = Rng(11);
    for case in 0..200 {
        let mut c = [0.0; 8];
        for (j, cj) in c.iter_mut().enumerate() {
            *cj = rng.normal() * 10f64.powf(3.0 * rng.next() - 1.5) / (1.0 + j as f64);
        }
        let t0 = 100.0 * rng.normal();
        let h = 10f64.powf(4.0 * rng.next() - 2.0);
        let p = PiecewisePoly::new(vec![t0, t0 + h], vec![c]).unwrap();
        check_against_oracle(&p, 200_000, 1e-9, &format!("random piece {case}"));
    }
    // T7(2s - 1) = 64u^7 - 112u^5 + 56u^3 - 7u (u = 2s - 1), in powers of s: its derivatives
    // 1..4 have 6, 5, 4, 3 real roots in (0, 1), all found by the cascade
    let cheb_u = [0.0, -7.0, 0.0, 56.0, 0.0, -112.0, 0.0, 64.0];
    let mut c = [0.0; 8];
    for (k, &a) in cheb_u.iter().enumerate() {
        // (2s - 1)^k = sum_j C(k, j) 2^j s^j (-1)^(k - j)
        let mut binom = 1.0;
        for (j, cj) in c.iter_mut().enumerate().take(k + 1) {
            *cj += a * binom * 2f64.powi(j as i32) * if (k - j) % 2 == 0 { 1.0 } else { -1.0 };
            binom = binom * (k - j) as f64 / (j + 1) as f64;
        }
    }
    let p = PiecewisePoly::new(vec![0.0, 1.0], vec![c]).unwrap();
    check_against_oracle(&p, 200_000, 1e-9, "Chebyshev T7");
    for (seed, nonuniform) in [(1, false), (2, true), (3, true)] {
        let (t, y) = random_case(40, 0.1, nonuniform, seed);
        let p = minsnap::solve(&t, &y, &[5, 17]).unwrap();
        check_against_oracle(&p, 200_000, 1e-9, &format!("spline seed {seed}"));
    }
}

/// Closed form: `p(t) = t - (t - 1.3)^3 / 3` on `[0.4, 2]` has `v = 1 - (t - 1.3)^2`, whose
/// peak |v| = 1 is inside the piece at t = 1.3 (a root of `a = -2 (t - 1.3)`); |a| peaks at the
/// far end t = 0.4 (1.8) and the constant jerk -2 at the first time, 0.4.
#[test]
fn exact_peaks_of_a_cubic_with_a_known_extremum() {
    let (t0, h, ts) = (0.4, 1.6, 1.3);
    let d: f64 = t0 - ts;
    // p(t0 + h s) = t0 + h s - (d + h s)^3 / 3
    let c = [t0 - d.powi(3) / 3.0, h - d * d * h, -d * h * h, -h.powi(3) / 3.0, 0.0, 0.0, 0.0, 0.0];
    let p = PiecewisePoly::new(vec![t0, t0 + h], vec![c]).unwrap();
    let pk = peaks::poly_peaks(&p).unwrap();
    assert!((pk.vel.value - 1.0).abs() < 1e-14, "{pk:?}");
    assert!((pk.vel.time - ts).abs() < 1e-14, "{pk:?}");
    assert!((pk.acc.value - 1.8).abs() < 1e-13 && pk.acc.time == t0, "{pk:?}");
    assert!((pk.jerk.value - 2.0).abs() < 1e-13 && pk.jerk.time == t0, "{pk:?}");
    // the rest-to-rest septic 35s^4 - 84s^5 + 70s^6 - 20s^7 over 1 s: g'' = 420 u^2 (1 - 2s) with
    // u = s (1 - s) peaks where (1 - 2s)^2 = u, i.e. u = 1/5: s = (1 - 1/sqrt(5)) / 2, peak
    // 420 / 25 / sqrt(5); |v| = 140 u^3 peaks at s = 1/2 with 35/16
    let tr = Trajectory::from_columns(&[0.0, 1.0], &[vec![0.0, 1.0]], &[]).unwrap();
    let exact = peaks::peaks(&tr).unwrap()[0];
    let s_acc = (1.0 - 1.0 / 5f64.sqrt()) / 2.0;
    assert!((exact.acc.value - 16.8 / 5f64.sqrt()).abs() < 1e-13, "{exact:?}");
    // |a| is the same at s_acc and 1 - s_acc (accelerating, braking), up to the last bits: a tie,
    // the first is reported
    assert!((exact.acc.time - s_acc).abs() < 1e-14, "{exact:?}");
    assert!((exact.vel.value - 2.1875).abs() < 1e-14 && (exact.vel.time - 0.5).abs() < 1e-15, "{exact:?}");
    // a grid that misses s_acc reports less: the exact peak is what sampling cannot give
    let coarse = peaks::sampled_peaks(&tr, 0.3).unwrap()[0];
    assert!(coarse.acc.value < exact.acc.value - 1e-3, "{coarse:?}");
}

/// The pieces skipped by the bound cannot hide a peak: on a spline whose pieces grow in size
/// (every piece raises the peak: nothing can be skipped) and one whose largest piece comes
/// first (nearly everything is skipped), the exact peaks equal those of every piece computed
/// alone.
#[test]
fn pruned_peaks_equal_the_peaks_of_every_piece() {
    for growing in [true, false] {
        let n = 300;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
        let mut rng = Rng(7);
        let y: Vec<f64> = (0..n)
            .map(|i| {
                let amp = if growing { 1.0 + i as f64 } else { 1.0 + (n - i) as f64 };
                amp * rng.normal()
            })
            .collect();
        let p = minsnap::solve(&t, &y, &[]).unwrap();
        let all = peaks::poly_peaks(&p).unwrap();
        let mut best = [(0.0f64, 0.0f64); 3];
        for i in 0..p.pieces() {
            let one = PiecewisePoly::new(p.times()[i..i + 2].to_vec(), vec![p.coeffs()[i]]).unwrap();
            let pk = peaks::poly_peaks(&one).unwrap();
            for (k, q) in [pk.vel, pk.acc, pk.jerk].iter().enumerate() {
                if q.value > best[k].0 {
                    best[k] = (q.value, q.time);
                }
            }
        }
        for (k, q) in [all.vel, all.acc, all.jerk].iter().enumerate() {
            assert_eq!((q.value, q.time), best[k], "growing {growing}, order {}", k + 1);
        }
    }
}

/// `hauv trajectory` writes every number as `format!("{v}")` prints the library's own sample
/// (the fast formatter changes no byte), and parses values straight into columns: a two-axis
/// file with query times, integers and non-integers.
#[test]
fn cli_csv_is_the_library_sample_printed_in_shortest_form() {
    let dir = scratch();
    let input = dir.path().join("w.json");
    let (t, y) = random_case(30, 0.37, true, 5);
    let rows: Vec<String> = y.iter().enumerate().map(|(i, v)| format!("[{v}, {}]", i as i64 - 7)).collect();
    let q: Vec<String> = (0..500).map(|k| format!("{}", t[29] * k as f64 / 499.0)).collect();
    let times: Vec<String> = t.iter().map(|x| format!("{x}")).collect();
    std::fs::write(
        &input,
        format!(
            r#"{{"times": [{}], "values": [{}], "rest_at": [{}], "query_times": [{}]}}"#,
            times.join(", "),
            rows.join(", "),
            times[9],
            q.join(", ")
        ),
    )
    .unwrap();
    let o = hauv(&["trajectory".as_ref(), input.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = String::from_utf8(o.stdout).unwrap();
    let cols: Vec<Vec<f64>> = vec![y.clone(), (0..30).map(|i| (i - 7) as f64).collect()];
    let tr = Trajectory::from_columns(&t, &cols, &[t[9]]).unwrap();
    let mut s = tr.sampler();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,q0,q0_v,q0_a,q0_j,q0_s,q1,q1_v,q1_a,q1_j,q1_s"));
    let mut n = 0;
    for (line, qt) in lines.zip(&q) {
        let tq: f64 = qt.parse().unwrap();
        let mut want = vec![format!("{tq}")];
        for a in 0..2 {
            let d = s.eval_axis(a, tq);
            want.extend(d[..5].iter().map(|v| format!("{v}")));
        }
        assert_eq!(line, want.join(","));
        n += 1;
    }
    assert_eq!(n, 500);
}

/// The typed parser names the key at fault, as the former `serde_json::Value` walk did, and
/// refuses what it used to take silently (a key given twice).
#[test]
fn cli_typed_parser_names_the_key_at_fault() {
    let dir = scratch();
    let cases = [
        (
            r#"{"times": [0, 1, 2], "values": [[1, 2], [3, "x"], [5, 6]]}"#,
            "key `values[1][1]`: must be a number, got \"x\"",
        ),
        (
            r#"{"times": [0, 1, 2], "values": [1, [2], 3]}"#,
            "key `values[1]`: must be a number like values[0], got a list",
        ),
        (r#"{"times": [0, 1, 2], "values": [[1], 2, [3]]}"#, "key `values[1]`: must be a list of numbers"),
        (
            r#"{"times": [0, 1, 2], "values": [[1, 2], [3], [5, 6]]}"#,
            "key `values[1]`: values[1] has 1 axes, expected 2",
        ),
        (r#"{"times": [0, 1], "values": [1, 2], "names": ["a", 3]}"#, "key `names[1]`: must be a string, got 3"),
        (r#"{"times": [0, 1], "values": [1, 2], "times": [0, 1]}"#, "key `times`: is given twice"),
        (r#"{"times": 5, "values": [1, 2]}"#, "key `times`: must be a list of numbers"),
        (r#"{"values": [1, 2]}"#, "key `times`: missing"),
        (r#"[1, 2]"#, "top level must be a JSON object"),
        (r#"{"times": [0, 1], "values": [1, 2]} x"#, "invalid JSON"),
        (r#"{"times": [0, 1], "values": [1, 2], "query_times": []}"#, "key `query_times`: is empty"),
    ];
    for (i, (json, want)) in cases.iter().enumerate() {
        let input = dir.path().join(format!("p{i}.json"));
        std::fs::write(&input, json).unwrap();
        let o = hauv(&["trajectory".as_ref(), input.as_os_str()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "case {i}: {err}");
        assert!(err.starts_with("error: ") && err.contains(&format!("p{i}.json")), "case {i}: {err}");
        assert!(err.contains(want), "case {i}: expected `{want}` in: {err}");
        assert!(o.stdout.is_empty(), "case {i}: nothing on stdout");
    }
}
