//! Plots and report: every figure renders in both formats from a synthetic closed-loop run laid
//! out by the typed column layout, constant and non-finite values are tolerated, a spec that
//! does not match the series is refused, and the report is one self-contained, escaped HTML file.

use hauv::app::{RunOptions, RunSummary, run_scenario};
use hauv::base::dof::Axis;
use hauv::base::math::{Matrix6, Vector3};
use hauv::fleet::Rating;
use hauv::model::dynamics::BodyModel;
use hauv::model::hydrodynamics::Hydrodynamics;
use hauv::output::plots::{
    Figure, FormationPart, FormationRole, FormationShape, PlotEvent, PlotSpec, PlotThruster, PlotVehicle, render_all,
};
use hauv::output::report::{ReportInput, render_report};
use hauv::output::{ColumnLayout, TimeSeries};
use hauv::record::NoRecorder;
use hauv::scenario::param::{Provenance, Status};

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
        navigation: false,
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
                mount_rpy_deg: [0.0, 0.0, if k == 0 { 180.0 } else { 0.0 }],
            })
            .collect(),
        ratings: ARMS.iter().map(|_| Rating { force: Some(400.0), moment: Some(80.0) }).collect(),
        tolerance: Some(0.05),
        events: Vec::new(),
        formation: Vec::new(),
        water: None,
        navigation: None,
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
            &[
                "Tracking error",
                "e_x [m]",
                "e_psi [deg]",
                "band ±tol_x = ±0.5 to 1 m",
                "band ±tol_z = ±0.2 m",
                "OUTSIDE band",
                "inside band throughout",
            ],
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
    let mut params = hauv::scenario::param::ParamLog::default();
    params.push(
        "vehicle_models.minerva.mass",
        "460.0".into(),
        Some(Provenance {
            unit: Some("kg".into()),
            status: Some(Status::Found),
            source: Some("Mo (2015) <table 3.1> & notes".into()),
            note: None,
        }),
    );
    params.push("payload.length", "2.0".into(), None);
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
        params: &hauv::scenario::param::ParamLog::default(),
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
        params: &hauv::scenario::param::ParamLog::default(),
        body: Some(&b),
    });
    eprintln!("render_report: {:?}, {} bytes", start.elapsed(), html.len());
    std::fs::write(dir.join("report.html"), html).unwrap();
}

/// Renders the figures of a real scenario run: `HAUV_PLOT_SCENARIO` (default
/// `scenarios/paper-trajectory.toml`), prints the time of `render_all` (best of 3) and, when
/// `HAUV_PLOT_DIR` is set, writes the PNG and SVG files there.
#[test]
#[ignore]
fn render_time_of_a_scenario_run() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = std::env::var("HAUV_PLOT_SCENARIO").unwrap_or_else(|_| "scenarios/paper-trajectory.toml".into());
    let s = hauv::scenario::load(&root.join(&file)).unwrap();
    let mut ts = TimeSeries::new(ColumnLayout::for_scenario(&s), s.steps() + 1);
    run_scenario(&s, &RunOptions::default(), &mut ts).unwrap();
    let spec = PlotSpec::for_scenario(&s);
    let mut best = f64::INFINITY;
    let mut figs = Vec::new();
    for _ in 0..3 {
        let start = std::time::Instant::now();
        figs = render_all(&ts, &spec).expect("render");
        best = best.min(start.elapsed().as_secs_f64());
    }
    eprintln!("{file}: {} rows, {} figures, render_all best of 3: {:.1} ms", ts.len(), figs.len(), 1e3 * best);
    if let Ok(dir) = std::env::var("HAUV_PLOT_DIR") {
        let dir = std::path::Path::new(&dir);
        std::fs::create_dir_all(dir).unwrap();
        for f in &figs {
            std::fs::write(dir.join(format!("{}.png", f.name)), &f.png).unwrap();
            std::fs::write(dir.join(format!("{}.svg", f.name)), &f.svg).unwrap();
        }
    }
}

// ---- issue 11: legends, identical traces, events, error scale, formation, open loop ----

