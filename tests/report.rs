//! The run report (issue 11): the requirement table (rows, PASS/FAIL classes, the decisive value
//! of a failure), the provenance in the report and in `summary.json`, readable words instead of
//! Rust enum names, units in the headers of numeric columns.

use std::path::{Path, PathBuf};
use std::process::Command;

use hauv::analysis::Requirements;
use hauv::app::{RunOptions, RunSummary, run_scenario};
use hauv::base::dof::Axis;
use hauv::output::plots::{PlotSpec, render_all};
use hauv::output::report::{fmt_num, render_run_report};
use hauv::output::{ColumnLayout, TimeSeries};
use hauv::record::NoRecorder;
use hauv::scenario::{self, Scenario};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

fn load(name: &str) -> Scenario {
    scenario::load(&scenario_path(name)).unwrap()
}

fn run(s: &Scenario) -> RunSummary {
    run_scenario(s, &RunOptions::default(), &mut NoRecorder).unwrap()
}

fn report(s: &Scenario, summary: &RunSummary) -> String {
    report_with(s, summary, &[])
}

fn report_with(s: &Scenario, summary: &RunSummary, figures: &[hauv::output::plots::Figure]) -> String {
    render_run_report(s, summary, figures)
}

fn requirements(summary: &mut RunSummary) -> &mut Requirements {
    &mut summary.closed_loop.as_mut().unwrap().requirements
}

// --- a small reader for the tables the report writes -------------------------------------------

/// One `<th>` or `<td>`: its tag, attributes and inner HTML.
#[derive(Debug, Clone)]
struct Cell {
    tag: &'static str,
    attrs: String,
    inner: String,
}

impl Cell {
    fn class(&self) -> String {
        attr(&self.attrs, "class").unwrap_or_default()
    }
    fn colspan(&self) -> usize {
        attr(&self.attrs, "colspan").and_then(|c| c.parse().ok()).unwrap_or(1)
    }
    /// The text without tags, entities decoded.
    fn text(&self) -> String {
        let mut out = String::new();
        let mut in_tag = false;
        for c in self.inner.chars() {
            match c {
                '<' => in_tag = true,
                '>' => in_tag = false,
                _ if !in_tag => out.push(c),
                _ => {}
            }
        }
        for (entity, c) in [
            ("&lt;", "<"),
            ("&gt;", ">"),
            ("&le;", "≤"),
            ("&plusmn;", "±"),
            ("&mdash;", "—"),
            ("&minus;", "−"),
            ("&quot;", "\""),
            ("&#39;", "'"),
            ("&amp;", "&"),
        ] {
            out = out.replace(entity, c);
        }
        out
    }
}

fn attr(attrs: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = attrs.find(&key)? + key.len();
    Some(attrs[i..i + attrs[i..].find('"')?].to_string())
}

/// The HTML of the table with `id`.
fn table<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html.find(&format!("<table id=\"{id}\"")).unwrap_or_else(|| panic!("no table #{id}"));
    let end = start + html[start..].find("</table>").unwrap();
    &html[start..end]
}

/// The rows of a table: (the `<tr>` attributes, its cells).
fn rows(table: &str) -> Vec<(String, Vec<Cell>)> {
    let mut out = Vec::new();
    for chunk in table.split("<tr").skip(1) {
        let Some(gt) = chunk.find('>') else { continue };
        let (tr_attrs, mut rest) = (chunk[..gt].to_string(), &chunk[gt + 1..]);
        let mut cells = Vec::new();
        loop {
            let next = [("th", rest.find("<th")), ("td", rest.find("<td"))]
                .into_iter()
                .filter_map(|(t, i)| i.map(|i| (t, i)))
                .min_by_key(|(_, i)| *i);
            let Some((tag, i)) = next else { break };
            let after = &rest[i + 3..];
            let gt = after.find('>').unwrap();
            let close = format!("</{tag}>");
            let end = after.find(&close).unwrap();
            cells.push(Cell { tag, attrs: after[..gt].to_string(), inner: after[gt + 1..end].to_string() });
            rest = &after[end + close.len()..];
        }
        out.push((tr_attrs, cells));
    }
    out
}

/// The check rows of the requirement table under the requirement `key`: (tr class, cells).
fn check_rows(html: &str, key: &str) -> Vec<(String, Vec<Cell>)> {
    let t = table(html, "requirements-table");
    let start = t.find(&format!("<tbody id=\"req-{key}\">")).unwrap_or_else(|| panic!("no requirement {key}"));
    let body = &t[start..start + t[start..].find("</tbody>").unwrap()];
    rows(body)
        .into_iter()
        .filter(|(a, _)| attr(a, "class").is_some_and(|c| c.starts_with("check ")))
        .map(|(a, c)| (attr(&a, "class").unwrap(), c))
        .collect()
}

