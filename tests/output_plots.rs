//! Plots and report: every figure renders in both formats from a synthetic closed-loop run laid
//! out by the typed column layout, constant and non-finite values are tolerated, a spec that
//! does not match the series is refused, and the report is one self-contained, escaped HTML file.

use hauv::app::{RunOptions, RunSummary, run_scenario};
use hauv::base::dof::Axis;
use hauv::base::math::{Matrix6, Vector3};
use hauv::fleet::Rating;
use hauv::model::dynamics::BodyModel;
use hauv::model::hydrodynamics::Hydrodynamics;
use hauv::output::plots::{Figure, PlotSpec, PlotThruster, PlotVehicle, render_all};
use hauv::output::report::{ReportInput, render_report};
use hauv::output::{ColumnLayout, TimeSeries};
use hauv::record::NoRecorder;
use hauv::scenario::param::{ParamRecord, Provenance, Status};

const VEHICLES: [&str; 2] = ["V1", "V2"];
const THRUSTERS: [(&str, f64); 5] =
    [("lat", 30.0), ("vert_a", 40.0), ("vert_b", 40.0), ("axial_port", 60.0), ("axial_stbd", 60.0)];
const ARMS: [&str; 2] = ["arm1", "arm2"];

fn layout() -> ColumnLayout {
    ColumnLayout {
        closed_loop: true,
        thrusters: VEHICLES.iter().flat_map(|v| THRUSTERS.iter().map(move |(t, _)| format!("{v}.{t}"))).collect(),
        vehicles: VEHICLES.iter().map(|v| v.to_string()).collect(),
        connections: ARMS.iter().map(|a| a.to_string()).collect(),
    }
}

fn spec() -> PlotSpec {
    PlotSpec {
        title: "synthetic run".into(),
        vehicles: VEHICLES
            .iter()
            .enumerate()
            .map(|(k, v)| PlotVehicle {
                name: v.to_string(),
                thrusters: THRUSTERS
                    .iter()
                    .enumerate()
                    .map(|(j, (n, lim))| PlotThruster {
                        index: k * THRUSTERS.len() + j,
                        label: n.to_string(),
                        min: -lim,
                        max: *lim,
                    })
                    .collect(),
            })
            .collect(),
        ratings: ARMS.iter().map(|_| Rating { force: Some(400.0), moment: Some(80.0) }).collect(),
        tolerance: Some(0.05),
    }
}

/// A plausible closed-loop run: smooth desired motion, a decaying error with an excursion out of
/// the band in z, two vehicles 1.5 m either side of the payload, 10 thrusters, 2 arms.
fn synthetic(rows: usize) -> TimeSeries {
    let l = layout();
    let mut ts = TimeSeries::new(l.clone(), rows);
    let t_end = 300.0;
    for i in 0..rows {
        let mut row = vec![0.0; l.width()];
        let t = t_end * i as f64 / (rows.max(2) - 1) as f64;
        let s = (t / t_end).clamp(0.0, 1.0);
        let smooth = s * s * (3.0 - 2.0 * s);
        let d = [20.0 * smooth, 5.0 * smooth, 2.0 + 4.0 * smooth, 1.5 * smooth];
        let decay = (-t / 20.0).exp();
        let bump =
            if (140.0..160.0).contains(&t) { 0.8 * ((t - 140.0) / 20.0 * std::f64::consts::PI).sin() } else { 0.0 };
        let e = [0.8 * decay + 0.02 * (t * 0.7).sin(), -0.3 * decay, 0.5 * decay + bump, 0.05 * decay];
        let (x, y, z, psi) = (d[0] - e[0], d[1] - e[1], d[2] - e[2], d[3] - e[3]);
        let phi = 0.02 * (t * 0.5).sin() * decay;
        let theta = 0.03 * (t * 0.3).cos() * decay;
        let tol = [if t < 150.0 { 1.0 } else { 0.5 }, 0.25, 0.2, 0.075];
        row[ColumnLayout::T] = t;
        for (k, v) in [x, y, z, phi, theta, psi, 0.1].iter().enumerate() {
            row[l.state(k)] = *v;
        }
        for a in Axis::ALL {
            row[l.desired(a).unwrap()] = d[a.index()];
            row[l.error(a).unwrap()] = e[a.index()];
            row[l.band(a).unwrap()] = tol[a.index()];
        }
        for (k, v) in [100.0 * e[0], 100.0 * e[1], 100.0 * e[2], 0.0, 0.0, 50.0 * e[3]].iter().enumerate() {
            row[l.tau(k)] = *v;
        }
        for (k, side) in [1.0_f64, -1.0].iter().enumerate() {
            for (j, (_, lim)) in THRUSTERS.iter().enumerate() {
                row[l.thruster(k * THRUSTERS.len() + j)] =
                    lim * (0.9 * decay + 0.1) * ((t * 0.05 * (j + 1) as f64) + k as f64).sin();
            }
            let off = 1.5 * side;
            for (f, v) in [x - off * psi.sin(), y + off * psi.cos(), z, phi, theta, psi].iter().enumerate() {
                row[l.vehicle(k, f)] = *v;
            }
        }
        for k in 0..ARMS.len() {
            let g = 1.0 + 0.2 * k as f64;
            let w = [
                150.0 * g * decay + 20.0,
                30.0 * (t * 0.1).sin(),
                -200.0 * g,
                10.0 * decay,
                25.0 * g,
                5.0 * (t * 0.2).cos(),
            ];
            for (c, v) in w.iter().enumerate() {
                row[l.connection(k, c)] = *v;
                // the vehicle-side joint: the same force, a larger moment
                row[l.connection(k, 6 + c)] = if c < 3 { *v } else { 1.5 * v };
            }
        }
        ts.push(&row).unwrap();
    }
    ts
}