/// Every `<text>` element: its attributes and its (trimmed) content.
fn texts(svg: &str) -> Vec<(String, String)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|chunk| {
            let open_end = chunk.find('>')?;
            let close = chunk.find("</text>")?;
            Some((chunk[..open_end].to_string(), chunk[open_end + 1..close].trim().to_string()))
        })
        .collect()
}

/// The value of attribute `name` in an element's attribute text.
fn attr(attrs: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let i = attrs.find(&key)? + key.len();
    Some(attrs[i..].split('"').next()?.to_string())
}

/// The legend entries of a figure. The figure title is drawn at 26 px and legend labels at
/// 12 px (src/output/plots/draw.rs); no other text uses 12/26 of the title's size.
fn legend_entries(svg: &str) -> Vec<String> {
    let all = texts(svg);
    let size = |a: &str| attr(a, "font-size").and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
    let title = all.iter().map(|(a, _)| size(a)).fold(0.0, f64::max);
    let legend = title * 12.0 / 26.0;
    all.into_iter().filter(|(a, _)| (size(a) - legend).abs() < 1e-6 * legend).map(|(_, t)| t).collect()
}

/// `(x, y)` pixel points of every `<polyline>` with this stroke colour and opacity 1.
fn polylines(svg: &str, stroke: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|chunk| {
            let head = &chunk[..chunk.find("/>")?];
            if attr(head, "stroke")? != stroke || attr(head, "opacity")? != "1" {
                return None;
            }
            let pts = attr(head, "points")?
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            Some(pts)
        })
        .collect()
}

/// The y-axis tick values of each panel whose ticks are drawn right-aligned at pixel column `x`,
/// top panel first (a panel's ticks decrease downward; a jump up starts the next panel).
fn y_ticks_by_panel(svg: &str, x: &str) -> Vec<Vec<f64>> {
    let mut ticks: Vec<(f64, f64)> = texts(svg)
        .into_iter()
        .filter(|(a, _)| attr(a, "text-anchor").as_deref() == Some("end") && attr(a, "x").as_deref() == Some(x))
        .filter_map(|(a, t)| Some((attr(&a, "y")?.parse().ok()?, t.parse().ok()?)))
        .collect();
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut panels: Vec<Vec<f64>> = Vec::new();
    for (_, v) in ticks {
        match panels.last_mut() {
            Some(p) if p.last().is_some_and(|&last| v < last) => p.push(v),
            _ => panels.push(vec![v]),
        }
    }
    panels
}

/// A real run of a scenario file and its spec.
fn scenario_run(file: &str) -> (TimeSeries, PlotSpec) {
    let s = hauv::scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let mut ts = TimeSeries::new(ColumnLayout::for_scenario(&s), s.steps() + 1);
    run_scenario(&s, &RunOptions::default(), &mut ts).unwrap();
    (ts, PlotSpec::for_scenario(&s))
}

#[test]
fn no_legend_entry_is_repeated_within_a_figure() {
    let (paper_ts, paper_spec) = scenario_run("scenarios/failure-trajectory.toml");
    for (what, figs) in [
        ("synthetic", render_all(&synthetic(600), &spec()).unwrap()),
        ("failure-trajectory", render_all(&paper_ts, &paper_spec).unwrap()),
    ] {
        for f in &figs {
            let entries = legend_entries(&f.svg);
            assert!(!entries.is_empty(), "{what} {}: no legend found", f.name);
            let mut seen = std::collections::HashSet::new();
            for e in &entries {
                assert!(seen.insert(e), "{what} {}: legend entry {e:?} drawn twice ({entries:?})", f.name);
            }
        }
    }
}

