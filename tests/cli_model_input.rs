//! Bad input to the model-level CLI (`hauv run`, `hauv body`): every case exits non-zero with
//! one message naming the file, the key and the reason, and never panics (exit status 101).

const BASE: &str = include_str!("../scenarios/open-loop-explicit.toml");

#[path = "common/cli.rs"]
mod cli;
use cli::{hauv, tmp};

/// Write `text` as a scenario, run `hauv body` on it, expect failure mentioning every `needle`.
fn expect_refused(tag: &str, text: &str, needles: &[&str]) {
    let d = tmp(tag);
    let f = d.join("bad.toml");
    std::fs::write(&f, text).unwrap();
    for cmd in ["body", "run"] {
        let (code, _, err) = hauv(
            &[cmd, f.to_str().unwrap(), "--out", d.join("out").to_str().unwrap()][..if cmd == "body" { 2 } else { 4 }],
            &d,
        );
        assert_ne!(code, 0, "{tag}: `{cmd}` accepted bad input");
        assert_ne!(code, 101, "{tag}: `{cmd}` panicked: {err}");
        assert!(err.contains("bad.toml"), "{tag}: message does not name the file: {err}");
        for n in needles {
            assert!(err.contains(n), "{tag}: message lacks `{n}`: {err}");
        }
        assert_eq!(err.trim().lines().count(), 1, "{tag}: expected one message line, got: {err}");
        assert!(!d.join("out").exists(), "{tag}: partial output left behind");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn unknown_key_is_refused() {
    let t = BASE.replace("dt = 0.01", "dt = 0.01\ndtt = 0.02");
    expect_refused("unknown", &t, &["dtt", "unknown field"]);
}

#[test]
fn unknown_key_in_body_is_refused() {
    let t = BASE.replace("buoyancy = 10281.4", "buoyancy = 10281.4\nbouyancy = 1.0");
    expect_refused("unknown-body", &t, &["bouyancy"]);
}

#[test]
fn wrong_type_is_refused() {
    let t = BASE.replace("duration = 10.0", "duration = \"ten\"");
    expect_refused("type", &t, &["duration", ":6:", "expected f64"]);
}

#[test]
fn missing_required_key_is_refused() {
    let t = BASE.replace("buoyancy = 10281.4       # N\n", "");
    expect_refused("missing", &t, &["buoyancy", "missing"]);
}

#[test]
fn nan_and_infinity_are_refused() {
    expect_refused("nan", &BASE.replace("mass = 1058.0", "mass = nan"), &["body.mass", "finite"]);
    expect_refused(
        "inf",
        &BASE.replace("r_bb = [0.0, 0.0, -0.238]", "r_bb = [0.0, inf, -0.238]"),
        &["body.r_bb", "finite"],
    );
}

#[test]
fn negative_or_zero_mass_is_refused() {
    expect_refused("negmass", &BASE.replace("mass = 1058.0", "mass = -1058.0"), &["body.mass", "positive"]);
    expect_refused("zeromass", &BASE.replace("mass = 1058.0", "mass = 0.0"), &["body.mass", "positive"]);
}

#[test]
fn inertia_violating_triangle_inequality_is_refused() {
    let t = BASE.replace("inertia = [105.3, 2341.0, 2343.0]", "inertia = [105.3, 2341.0, 5000.0]");
    expect_refused("triangle", &t, &["body.inertia", "triangle inequality"]);
}

#[test]
fn positive_sname_derivative_is_refused_as_sign_slip() {
    let t = BASE.replace("added_mass = [-644.0", "added_mass = [644.0");
    expect_refused("sign", &t, &["body.added_mass[0]", "negative"]);
}

#[test]
fn non_positive_definite_mass_matrix_is_refused() {
    let rows: Vec<String> = (0..6)
        .map(|i| {
            let r: Vec<String> = (0..6)
                .map(|j| {
                    if i == j {
                        "-10.0".to_string()
                    } else if (i, j) == (0, 4) || (i, j) == (4, 0) {
                        "-5000.0".to_string()
                    } else {
                        "0.0".to_string()
                    }
                })
                .collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    let t = BASE.replace(
        "added_mass = [-644.0, -669.0, -717.0, -118.0, -1626.0, -1512.0]",
        &format!("added_mass_matrix = [{}]", rows.join(", ")),
    );
    expect_refused("notpd", &t, &["body", "not positive definite"]);
}

#[test]
fn toml_syntax_error_names_the_line() {
    let t = BASE.replace("dt = 0.01", "dt = = 0.01");
    expect_refused("syntax", &t, &[":7:"]);
}

#[test]
fn missing_scenario_file_is_refused() {
    let d = tmp("nofile");
    let (code, _, err) = hauv(&["run", "does-not-exist.toml"], &d);
    assert_eq!(code, 1);
    assert!(err.contains("does-not-exist.toml") && err.contains("cannot read"), "{err}");
}

#[test]
fn missing_parameter_file_names_the_key() {
    let d = tmp("noparams");
    let f = d.join("bad.toml");
    std::fs::write(
        &f,
        "[simulation]\nduration = 1.0\n[body]\nkind = \"composed\"\nfile = \"nope.toml\"\n[control]\nmode = \"open_loop\"\ntau = [0,0,0,0,0,0]\n",
    )
    .unwrap();
    let (code, _, err) = hauv(&["body", f.to_str().unwrap()], &d);
    assert_eq!(code, 1);
    assert!(err.contains("bad.toml") && err.contains("body.file") && err.contains("nope.toml"), "{err}");
}

#[test]
fn euler_singularity_stops_with_time_and_state() {
    // No restoring moment, a strong pitch moment: theta passes 90 deg within the run.
    let t = BASE
        .replace("r_bb = [0.0, 0.0, -0.238]", "r_bb = [0.0, 0.0, 0.0]")
        .replace("tau = [100.0, 0, 0, 0, 0, 0]", "tau = [0, 0, 0, 0, 20000.0, 0]");
    let d = tmp("gimbal");
    let f = d.join("gimbal.toml");
    std::fs::write(&f, t).unwrap();
    let out = d.join("out");
    let (code, _, err) = hauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()], &d);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("singular") && err.contains("t = ") && err.contains("theta"), "{err}");
    assert!(!out.join("timeseries.csv").exists());
}

#[test]
fn run_writes_results_and_refuses_to_overwrite() {
    let d = tmp("run");
    let f = d.join("ok.toml");
    std::fs::write(&f, BASE).unwrap();
    let out = d.join("res");
    let (code, _, err) = hauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()], &d);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,x,y,z,phi,theta,psi,u,v,w,p,q,r"), "{header}");
    assert_eq!(csv.lines().count(), 1 + 1001);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // Terminal surge speed under 100 N: 63 u + 658 u^2 = 100 -> u = 0.3450; after 10 s it is close.
    let u = summary["final"]["u"].as_f64().unwrap();
    assert!(u > 0.30 && u < 0.345, "u = {u}");
    let (code, _, err) = hauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()], &d);
    assert_eq!(code, 1);
    assert!(err.contains("not empty") && err.contains("--force"), "{err}");
    let (code, _, _) = hauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force"], &d);
    assert_eq!(code, 0);
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn body_json_has_the_documented_keys() {
    let d = tmp("bodyjson");
    let (code, out, err) = hauv(&["body", "--json"], &d);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in ["mass", "weight", "buoyancy", "r_bg", "r_bb", "M_RB", "M_A", "D_L", "D_Q"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["M_A"].as_array().unwrap().len(), 6);
    assert!(v["D_Q"][4][4].as_f64().unwrap() > 4700.0, "positive-damping sign");
}