/// Width and height from the IHDR chunk, after checking the PNG signature.
fn png_size(png: &[u8]) -> (u32, u32) {
    assert!(png.len() > 33, "PNG too short");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&png[12..16], b"IHDR", "first chunk is IHDR");
    let w = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
    let h = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
    (w, h)
}

/// The `width`/`height` attributes of the root `<svg>` element.
fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[svg.find("<svg").expect("svg element")..];
    let head = &head[..head.find('>').unwrap()];
    let attr = |a: &str| -> u32 {
        let i = head.find(&format!("{a}=\"")).unwrap() + a.len() + 2;
        head[i..].split('"').next().unwrap().parse().unwrap()
    };
    (attr("width"), attr("height"))
}

/// `true` when some `<text ...>` element's content contains `needle`.
fn has_text(svg: &str, needle: &str) -> bool {
    svg.split("<text").skip(1).any(|chunk| {
        let Some(open_end) = chunk.find('>') else { return false };
        let content = &chunk[open_end + 1..chunk.find("</text>").unwrap_or(chunk.len())];
        content.contains(needle)
    })
}

fn figure<'a>(figs: &'a [Figure], name: &str) -> &'a Figure {
    figs.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("figure {name} missing"))
}

#[test]
fn all_figures_render_with_labels_and_legends() {
    let ts = synthetic(3001);
    let figs = render_all(&ts, &spec()).expect("render");
    let names: Vec<&str> = figs.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["tracking", "tracking_error", "attitude", "thrusters", "connections", "path"]);
    let expect: [(&str, &[&str]); 6] = [
        (
            "tracking",
            &[
                "Trajectory tracking",
                "x (north) [m]",
                "z (depth, down) [m]",
                "psi (yaw) [deg]",
                "t [s]",
                "x_d desired",
                "x actual",
                "V1.x",
                "V2.z",
                "combined body",
            ],
        ),
        (
            "tracking_error",
            &["Tracking error", "e_x [m]", "e_psi [deg]", "allowed band", "OUTSIDE band", "inside band throughout"],
        ),
        ("attitude", &["roll and pitch", "phi (roll) [deg]", "theta (pitch) [deg]", "combined body", "V2.theta"]),
        (
            "thrusters",
            &["Vehicle V1: thruster forces", "Vehicle V2", "thrust [N]", "axial_port [-60, 60] N", "vert_a", "limits"],
        ),
        (
            "connections",
            &[
                "arm1: force",
                "arm2: moment",
                "force [N]",
                "moment [N m]",
                "|F|",
                "Fx",
                "Mz",
                "rating 400 N",
                "% of rating",
            ],
        ),
        (
            "path",
            &[
                "Side view",
                "Top view (north up, east right)",
                "x (north) [m]",
                "y (east) [m]",
                "z (depth, positive down) [m]",
                "desired",
                "combined body",
                "V1",
            ],
        ),
    ];
    for (name, texts) in expect {
        let f = figure(&figs, name);
        assert!(f.svg.len() > 10_000, "{name}: SVG only {} bytes", f.svg.len());
        assert!(f.svg.contains("<path") || f.svg.contains("<polyline"), "{name}: no lines");
        assert!(!f.svg.contains("NaN"), "{name}: NaN in SVG");
        assert!(has_text(&f.svg, "synthetic run"), "{name}: run title missing");
        for t in texts {
            assert!(has_text(&f.svg, t), "{name}: no <text> containing {t:?}");
        }
        assert_eq!(png_size(&f.png), svg_size(&f.svg), "{name}: PNG and SVG sizes differ");
        assert!(f.png.len() > 5_000, "{name}: PNG only {} bytes", f.png.len());
        assert!(!f.title.is_empty());
    }
    assert!(figure(&figs, "tracking_error").svg.contains("<polygon"), "band not shaded");
}