/// One vehicle `V1` with thrusters `a` and `b` (limits +-40 N), open loop, `rows` rows over 100 s.
fn two_thrusters(rows: usize, b_of_a: impl Fn(f64) -> f64) -> (TimeSeries, PlotSpec) {
    let l = ColumnLayout { closed_loop: false, thrusters: vec!["V1.a".into(), "V1.b".into()], ..Default::default() };
    let mut ts = TimeSeries::new(l.clone(), rows);
    for i in 0..rows {
        let t = 100.0 * i as f64 / (rows - 1) as f64;
        let mut row = vec![0.0; l.width()];
        row[ColumnLayout::T] = t;
        row[l.state(0)] = 0.1 * t;
        let a = 30.0 * (t / 5.0).sin();
        row[l.thruster(0)] = a;
        row[l.thruster(1)] = b_of_a(a);
        ts.push(&row).unwrap();
    }
    let th = |index: usize, label: &str| PlotThruster { index, label: label.into(), min: -40.0, max: 40.0 };
    let spec = PlotSpec {
        title: "two thrusters".into(),
        vehicles: vec![PlotVehicle {
            name: "V1".into(),
            thrusters: vec![th(0, "a"), th(1, "b")],
            ..Default::default()
        }],
        ..Default::default()
    };
    (ts, spec)
}

#[test]
fn identical_thruster_traces_share_one_entry_and_overlapping_ones_have_their_own_dashes() {
    const A: &str = "#1F77B4"; // palette colour 0: thruster a
    const B: &str = "#FF7F0E"; // palette colour 1: thruster b
    // exactly equal, and equal within round-off: one entry `a = b`, one line
    for eps in [0.0, 1e-9] {
        let (ts, spec) = two_thrusters(2001, |a| a + eps);
        let f = render_all(&ts, &spec).unwrap();
        let svg = &figure(&f, "thrusters").svg;
        assert_eq!(legend_entries(svg), ["a = b [-40, 40] N"], "eps {eps}");
        assert!(polylines(svg, B).is_empty(), "eps {eps}: b drawn although equal to a");
    }
    // 0.3 N apart (under a pixel at this scale, more than the 4e-5 N tolerance): two entries, and
    // b is dashed where a is solid, so both stay visible
    let (ts, spec) = two_thrusters(2001, |a| a + 0.3);
    let f = render_all(&ts, &spec).unwrap();
    let svg = &figure(&f, "thrusters").svg;
    assert_eq!(legend_entries(svg), ["a [-40, 40] N", "b [-40, 40] N"]);
    let (na, nb) = (polylines(svg, A).len(), polylines(svg, B).len());
    assert!(na >= 1 && nb > 10 * na, "dash patterns do not differ: {na} pieces of a, {nb} of b");
}

#[test]
fn events_are_marked_at_their_time_on_every_time_axis() {
    // a subsampled series (every 7th row): the marker must follow the `t` column, not the row
    let full = synthetic(3001);
    let mut ts = TimeSeries::new(layout(), 500);
    for i in (0..full.len()).step_by(7) {
        ts.push(full.row(i)).unwrap();
    }
    let mut sp = spec();
    sp.events = vec![
        PlotEvent { time: 150.0, label: "V1.vert_a fails".into() },
        PlotEvent { time: 1000.0, label: "after the end".into() },
    ];
    let figs = render_all(&ts, &sp).unwrap();
    for name in ["tracking", "tracking_error", "attitude", "thrusters", "connections", "path"] {
        let svg = &figure(&figs, name).svg;
        assert!(has_text(svg, "V1.vert_a fails"), "{name}: no event label");
        assert!(!has_text(svg, "after the end"), "{name}: an event after the run is drawn");
    }
    // attitude has one column: every panel maps t to the same pixel column
    let svg = &figure(&figs, "attitude").svg;
    let tick_x = |label: &str| -> f64 {
        texts(svg)
            .iter()
            .find(|(a, t)| t == label && attr(a, "text-anchor").as_deref() == Some("middle"))
            .and_then(|(a, _)| attr(a, "x")?.parse().ok())
            .unwrap_or_else(|| panic!("no x tick {label}"))
    };
    let expect = 0.5 * (tick_x("100") + tick_x("200"));
    let marker = polylines(svg, "#7B2D8E");
    assert!(!marker.is_empty(), "no event line");
    for piece in &marker {
        for &(x, _) in piece {
            assert!((x - expect).abs() <= 2.0, "event line at x = {x} px, t = 150 s is at {expect} px");
        }
    }
    // an event at a non-finite time is refused, naming it
    sp.events.push(PlotEvent { time: f64::NAN, label: "bad".into() });
    let e = render_all(&ts, &sp).unwrap_err().to_string();
    assert!(e.contains("`bad`") && e.contains("non-finite"), "{e}");
}

