//! Every case of the independent minimum-snap oracle (`../shared/validation/minsnap_cases.json`,
//! scipy `make_interp_spline(k=7)` with clamped ends), derivatives 0..4 to 1e-8 relative to each
//! derivative's maximum. A verbatim subset lives in `tests/data/` so the test runs without it.

use std::path::Path;

use hauv::guidance::Trajectory;
use hauv::guidance::mission::{MissionConfig, Reading, WaypointConfig};
use serde_json::Value;

const RTOL: f64 = 1e-8;

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

/// Rows of values: a 1-D list becomes rows of length 1.
fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|r| if r.is_number() { vec![r.as_f64().unwrap()] } else { nums(r) })
        .collect()
}

/// Builds the trajectory a case describes: `(times, values, rest_at)` directly, or the
/// `waypoints_from` linear samples through the mission constructor (paper_linear_samples).
fn build(case: &Value) -> (Trajectory, usize) {
    let rest_at = case.get("rest_at").map(nums).unwrap_or_default();
    if let Some(wf) = case.get("waypoints_from") {
        assert_eq!(wf["kind"], "linear_samples");
        let knot_t = nums(&wf["knot_times"]);
        let knot_v = rows(&wf["knot_values"]);
        let n = wf["samples_per_segment"].as_u64().unwrap() as usize;
        let d = knot_v[0].len();
        let start = [knot_v[0][0], knot_v[0][1], knot_v[0][2], 0.0];
        let waypoints = (1..knot_t.len())
            .map(|i| WaypointConfig {
                duration: None,
                time: Some(knot_t[i]),
                position: [knot_v[i][0], knot_v[i][1], knot_v[i][2]],
                psi: None,
                // a stop exactly where the oracle has rest_at
                stop: Some(rest_at.contains(&knot_t[i])),
            })
            .collect();
        let cfg = MissionConfig {
            reading: Reading::PaperLinearSamples,
            start,
            start_time: knot_t[0],
            samples_per_segment: n,
            waypoints,
        };
        let m = cfg.build().expect("mission builds");
        assert_eq!(m.trajectory().times().len(), (knot_t.len() - 1) * (n - 1) + 1);
        (m.trajectory().clone(), d)
    } else {
        let times = nums(&case["times"]);
        let values = rows(&case["values"]);
        let d = values[0].len();
        (Trajectory::new(&times, &values, &rest_at).expect("trajectory builds"), d)
    }
}

/// Returns the worst relative error over derivatives 0..4 and axes.
fn check_case(case: &Value) -> f64 {
    let name = case["name"].as_str().unwrap();
    let (traj, d) = build(case);
    let q = nums(&case["expected"]["query_times"]);
    let mut worst: f64 = 0.0;
    for k in 0..5 {
        let exp = rows(&case["expected"]["derivatives"][k.to_string()]);
        assert_eq!(exp.len(), q.len());
        let scale = exp.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
        for (i, &t) in q.iter().enumerate() {
            for (a, &want) in exp[i].iter().enumerate().take(d) {
                let got = traj.eval_axis(a, t)[k];
                let rel = (got - want).abs() / scale;
                assert!(
                    rel <= RTOL,
                    "{name}: derivative {k} axis {a} at t = {t}: got {got}, expected {want} (rel {rel:.3e})"
                );
                worst = worst.max(rel);
            }
        }
    }
    println!("{name}: worst relative error {worst:.2e}");
    worst
}

fn run_file(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).expect("read cases");
    let doc: Value = serde_json::from_str(&text).expect("parse cases");
    let cases = doc["cases"].as_array().expect("cases");
    for c in cases {
        check_case(c);
    }
    cases.len()
}

#[test]
fn oracle_subset_in_repo() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/minsnap_subset.json");
    assert_eq!(run_file(&p), 2);
}

#[test]
fn oracle_all_shared_cases() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/validation/minsnap_cases.json");
    if !p.exists() {
        println!("note: {} not found; skipping the full oracle (the subset test still runs)", p.display());
        return;
    }
    assert_eq!(run_file(&p), 5);
}

#[test]
fn oracle_detects_a_wrong_answer() {
    // The comparison must be able to fail: perturb one expected value by 1e-6 relative.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/minsnap_subset.json");
    let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let case = &mut doc["cases"][0];
    let v = case["expected"]["derivatives"]["1"][10].as_f64().unwrap();
    case["expected"]["derivatives"]["1"][10] = Value::from(v * (1.0 + 1e-6));
    let case = case.clone();
    let r = std::panic::catch_unwind(move || check_case(&case));
    assert!(r.is_err(), "a perturbed oracle value must be rejected");
}