#[test]
fn a_spec_that_does_not_match_the_series_is_refused() {
    let ts = synthetic(50);
    let mut wrong = spec();
    wrong.vehicles.pop();
    let e = render_all(&ts, &wrong).unwrap_err().to_string();
    assert!(e.contains("1 vehicles, 5 thrusters") && e.contains("records 2, 10 and 2"), "{e}");
    let mut wrong = spec();
    wrong.ratings.pop();
    assert!(render_all(&ts, &wrong).is_err());
    // an empty series draws nothing
    assert!(render_all(&TimeSeries::new(layout(), 0), &spec()).expect("render").is_empty());
}

#[test]
fn constant_and_nonfinite_columns_give_finite_axes() {
    let full = synthetic(200);
    let l = layout();
    let mut ts = TimeSeries::new(l.clone(), 200);
    let zi = l.state(2);
    let xi = l.thruster(0);
    let ei = l.error(Axis::Y).unwrap();
    for i in 0..full.len() {
        let mut r = full.row(i).to_vec();
        r[zi] = 3.0;
        r[ei] = 0.0;
        r[xi] = if i % 7 == 0 { f64::NAN } else { 0.0 };
        ts.push(&r).unwrap();
    }
    let figs = render_all(&ts, &spec()).expect("render");
    for f in &figs {
        assert!(!f.svg.contains("NaN") && !f.svg.contains("inf"), "{}: non-finite coordinate in SVG", f.name);
    }
    // Extreme magnitudes and infinities must not panic either.
    let mut wild = TimeSeries::new(l.clone(), 200);
    let vi = l.thruster(THRUSTERS.len());
    let pi = l.state(5);
    for i in 0..full.len() {
        let mut r = full.row(i).to_vec();
        r[vi] = if i % 2 == 0 { 1e300 } else { -1e300 };
        r[pi] = if i == 3 { f64::INFINITY } else { 10.0 * i as f64 };
        wild.push(&r).unwrap();
    }
    assert!(render_all(&wild, &spec()).is_ok());
    // a single row
    let mut one = TimeSeries::new(l, 1);
    one.push(full.row(0)).unwrap();
    for f in render_all(&one, &spec()).expect("render") {
        assert!(!f.svg.contains("NaN"), "{}: NaN with one row", f.name);
    }
}

fn body() -> BodyModel {
    let m_rb = Matrix6::from_diagonal(&hauv::base::math::Vector6::new(460.0, 460.0, 460.0, 50.0, 120.0, 120.0));
    let hydro = Hydrodynamics::from_sname_diagonal(
        [-50.0, -300.0, -300.0, -5.0, -60.0, -60.0],
        [-30.0, -200.0, -200.0, -20.0, -100.0, -100.0],
        [-40.0, -400.0, -400.0, -10.0, -150.0, -150.0],
    );
    BodyModel::new(460.0, m_rb, hydro, 4512.6, 4520.0, Vector3::new(0.0, 0.0, 0.05), Vector3::zeros()).unwrap()
}

/// The summary of a real run of the built-in paper mission, with the x band tightened so that
/// one requirement fails.
fn paper_summary() -> RunSummary {
    let mut s = hauv::scenario::builtin_default().unwrap();
    if let hauv::scenario::Control::ClosedLoop(c) = &mut s.control {
        c.tolerance = 0.001;
    }
    run_scenario(&s, &RunOptions::default(), &mut NoRecorder).unwrap()
}