#[test]
fn a_one_centimetre_error_under_a_wide_band_is_not_drawn_flat() {
    let full = synthetic(1201);
    let l = layout();
    let (ei, bi) = (l.error(Axis::X).unwrap(), l.band(Axis::X).unwrap());
    let with = |band: f64| {
        let mut ts = TimeSeries::new(l.clone(), full.len());
        for i in 0..full.len() {
            let mut r = full.row(i).to_vec();
            r[ei] = 0.01 * (std::f64::consts::TAU * r[ColumnLayout::T] / 100.0).sin();
            r[bi] = band;
            ts.push(&r).unwrap();
        }
        render_all(&ts, &spec()).unwrap()
    };
    // the band 10x the error: the axis follows the error (span a few times 2 cm), the band's value
    // is in the legend
    let figs = with(0.1);
    let svg = &figure(&figs, "tracking_error").svg;
    let left = y_ticks_by_panel(svg, "72");
    let ex = &left[0];
    let span = ex.iter().copied().fold(f64::MIN, f64::max) - ex.iter().copied().fold(f64::MAX, f64::min);
    assert!((0.015..=0.06).contains(&span), "e_x axis spans {span} m for a +-0.01 m error: {ex:?}");
    assert!(has_text(svg, "band ±tol_x = ±0.1 m (off scale: 10x the largest error)"), "{:?}", legend_entries(svg));
    // a band 2x the error is drawn to scale, with its edges
    let figs = with(0.02);
    let svg = &figure(&figs, "tracking_error").svg;
    let ex = &y_ticks_by_panel(svg, "72")[0];
    assert!(ex.iter().any(|&v| v >= 0.02) && ex.iter().any(|&v| v <= -0.02), "band not in view: {ex:?}");
    assert!(has_text(svg, "band ±tol_x = ±0.02 m") && !has_text(svg, "off scale: 2x"));
    assert!(!polylines(svg, "#2CA02C").is_empty(), "no band edge lines");
}

/// The formation of the synthetic run: a payload sphere at O, arms to 1 m, vehicle boxes at 1.5 m.
fn formation() -> Vec<FormationPart> {
    let v = |i: usize, x: f64| FormationPart {
        name: VEHICLES[i].into(),
        role: FormationRole::Vehicle(i),
        shape: FormationShape::Hull(
            (0..8)
                .map(|k| {
                    let s = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
                    Vector3::new(x + 0.7 * s(0), 0.4 * s(1), 0.4 * s(2))
                })
                .collect(),
        ),
        bow: Some((Vector3::new(x, 0.0, 0.0), Vector3::new(x - x.signum() * 0.7, 0.0, 0.0))),
    };
    let arm = |name: &str, x: f64| FormationPart {
        name: name.into(),
        role: FormationRole::Arm,
        shape: FormationShape::Segment(Vector3::new(0.3 * x.signum(), 0.0, 0.0), Vector3::new(x, 0.0, 0.0)),
        bow: None,
    };
    vec![
        v(0, 1.5),
        v(1, -1.5),
        arm("arm1", 0.8),
        arm("arm2", -0.8),
        FormationPart {
            name: "payload".into(),
            role: FormationRole::Payload,
            shape: FormationShape::Sphere { centre: Vector3::zeros(), radius: 0.3 },
            bow: None,
        },
    ]
}