/// The head row of requirement `key` says PASS/FAIL by its class.
fn head_class(html: &str, key: &str) -> String {
    let t = table(html, "requirements-table");
    let start = t.find(&format!("<tbody id=\"req-{key}\">")).unwrap();
    let (a, _) = rows(&t[start..]).into_iter().next().unwrap();
    attr(&a, "class").unwrap()
}

// --- tests -------------------------------------------------------------------------------------

#[test]
fn requirement_table_has_one_row_per_checked_quantity_with_its_verdict() {
    let s = load("three-vehicles-box.toml");
    let summary = run(&s);
    let html = report(&s, &summary);
    let r = &summary.closed_loop.as_ref().unwrap().requirements;
    let expect: [(&str, Vec<bool>); 4] = [
        ("connection_intact", r.connection_intact.connections.iter().map(|c| c.pass).collect()),
        ("tracking_within_tolerance", r.tracking_within_tolerance.axes.iter().map(|a| a.pass).collect()),
        (
            "attitude_stable",
            vec![
                r.attitude_stable.max_abs_roll_deg < r.attitude_stable.limit_deg,
                r.attitude_stable.max_abs_pitch_deg < r.attitude_stable.limit_deg,
            ],
        ),
        ("submerged", vec![r.submerged.as_ref().expect("free-surface run").pass]),
    ];
    assert_eq!(r.connection_intact.connections.len(), 3, "three arms");
    for (key, passes) in &expect {
        let rows = check_rows(&html, key);
        assert_eq!(rows.len(), passes.len(), "{key}: rows");
        for ((class, cells), pass) in rows.iter().zip(passes) {
            let word = if *pass { "PASS" } else { "FAIL" };
            let verdicts: Vec<&Cell> = cells.iter().filter(|c| c.class().starts_with("verdict")).collect();
            assert_eq!(verdicts.len(), 1, "{key}: one verdict cell");
            assert_eq!(verdicts[0].text(), word, "{key}");
            assert_eq!(verdicts[0].class(), format!("verdict {}", word.to_lowercase()), "{key}");
            assert!(class.starts_with(&format!("check {}", word.to_lowercase())), "{key}: {class}");
        }
    }
    // the values are the summary's: arm names and utilisations, axis errors and bands
    let conn = check_rows(&html, "connection_intact");
    for ((_, cells), c) in conn.iter().zip(&r.connection_intact.connections) {
        assert!(cells[0].text().starts_with(&format!("{} utilisation", c.name)), "{}", cells[0].text());
        assert_eq!(cells[2].text(), fmt_num(c.utilisation.unwrap() * 100.0));
        assert_eq!(cells[3].text(), "< 100");
    }
    for ((_, cells), a) in check_rows(&html, "tracking_within_tolerance").iter().zip(&r.tracking_within_tolerance.axes)
    {
        assert!(cells[0].text().starts_with(&format!("{} error", a.axis)));
        assert_eq!(cells[1].text(), a.axis.unit());
        assert_eq!(cells[2].text(), fmt_num(a.judged_max_error));
        assert_eq!(cells[3].text(), format!("≤ {}", fmt_num(a.tolerance)));
    }
    assert!(html.contains("4 of 4 requirements pass."));
    assert!(!html.contains("mark class=\"decisive\">"), "a passing run marks nothing");
}

#[test]
fn a_failing_run_marks_the_value_that_decides_each_failure() {
    // paper-setpoint fails three requirements (arm2's rating, the z hold, the pitch limit)
    let s = load("paper-setpoint.toml");
    let summary = run(&s);
    let html = report(&s, &summary);
    let r = &summary.closed_loop.as_ref().unwrap().requirements;
    assert!(!r.all_met());
    for (key, pass) in r.verdicts() {
        let rows = check_rows(&html, key);
        let marked: Vec<&(String, Vec<Cell>)> = rows.iter().filter(|(c, _)| c.contains("decisive")).collect();
        assert_eq!(head_class(&html, key), format!("req-head {}", if pass { "pass" } else { "fail" }), "{key}");
        if pass {
            assert!(marked.is_empty(), "{key} passes but marks a value");
            continue;
        }
        assert_eq!(marked.len(), 1, "{key}: one decisive row");
        let (class, cells) = marked[0];
        assert_eq!(class, "check fail decisive", "{key}");
        assert!(cells[2].inner.starts_with("<mark class=\"decisive\">"), "{key}: {}", cells[2].inner);
        assert!(html.contains(&format!("<a href=\"#decisive-{key}\">")), "{key}: not named under 'Decided by'");
    }
    // the decisive pitch, not roll
    let att = check_rows(&html, "attitude_stable");
    assert!(att[1].0.contains("decisive") && att[1].1[0].text().starts_with("max |pitch|"));
    assert_eq!(att[1].1[2].text(), fmt_num(r.attitude_stable.max_abs_pitch_deg));
}