#[test]
fn report_is_self_contained_and_escaped() {
    let figs = render_all(&synthetic(300), &spec()).expect("render");
    let summary = paper_summary();
    let params = vec![
        ParamRecord {
            key: "vehicle_models.minerva.mass".into(),
            value: "460.0".into(),
            provenance: Provenance {
                unit: Some("kg".into()),
                status: Some(Status::Found),
                source: Some("Mo (2015) <table 3.1> & notes".into()),
                note: None,
            },
        },
        ParamRecord { key: "payload.length".into(), value: "2.0".into(), provenance: Provenance::default() },
    ];
    let b = body();
    let input = ReportInput {
        title: "hauv run: <script>alert(1)</script>",
        scenario_name: "<script>alert('x')</script>",
        scenario_description: "two vehicles & one \"payload\"",
        scenario_source: "scenarios/default.toml",
        scenario_text: "name = \"<b>\"\n[payload]\nmass = 100.0\n",
        summary: &summary,
        figures: &figs,
        params: &params,
        body: Some(&b),
    };
    let html = render_report(&input);
    if let Ok(dir) = std::env::var("HAUV_DUMP_REPORT") {
        std::fs::write(std::path::Path::new(&dir).join("report.html"), &html).unwrap();
    }
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    for f in &figs {
        assert!(html.contains(&f.svg), "figure {} not inlined", f.name);
    }
    assert!(html.contains("<tbody id=\"req-connection_intact\">\n<tr class=\"req-head pass\">"));
    assert!(html.contains("<tbody id=\"req-tracking_within_tolerance\">\n<tr class=\"req-head fail\">"));
    assert!(html.contains("Tracking within &plusmn;0.1% of travel"));
    assert!(html.contains("3 of 4 requirements pass, 1 fail"), "verdict line");
    assert!(html.contains("<tbody id=\"req-submerged\">\n<tr class=\"req-head pass\">"), "clearance row");
    assert!(html.contains("<mark class=\"decisive\">"), "the failing requirement marks its decisive value");
    assert!(
        html.contains("arm1 utilisation")
            && html.contains("<table id=\"thrusters\">")
            && html.contains("V1.lat")
            && html.contains("<th scope=\"col\">saturated</th>")
    );
    // escaping
    assert!(!html.contains("<script"), "unescaped script tag");
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"));
    assert!(html.contains("Mo (2015) &lt;table 3.1&gt; &amp; notes"));
    assert!(html.contains("two vehicles &amp; one &quot;payload&quot;"));
    assert!(html.contains("name = &quot;&lt;b&gt;&quot;"));
    // body parameters and matrices
    assert!(html.contains("vehicle_models.minerva.mass") && html.contains("found") && html.contains("(not stated)"));
    for m in ["M_RB", "M_A", "D_L", "D_Q", "centre of gravity", "buoyancy B"] {
        assert!(html.contains(m), "{m} missing");
    }
    assert!(html.contains("<td class=\"num\">300</td>"), "M_A diagonal (Y_vdot = -300 -> 300) missing");
    assert!(html.contains("<td class=\"num\">460 kg</td>"), "mass missing");
    // no remote resources, no scripts
    let lower = html.to_ascii_lowercase();
    for attr in ["src=", "href="] {
        for q in ['"', '\''] {
            for scheme in ["http://", "https://", "//"] {
                assert!(!lower.contains(&format!("{attr}{q}{scheme}")), "remote {attr}{scheme}");
            }
        }
    }
    assert!(!lower.contains("@import") && !lower.contains("url("));
}

#[test]
fn report_without_requirements_or_body() {
    let s = hauv::scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/open-loop-explicit.toml"),
    )
    .unwrap();
    let summary = run_scenario(&s, &RunOptions::default(), &mut NoRecorder).unwrap();
    let input = ReportInput {
        title: "t",
        scenario_name: "n",
        scenario_description: "",
        scenario_source: "<built-in>",
        scenario_text: "",
        summary: &summary,
        figures: &[],
        params: &[],
        body: None,
    };
    let html = render_report(&input);
    assert!(html.contains("No requirements evaluated") && html.contains("&lt;built-in&gt;"));
}

/// Dumps every figure to `$TMPDIR/hauv-plots/` for looking at, and prints the render time.
#[test]
#[ignore]
fn dump_figures_for_inspection() {
    let ts = synthetic(3001);
    let start = std::time::Instant::now();
    let figs = render_all(&ts, &spec()).expect("render");
    eprintln!("render_all, 3001 rows, 6 figures SVG+PNG: {:?}", start.elapsed());
    let dir = std::env::temp_dir().join("hauv-plots");
    std::fs::create_dir_all(&dir).unwrap();
    for f in &figs {
        std::fs::write(dir.join(format!("{}.png", f.name)), &f.png).unwrap();
        std::fs::write(dir.join(format!("{}.svg", f.name)), &f.svg).unwrap();
    }
    let summary = paper_summary();
    let b = body();
    let start = std::time::Instant::now();
    let html = render_report(&ReportInput {
        title: "synthetic run",
        scenario_name: "synthetic",
        scenario_description: "",
        scenario_source: "<synthetic>",
        scenario_text: "",
        summary: &summary,
        figures: &figs,
        params: &[],
        body: Some(&b),
    });
    eprintln!("render_report: {:?}, {} bytes", start.elapsed(), html.len());
    std::fs::write(dir.join("report.html"), html).unwrap();
}