#[test]
fn the_path_view_draws_the_formation_at_a_few_instants() {
    const FRAME: &str = "#5A5A5A"; // payload and arms
    let mut sp = spec();
    let plain = render_all(&synthetic(401), &sp).unwrap();
    assert!(polylines(&figure(&plain, "path").svg, FRAME).is_empty(), "a formation drawn without one");
    sp.formation = formation();
    let figs = render_all(&synthetic(401), &sp).unwrap();
    let svg = &figure(&figs, "path").svg;
    assert!(has_text(svg, "formation at t = 0, 75, 150, 225, 300 s"), "{:?}", legend_entries(svg));
    for t in ["t = 0 s", "t = 150 s", "t = 300 s"] {
        assert!(has_text(svg, t), "no snapshot label {t}");
    }
    // per view and snapshot: one closed payload circle and two arm segments (plus the legend sample)
    let frame = polylines(svg, FRAME);
    let circles = frame.iter().filter(|p| p.len() > 8 && p.first() == p.last()).count();
    let segments = frame.iter().filter(|p| p.len() == 2).count();
    assert!(circles >= 2 * 5, "{circles} payload circles");
    assert!(segments >= 2 * 5 * 2, "{segments} arm segments");
    // V1's box: a closed outline in its colour per view and snapshot
    let boxes =
        polylines(svg, "#1F77B4").iter().filter(|p| (5..=7).contains(&p.len()) && p.first() == p.last()).count();
    assert!(boxes >= 2 * 5, "{boxes} outlines of V1");
    // a non-finite coordinate is refused
    sp.formation[4].shape = FormationShape::Sphere { centre: Vector3::zeros(), radius: f64::NAN };
    assert!(render_all(&synthetic(50), &sp).unwrap_err().to_string().contains("`payload`"));
}

#[test]
fn the_spec_of_a_scenario_has_its_failures_formation_and_mounting() {
    let (ts, sp) = scenario_run("scenarios/failure-trajectory.toml");
    assert_eq!(sp.events, [PlotEvent { time: 22.0, label: "V1.vert_a fails".into() }]);
    let roles: Vec<FormationRole> = sp.formation.iter().map(|p| p.role).collect();
    assert_eq!(
        roles,
        [
            FormationRole::Vehicle(0),
            FormationRole::Vehicle(1),
            FormationRole::Arm,
            FormationRole::Arm,
            FormationRole::Payload
        ]
    );
    // V1 sits at +1.52 m turned 180 deg: its bow points back towards the payload (-x)
    let (from, to) = sp.formation[0].bow.unwrap();
    assert!(from.x > 1.0 && to.x < from.x, "V1 bow {from:?} -> {to:?}");
    assert!((sp.vehicles[0].mount_rpy_deg[2].abs() - 180.0).abs() < 1e-9 && sp.vehicles[1].mount_rpy_deg == [0.0; 3]);
    let figs = render_all(&ts, &sp).unwrap();
    let att = &figure(&figs, "attitude").svg;
    assert!(has_text(att, "V1 is mounted turned 180 deg about z") && has_text(att, "opposite sign"));
    assert!(!has_text(att, "V2 is mounted"), "V2 is mounted as the body");
    let (ts, sp) = scenario_run("scenarios/three-vehicles-box.toml");
    let figs = render_all(&ts, &sp).unwrap();
    let att = &figure(&figs, "attitude").svg;
    assert!(has_text(att, "V2 is mounted turned -60 deg about z") && has_text(att, "V2.theta = 0.87 phi + 0.50 theta"));
}

#[test]
fn open_loop_runs_give_states_tau_thrusters_and_path() {
    for (file, names) in [
        ("scenarios/open-loop-composed.toml", &["states", "tau", "path", "water"][..]),
        ("scenarios/open-loop-thrusters.toml", &["states", "tau", "thrusters", "path"][..]),
        ("scenarios/open-loop-explicit.toml", &["states", "tau", "path"][..]),
    ] {
        let (ts, sp) = scenario_run(file);
        let figs = render_all(&ts, &sp).unwrap_or_else(|e| panic!("{file}: {e}"));
        let got: Vec<&str> = figs.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(got, names, "{file}");
        for f in &figs {
            assert!(!f.svg.contains("NaN") && !has_text(&f.svg, "desired"), "{file} {}", f.name);
            assert_eq!(png_size(&f.png), svg_size(&f.svg));
        }
        let tau = &figure(&figs, "tau").svg;
        assert!(has_text(tau, "force [N]") && has_text(tau, "moment [N m]"), "{file}");
        let states = &figure(&figs, "states").svg;
        assert!(has_text(states, "u (surge) [m/s]") && has_text(states, "psi (yaw) [deg]"), "{file}");
    }
}