#[test]
fn the_decisive_axis_is_the_one_furthest_beyond_its_band_relative_to_the_band() {
    let s = load("paper-trajectory.toml");
    let mut summary = run(&s);
    let t = &mut requirements(&mut summary).tracking_within_tolerance;
    // x: 0.05 m beyond a 0.2 m band (25%); z: 0.04 m beyond a 0.1 m band (40%). By absolute excess
    // x would decide; relative to the band, z does.
    for (axis, band, e) in [(Axis::X, 0.2, 0.25), (Axis::Z, 0.1, 0.14)] {
        let a = &mut t.axes[axis.index()];
        assert!(a.moving && (a.tolerance - band).abs() < 1e-6, "{a:?}");
        a.tolerance = band;
        a.judged_max_error = e;
        a.pass = false;
    }
    t.pass = false;
    let html = report(&s, &summary);
    let rows = check_rows(&html, "tracking_within_tolerance");
    let verdicts: Vec<String> = rows.iter().map(|(_, c)| c[6].text()).collect();
    assert_eq!(verdicts, ["FAIL", "PASS", "FAIL", "PASS"], "x, y, z, psi");
    let marked: Vec<usize> = (0..4).filter(|&i| rows[i].0.contains("decisive")).collect();
    assert_eq!(marked, [Axis::Z.index()], "z decides");
    assert_eq!(rows[2].1[2].inner, format!("<mark class=\"decisive\">{}</mark>", fmt_num(0.14)));
    // margins: band - value, and as % of the band
    assert_eq!(rows[0].1[4].text(), "-0.05");
    assert_eq!(rows[2].1[5].text(), "-40");
    assert!(html.contains("3 of 4 requirements pass, 1 fail"));
}

/// SHA-256 of a file by the system's `sha256sum` (coreutils), independent of hauv's own.
fn sha256sum(path: &Path) -> String {
    let out = Command::new("sha256sum").arg(path).output().expect("sha256sum (coreutils) is needed for this test");
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap().split_whitespace().next().unwrap().to_string()
}

#[test]
fn provenance_is_in_the_report_and_in_summary_json() {
    let path = scenario_path("paper-trajectory.toml");
    let s = scenario::load(&path).unwrap();
    let summary = run(&s);
    let json: serde_json::Value = serde_json::from_str(&serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    let p = &json["provenance"];
    let sha = p["scenario_sha256"].as_str().unwrap();
    assert_eq!(sha, sha256sum(&path), "hash of the scenario file");
    assert_eq!(p["hauv_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(p["scenario_source"].as_str().unwrap(), path.display().to_string());
    let when = p["run_at_utc"].as_str().unwrap();
    let b = when.as_bytes();
    assert!(
        when.len() == 20
            && [4, 7].iter().all(|&i| b[i] == b'-')
            && b[10] == b'T'
            && [13, 16].iter().all(|&i| b[i] == b':')
            && b[19] == b'Z',
        "{when}"
    );
    let year: u32 = when[..4].parse().unwrap();
    assert!((2024..3000).contains(&year), "{when}");
    // the commit the test was built from, when git can tell
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8(o.stdout).unwrap().trim().to_string());
    if let Some(head) = &head {
        assert_eq!(p["git_commit"].as_str(), Some(head.as_str()), "build commit");
    }
    let html = report(&s, &summary);
    let prov = table(&html, "provenance");
    for v in [sha, when, env!("CARGO_PKG_VERSION")] {
        assert!(prov.contains(v), "{v} not in the provenance table");
    }
    if let Some(head) = &head {
        assert!(prov.contains(head.as_str()));
    }
    // a different text, a different hash
    let mut s2 = s.clone();
    s2.text.push(' ');
    assert_ne!(run(&s2).provenance.scenario_sha256, sha);
}

#[test]
fn no_rust_enum_names_in_the_report() {
    use hauv::analysis::Judging;
    use hauv::analysis::metrics::ArmEnd;
    use hauv::app::RunMode;
    use hauv::model::composition::Coupling;
    use hauv::propulsion::AllocationMethod;
    use hauv::scenario::ReferenceKind;
    let mut debug: Vec<String> = vec![
        format!("{:?}", AllocationMethod::PseudoInverse),
        format!("{:?}", AllocationMethod::Constrained),
        // (ReferenceKind::Trajectory's name is also the English word in figure titles)
        format!("{:?}", ReferenceKind::Setpoint),
        format!("{:?}", RunMode::ClosedLoop),
        format!("{:?}", RunMode::OpenLoop),
        format!("{:?}", RunMode::OpenLoopThrusters),
        format!("{:?}", Judging::AfterSettling),
        format!("{:?}", Judging::EverySample),
        format!("{:?}", ArmEnd::Root),
        format!("{:?}", ArmEnd::Joint),
        format!("{:?} couplings", Coupling::Full),
        format!("{:?} couplings", Coupling::Diagonal),
        "ThrusterFailed".into(),
        "AllocationReconfigured".into(),
        "Some(".into(),
        "None".into(),
    ];
    debug.dedup();
    // one run with its figures (their SVG is part of the page), three without
    let s = load("failure-trajectory.toml");
    let mut series = TimeSeries::new(ColumnLayout::for_scenario(&s), s.steps() + 1);
    let summary = run_scenario(&s, &RunOptions::default(), &mut series).unwrap();
    let figures = render_all(&series, &PlotSpec::for_scenario(&s)).unwrap();
    let mut pages = vec![report_with(&s, &summary, &figures)];
    for name in ["paper-trajectory.toml", "paper-setpoint.toml", "three-vehicles-box.toml"] {
        let s = load(name);
        pages.push(report(&s, &run(&s)));
    }
    for html in &pages {
        // the enum values are written as words: "pseudo-inverse", "trajectory", "at the root"
        for word in &debug {
            // whole words only ("Root" must not match "Rooted"), case-sensitive
            let hit = html.match_indices(word.as_str()).any(|(i, _)| {
                let before = html[..i].chars().next_back().is_none_or(|c| !c.is_alphanumeric());
                let after = html[i + word.len()..].chars().next().is_none_or(|c| !c.is_alphanumeric());
                before && (after || word.ends_with('('))
            });
            assert!(!hit, "Rust name `{word}` in the report");
        }
    }
    assert!(pages[0].contains("constrained least squares") && pages[0].contains("thruster V1.vert_a failed"));
    assert!(pages[1].contains("pseudo-inverse of T_a") && pages[1].contains("trajectory (the minimum-snap mission)"));
    assert!(pages[2].contains("set point (a fixed target from the start)"));
}

#[test]
fn numeric_columns_name_their_unit_in_the_header() {
    let s = load("failure-trajectory.toml");
    let summary = run(&s);
    let html = report(&s, &summary);
    let tables = ["requirements-table", "axes", "effort", "thrusters", "connections", "events", "failure-impact"];
    for id in tables {
        let rows = rows(table(&html, id));
        // the header rows (all <th>), then the body rows
        let heads: Vec<&Vec<Cell>> = rows
            .iter()
            .take_while(|(a, c)| !a.contains("req-head") && c.iter().all(|x| x.tag == "th"))
            .map(|(_, c)| c)
            .collect();
        let leaf = heads.last().unwrap_or_else(|| panic!("{id}: no header"));
        // a group row above: each column's group text
        let mut group = vec![String::new(); leaf.len()];
        if heads.len() > 1 {
            let mut col = 0;
            for g in heads[0] {
                for _ in 0..g.colspan() {
                    group[col] = g.text();
                    col += 1;
                }
            }
            assert_eq!(col, leaf.len(), "{id}: group row spans the columns");
        }
        let body = rows.iter().find(|(a, c)| !a.contains("req-head") && c.iter().any(|x| x.tag == "td"));
        let (_, cells) = body.unwrap_or_else(|| panic!("{id}: no body row"));
        assert_eq!(cells.len(), leaf.len(), "{id}: cells per row");
        let mut numeric = 0;
        for ((cell, head), g) in cells.iter().zip(leaf.iter()).zip(&group) {
            if cell.class().split(' ').any(|c| c == "num") {
                numeric += 1;
                let h = head.text();
                let has_unit = |t: &str| t.contains('[') && t.contains(']');
                assert!(has_unit(&h) || has_unit(g), "{id}: numeric column `{h}` (group `{g}`) names no unit");
            }
        }
        assert!(numeric > 0, "{id}: no numeric column");
    }
    // the thruster footnote: inflow can lift delivered thrust above the bollard limit
    assert!(html.contains("can exceed the bollard limit") && html.contains("<b>Saturated</b> means the shaft speed"));
}
