//! The run report: one self-contained HTML file (inline CSS and SVG, no scripts, no network).
//!
//! [`render_report`] lays out, in order: the scenario (name, description) and the run's
//! provenance (hauv version, git commit, the scenario's source and SHA-256, the UTC time of the
//! run), the requirement table (one row per checked quantity: value, limit, margin, PASS/FAIL,
//! the value that decides a failure highlighted), the run's settings, the metrics, for an EKF run
//! (or one over a non-ideal link) the navigation section (settings, estimation error and NEES,
//! the filter's counters, the link channels, the `navigation` figure), the figures,
//! the scenario file, and the combined body's parameters with the source and status of each
//! value, followed by its 6x6 matrices and hydrostatic data. Requirements and metrics are read
//! from the typed [`RunSummary`]; enum values are shown as words, never as Rust names. Every
//! numeric column names its unit in its header. Wide tables scroll inside their own box, so
//! the page is never wider than the window (checked in Chromium by `scripts/check_report.py`).
//! All text is HTML-escaped.

use std::fmt::Write as _;

use crate::analysis::metrics::{ArmEnd, ConnectionMetrics};
use crate::analysis::navigation_metrics::STATE_NAMES;
use crate::analysis::{Metrics, Requirements};
use crate::app::summary::{ClosedLoopSummary, FailureImpact, NamedEvent, NavigationSummary};
use crate::app::{RunMode, RunSummary};
use crate::base::math::{Matrix6, Vector3};
use crate::comms::LinkPreset;
use crate::model::dynamics::BodyModel;
use crate::navigation::NavigationMode;
use crate::output::plots::Figure;
use crate::propulsion::AllocationMethod;
use crate::scenario::ReferenceKind;
use crate::scenario::param::ParamLog;

/// Everything the report shows.
#[derive(Debug, Clone, Copy)]
pub struct ReportInput<'a> {
    /// Report title (e.g. `hauv run: default`).
    pub title: &'a str,
    /// Scenario name.
    pub scenario_name: &'a str,
    /// Scenario description (may be empty).
    pub scenario_description: &'a str,
    /// Where the scenario came from, as the user gave it (e.g. `scenarios/default.toml` or
    /// `<built-in>`).
    pub scenario_source: &'a str,
    /// The scenario file's text, shown verbatim in a collapsible block (may be empty).
    pub scenario_text: &'a str,
    /// The run summary (its provenance is shown next to the scenario).
    pub summary: &'a RunSummary,
    /// Figures to embed, in order (their SVG is inlined).
    pub figures: &'a [Figure],
    /// Parameter records of the combined body (key, value, provenance).
    pub params: &'a ParamLog,
    /// The combined body model, for its matrices and hydrostatics (omitted when `None`).
    pub body: Option<&'a BodyModel>,
}

/// Escape text for HTML element content and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 16);
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

pub(crate) const CSS: &str = "\
*,*::before,*::after{box-sizing:border-box}
body{font-family:-apple-system,'Segoe UI',DejaVu Sans,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1480px;padding:1em clamp(.6em,2vw,2em);color:#1a1a1a;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em;overflow-wrap:anywhere}h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:1.8em}
.scroll{max-width:100%;overflow-x:auto;margin:.6em 0}
table{border-collapse:collapse;font-size:.92em}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top;overflow-wrap:break-word}
thead th{background:#f2f2f2;vertical-align:bottom}tbody th{background:#fafafa;font-weight:normal}
td.num{text-align:right;font-variant-numeric:tabular-nums;font-family:DejaVu Sans Mono,Consolas,monospace;white-space:nowrap}
td.text{min-width:8em;max-width:36em}td.num.wrap{white-space:normal;min-width:7em}td.quantity{min-width:14em}.small{font-size:.88em}
tr.groups th{text-align:center;font-weight:normal;font-style:italic;border-bottom:none}tr.groups th:empty{background:#f2f2f2}
ul.decided{margin:.2em 0 .8em}#axes td:first-child,#failure-impact td:first-child{white-space:nowrap}
.badge{display:inline-block;padding:.1em .6em;border-radius:.8em;font-weight:bold;font-size:.85em;color:#fff}
.badge.pass{background:#2c8a2c}.badge.fail{background:#c62828}
td.verdict{font-weight:bold;text-align:center;white-space:nowrap}td.verdict.pass{background:#e3f4e3;color:#1b5e20}td.verdict.fail{background:#fbe0e0;color:#b71c1c}
tr.req-head th{background:#eef1f6;font-weight:bold}tr.req-head .definition{font-weight:normal;margin-top:.2em}
tr.decisive td{background:#fff3cd}tr.decisive td.verdict.fail{background:#f8c6c6}
mark.decisive{background:#ffb74d;color:#000;font-weight:bold;padding:0 .2em;border-radius:.2em}
.warnings{background:#fff8e1;border-left:4px solid #f9a825;padding:.4em .8em;margin:.8em 0}
.verdict-line{font-size:1.1em;margin:.5em 0}
.over{color:#8a4b00;font-weight:bold}
pre{background:#f7f7f7;border:1px solid #ddd;padding:.8em;max-width:100%;overflow-x:auto;font-size:.85em}
pre.wrap{white-space:pre-wrap;overflow-wrap:anywhere}
figure{margin:1.2em 0;max-width:100%}figure svg{max-width:100%;height:auto;border:1px solid #eee}figcaption{color:#555;font-size:.9em}
.muted{color:#666}code{background:#f2f2f2;padding:0 .2em;overflow-wrap:anywhere}
.note{font-size:.9em;color:#444;max-width:60em}
nav{display:flex;flex-wrap:wrap;gap:.3em 1em}
@media (max-width:1000px){table{font-size:.8em}th,td{padding:.2em .35em}td.quantity{min-width:11em}}
";

/// The `report.html` of one run of scenario `s` (`hauv run`'s and the Python `Result.report`'s):
/// its name, description, source and text, `summary`, `figures`, parameter records and body.
pub fn render_run_report(s: &crate::scenario::Scenario, summary: &RunSummary, figures: &[Figure]) -> String {
    render_report(&ReportInput {
        title: &format!("hauv-transport: {}", s.name),
        scenario_name: &s.name,
        scenario_description: s.description.as_deref().unwrap_or(""),
        scenario_source: &s.source.display().to_string(),
        scenario_text: &s.text,
        summary,
        figures,
        params: &s.params,
        body: Some(s.body.model()),
    })
}

/// Render the report as one HTML document.
pub fn render_report(input: &ReportInput) -> String {
    let mut h = String::with_capacity(input.figures.iter().map(|f| f.svg.len()).sum::<usize>() + 64 * 1024);
    let e = escape_html;
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        e(input.title),
        e(input.title),
    );
    h.push_str(
        "<nav><a href=\"#scenario\">Scenario and provenance</a><a href=\"#requirements\">Requirements</a><a href=\"#run\">Run settings</a><a href=\"#metrics\">Metrics</a>",
    );
    if navigation_shown(input.summary).is_some() {
        h.push_str("<a href=\"#navigation\">Navigation</a>");
    }
    h.push_str(
        "<a href=\"#figures\">Figures</a><a href=\"#scenario-file\">Scenario file</a><a href=\"#body\">Combined body</a></nav>\n",
    );

    // Scenario and provenance.
    let p = &input.summary.provenance;
    let commit = match &p.git_commit {
        Some(c) if p.git_dirty == Some(true) => {
            format!("<code>{}</code> <strong>with uncommitted changes</strong>", e(c))
        }
        Some(c) => format!("<code>{}</code>", e(c)),
        None => "unknown (built outside a git checkout)".into(),
    };
    h.push_str("<h2 id=\"scenario\">Scenario and provenance</h2>\n");
    key_value_table(
        &mut h,
        "provenance",
        &[
            ("scenario", e(input.scenario_name)),
            ("description", e(input.scenario_description)),
            ("scenario source", format!("<code>{}</code>", e(input.scenario_source))),
            ("scenario SHA-256 (of the file's exact text)", format!("<code>{}</code>", e(&p.scenario_sha256))),
            ("run at (UTC, ISO 8601)", e(&p.run_at_utc)),
            (
                "parameter file and its SHA-256",
                match (&p.parameter_file, &p.parameter_sha256) {
                    (Some(f), Some(h)) => format!("<code>{}</code><br><code>{}</code>", e(f), e(h)),
                    _ => "none (explicit body)".into(),
                },
            ),
            (
                "timeseries.csv rows",
                if p.record_every == 1 {
                    "every step".into()
                } else {
                    format!("every {} steps (--record-every; the figures use every step)", p.record_every)
                },
            ),
            ("hauv version", e(&p.hauv_version)),
            ("git commit of the build", commit),
            (
                "--set overrides (applied on top of the file)",
                if p.overrides.is_empty() {
                    "none".into()
                } else {
                    p.overrides.iter().map(|o| format!("<code>{}</code>", e(o))).collect::<Vec<_>>().join("<br>")
                },
            ),
        ],
    );

    if !input.summary.warnings.is_empty() {
        h.push_str("<div class=\"warnings\"><strong>Accepted with warnings</strong><ul>\n");
        for w in &input.summary.warnings {
            h.push_str(&format!("<li>{}</li>\n", e(w)));
        }
        h.push_str("</ul></div>\n");
    }

    // Requirements and metrics.
    let cl = input.summary.closed_loop.as_ref();
    h.push_str("<h2 id=\"requirements\">Requirements</h2>\n");
    match cl {
        Some(c) => render_requirements(&mut h, &c.requirements, &c.metrics.connections),
        None => h.push_str("<p class=\"muted\">No requirements evaluated (open-loop run).</p>\n"),
    }
    h.push_str("<h2 id=\"run\">Run settings</h2>\n");
    render_settings(&mut h, input.summary);
    h.push_str("<h2 id=\"metrics\">Metrics</h2>\n");
    match cl {
        Some(c) => render_metrics(&mut h, &c.metrics, &c.events, c.failure_impact.as_deref()),
        None => h.push_str("<p class=\"muted\">No metrics recorded.</p>\n"),
    }
    let nav_section = navigation_shown(input.summary);
    if let Some(n) = nav_section {
        h.push_str("<h2 id=\"navigation\">Navigation and communication</h2>\n");
        render_navigation(&mut h, n, input.figures.iter().find(|f| f.name == NAVIGATION_FIGURE));
    }
    let pretty = serde_json::to_string_pretty(input.summary).unwrap_or_else(|e| format!("(not serializable: {e})"));
    let _ = write!(
        h,
        "<details>\n<summary>Full summary (<code>summary.json</code>)</summary>\n<pre class=\"wrap\">{}</pre>\n</details>\n",
        e(&pretty)
    );

    // Figures.
    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    if input.figures.is_empty() {
        h.push_str("<p class=\"muted\">No figures.</p>\n");
    }
    for f in input.figures.iter().filter(|f| nav_section.is_none() || f.name != NAVIGATION_FIGURE) {
        let _ = write!(
            h,
            "<figure id=\"fig-{}\">\n{}\n<figcaption>{} (<code>plots/{}.svg</code>, <code>plots/{}.png</code>)</figcaption>\n</figure>\n",
            e(&f.name),
            f.svg,
            e(&f.title),
            e(&f.name),
            e(&f.name)
        );
    }

    // The scenario file.
    h.push_str("<h2 id=\"scenario-file\">Scenario file</h2>\n");
    let set = &input.summary.provenance.overrides;
    if !set.is_empty() {
        h.push_str("<p class=\"warnings\">The run used this file <strong>with these overrides on top</strong> (they win over the text below): ");
        h.push_str(&set.iter().map(|o| format!("<code>--set {}</code>", e(o))).collect::<Vec<_>>().join(", "));
        h.push_str("</p>\n");
    }
    if input.scenario_text.is_empty() {
        h.push_str("<p class=\"muted\">No scenario text.</p>\n");
    } else {
        let _ = write!(
            h,
            "<details>\n<summary><code>{}</code></summary>\n<pre class=\"wrap\">{}</pre>\n</details>\n",
            e(input.scenario_source),
            e(input.scenario_text)
        );
    }

    // Combined body.
    h.push_str("<h2 id=\"body\">Combined body</h2>\n");
    if let Some(b) = input.body {
        render_body(&mut h, b);
    }
    h.push_str("<h3>Parameters</h3>\n");
    if input.params.is_empty() {
        h.push_str("<p class=\"muted\">No parameter records.</p>\n");
    } else {
        let rows: Vec<Vec<String>> = input
            .params
            .records()
            .map(|p| {
                let pr = &p.provenance;
                vec![
                    format!("<code>{}</code>", e(&p.key)),
                    e(&p.value),
                    e(pr.unit.as_deref().unwrap_or("")),
                    e(pr.status.map(|s| s.as_str()).unwrap_or("(not stated)")),
                    e(pr.source.as_deref().unwrap_or("")),
                    e(pr.note.as_deref().unwrap_or("")),
                ]
            })
            .collect();
        table(
            &mut h,
            "parameters",
            &[],
            &[
                Col::text("key"),
                Col { head: "value (SI)", class: "num wrap" },
                Col::plain("unit"),
                Col::plain("status"),
                Col::text("source"),
                Col::text("note"),
            ],
            &rows,
        );
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// File stem of the navigation figure (shown in the navigation section, not with the others).
const NAVIGATION_FIGURE: &str = "navigation";

/// The navigation summary when the report shows its section: an EKF run, or a run whose link is
/// not ideal (a truth run over an ideal link, today's default, shows nothing new).
fn navigation_shown(s: &RunSummary) -> Option<&NavigationSummary> {
    s.navigation.as_ref().filter(|n| n.mode == NavigationMode::Ekf || n.link.preset != LinkPreset::Ideal)
}

/// The navigation section: settings, estimation error and NEES, the filter's counters, the
/// link's channels and the navigation figure.
fn render_navigation(h: &mut String, n: &NavigationSummary, figure: Option<&Figure>) {
    let e = escape_html;
    let o = |v: Option<f64>| v.map(fmt_num).unwrap_or_else(|| "&mdash;".into());
    let mut rows = vec![
        (
            "state of the controller",
            match n.mode {
                NavigationMode::Ekf => "EKF estimate from the vehicles' sensors".to_string(),
                NavigationMode::Truth => "true state (shared instantly)".to_string(),
            },
        ),
        ("sensor seed", n.seed.to_string()),
        ("master (controller and filter)", e(&n.master)),
        ("link", e(&n.link.describe())),
    ];
    for v in &n.sensors {
        let list: Vec<String> =
            v.sensors.iter().map(|s| format!("{}[{}] {} Hz", s.kind.name(), s.instance, fmt_num(s.rate_hz))).collect();
        rows.push(("sensors", format!("{}: {}", e(&v.vehicle), e(&list.join(", ")))));
    }
    rows.push((
        "measurements",
        format!("{} taken, {} reached the filter", n.measurements_taken, n.measurements_delivered),
    ));
    rows.push((
        "thrusters in the safe state after a link timeout [s, summed over vehicles]",
        fmt_num(n.safe_state_time),
    ));
    key_value_table(h, "navigation-settings", &rows);
    if let Some(err) = &n.error {
        h.push_str("<h3>Estimation error <code>x_hat - x</code></h3>\n");
        let rows: Vec<Vec<String>> = STATE_NAMES
            .iter()
            .zip(err.0.iter())
            .map(|(name, a)| {
                vec![
                    format!("<code>{name}</code>"),
                    e(a.unit),
                    fmt_num(a.rms),
                    fmt_num(a.max),
                    fmt_num(a.time_of_max),
                    fmt_num(100.0 * a.within_3_sigma),
                ]
            })
            .collect();
        table(
            h,
            "navigation-error",
            &[],
            &[
                Col::plain("state"),
                Col::plain("unit"),
                Col::num("RMS error [unit]"),
                Col::num("max |error| [unit]"),
                Col::num("at t [s]"),
                Col::num("within ±3 sigma [%]"),
            ],
            &rows,
        );
    }
    if let Some(nees) = &n.nees {
        key_value_table(
            h,
            "navigation-nees",
            &[
                ("NEES mean (12 for a consistent filter)", fmt_num(nees.mean)),
                ("NEES max", fmt_num(nees.max)),
                (
                    "steps inside the 95% chi-square bounds [%] (95 for a consistent filter)",
                    format!(
                        "{} (bounds {} to {}, 12 degrees of freedom; {} steps)",
                        fmt_num(100.0 * nees.inside_95),
                        fmt_num(nees.bounds_95[0]),
                        fmt_num(nees.bounds_95[1]),
                        nees.steps
                    ),
                ),
            ],
        );
    }
    if let Some(c) = &n.ekf {
        let rows = [
            ("predictions", c.predictions),
            ("observations applied on arrival", c.applied_now),
            ("late observations applied through a replay", c.applied_late),
            ("refused by the innovation gate", c.gated),
            ("not applied (numerical)", c.not_applied),
            ("refused: older than the window", c.too_old),
            ("refused: from the future", c.from_future),
            ("refused: step full", c.step_full),
            ("replays (steps predicted again)", c.replays),
            ("replayed steps", c.replayed_steps),
            ("verdicts changed in a replay", c.verdicts_changed),
            ("replays failed", c.replays_failed),
        ];
        h.push_str("<h3>Filter</h3>\n");
        key_value_table(h, "navigation-ekf", &rows.map(|(k, v)| (k, v.to_string())));
    }
    h.push_str("<h3>Link channels</h3>\n");
    if n.channels.is_empty() {
        h.push_str("<p class=\"muted\">No channels (one vehicle).</p>\n");
    } else {
        let rows: Vec<Vec<String>> = n
            .channels
            .iter()
            .map(|c| {
                vec![
                    e(&c.channel),
                    c.offered.to_string(),
                    c.delivered.to_string(),
                    c.lost.to_string(),
                    o(c.max_latency),
                    o(c.mean_latency),
                ]
            })
            .collect();
        table(
            h,
            "navigation-links",
            &[],
            &[
                Col::plain("channel"),
                Col::num("offered"),
                Col::num("delivered"),
                Col::num("lost"),
                Col::num("worst latency [s]"),
                Col::num("mean latency [s]"),
            ],
            &rows,
        );
    }
    if let Some(f) = figure {
        let _ = write!(
            h,
            "<figure id=\"fig-{}\">\n{}\n<figcaption>{} (<code>plots/{}.svg</code>, <code>plots/{}.png</code>)</figcaption>\n</figure>\n",
            e(&f.name),
            f.svg,
            e(&f.title),
            e(&f.name),
            e(&f.name)
        );
    }
}

/// One checked quantity of a requirement: a row of the requirement table.
struct Check {
    /// What is checked, short (HTML, escaped): `arm2 utilisation`, `z error`.
    quantity: String,
    /// Where, when or how it was measured (HTML, escaped; may be empty).
    detail: String,
    /// Unit of value, limit and margin.
    unit: &'static str,
    /// The measured value (`None`: nothing to measure, e.g. an unrated connection).
    value: Option<f64>,
    /// The limit with its comparison, e.g. `< 100` (HTML, escaped).
    limit: String,
    /// How far the value is inside the limit (negative: beyond it), in `unit`.
    margin: Option<f64>,
    /// The margin as a % of the limit (`None` for a limit of 0).
    margin_pct: Option<f64>,
    /// Whether this quantity meets its limit.
    pass: bool,
}

impl Check {
    /// A value that must stay below `limit` (`strict`: `<`, else `<=`).
    fn below(
        quantity: String,
        detail: String,
        unit: &'static str,
        value: f64,
        limit: f64,
        strict: bool,
        pass: bool,
    ) -> Self {
        let margin = limit - value;
        Check {
            quantity,
            detail,
            unit,
            value: Some(value),
            limit: format!("{} {}", if strict { "&lt;" } else { "&le;" }, fmt_num(limit)),
            margin: Some(margin),
            margin_pct: (limit != 0.0).then(|| margin / limit * 100.0),
            pass,
        }
    }

    /// A row without a measured value.
    fn unmeasured(quantity: String, detail: String, limit: &str, pass: bool) -> Self {
        Check { quantity, detail, unit: "", value: None, limit: limit.into(), margin: None, margin_pct: None, pass }
    }

    /// The key that orders failing checks: the one furthest beyond its limit first.
    fn severity(&self) -> f64 {
        self.margin_pct.or(self.margin).unwrap_or(f64::NEG_INFINITY)
    }
}

/// One requirement: its name, verdict, definition and checks.
struct Group {
    key: &'static str,
    title: String,
    pass: bool,
    definition: String,
    checks: Vec<Check>,
}

impl Group {
    /// The check that decides a failing requirement: the failing one furthest beyond its limit
    /// (relative to the limit), `None` when the requirement passes.
    fn decisive(&self) -> Option<usize> {
        if self.pass {
            return None;
        }
        self.checks
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.pass)
            .min_by(|a, b| a.1.severity().total_cmp(&b.1.severity()))
            .map(|(i, _)| i)
    }
}

fn end_words(end: ArmEnd) -> &'static str {
    match end {
        ArmEnd::Root => "at the root (payload side)",
        ArmEnd::Joint => "at the joint (vehicle side)",
    }
}

fn groups(r: &Requirements, conn_metrics: &[ConnectionMetrics]) -> Vec<Group> {
    let e = escape_html;
    let mut out = Vec::new();
    let c = &r.connection_intact;
    let checks = c
        .connections
        .iter()
        .map(|a| {
            let quantity = format!("{} utilisation |F|/F<sub>r</sub> + |M|/M<sub>r</sub>", e(&a.name));
            match a.utilisation {
                Some(u) => {
                    let when = conn_metrics
                        .iter()
                        .find(|m| m.name == a.name)
                        .and_then(|m| m.time_of_max_utilisation)
                        .map(|t| format!(", t = {} s", fmt_num(t)))
                        .unwrap_or_default();
                    let detail = format!("peak {}{when}", a.governing_end.map(end_words).unwrap_or("over both ends"));
                    Check::below(quantity, detail, "% of rating", u * 100.0, 100.0, true, a.pass)
                }
                None => Check::unmeasured(quantity, "no rating given: not judged".into(), "none", a.pass),
            }
        })
        .collect();
    out.push(Group {
        key: "connection_intact",
        title: "Connections intact (requirement 1)".into(),
        pass: c.pass,
        definition: e(&c.definition),
        checks,
    });
    let t = &r.tracking_within_tolerance;
    let mut checks: Vec<Check> = t
        .axes
        .iter()
        .map(|a| {
            let how = match (a.moving, a.max_abs_error_after_settling) {
                (false, _) => "holding; max |e| over every sample",
                (true, Some(_)) => "moving; max |e| after it settled into its band",
                (true, None) if a.settling_time.is_none() && !a.pass => {
                    "moving; never settled into its band: max |e| over every sample"
                }
                (true, None) => "moving; max |e| over every sample",
            };
            Check::below(
                format!("{} error", a.axis),
                how.into(),
                a.axis.unit(),
                a.judged_max_error,
                a.tolerance,
                false,
                a.pass,
            )
        })
        .collect();
    if !t.axes.iter().any(|a| a.moving) {
        checks.push(Check::unmeasured(
            "a moving axis".into(),
            "the mission moves no axis: there is no motion to track".into(),
            "at least one",
            false,
        ));
    }
    out.push(Group {
        key: "tracking_within_tolerance",
        title: format!("Tracking within &plusmn;{}% of travel (requirement 2)", fmt_num(t.tolerance_fraction * 100.0)),
        pass: t.pass,
        definition: e(&t.definition),
        checks,
    });
    let a = &r.attitude_stable;
    let angle = |name: &str, v: f64| {
        Check::below(format!("max |{name}|"), "over the run".into(), "deg", v, a.limit_deg, true, v < a.limit_deg)
    };
    out.push(Group {
        key: "attitude_stable",
        title: "Attitude stable".into(),
        pass: a.pass,
        definition: format!("max |roll| and max |pitch| over the run below {} deg", fmt_num(a.limit_deg)),
        checks: vec![angle("roll", a.max_abs_roll_deg), angle("pitch", a.max_abs_pitch_deg)],
    });
    if let Some(s) = &r.submerged {
        out.push(Group {
            key: "submerged",
            title: "Submerged throughout".into(),
            pass: s.pass,
            definition: "the highest point of every part stays below the free surface at every sample".into(),
            checks: vec![Check {
                quantity: "smallest clearance below the surface".into(),
                detail: format!("{}, t = {} s", e(&s.part), fmt_num(s.time)),
                unit: "m",
                value: Some(s.min_clearance_m),
                limit: "&gt; 0".into(),
                margin: Some(s.min_clearance_m),
                margin_pct: None,
                pass: s.pass,
            }],
        });
    }
    out
}

/// The requirement table: a heading row per requirement, then one row per checked quantity
/// with value, limit, margin and a PASS/FAIL cell; the decisive value of a failing requirement
/// is marked.
fn render_requirements(h: &mut String, r: &Requirements, conn_metrics: &[ConnectionMetrics]) {
    let groups = groups(r, conn_metrics);
    let failed = groups.iter().filter(|g| !g.pass).count();
    let _ = writeln!(
        h,
        "<p class=\"verdict-line\">{} {} of {} requirements pass{}.</p>",
        badge(failed == 0),
        groups.len() - failed,
        groups.len(),
        if failed > 0 { format!(", {failed} fail") } else { String::new() },
    );
    let decided: Vec<String> = groups
        .iter()
        .filter_map(|g| {
            let c = &g.checks[g.decisive()?];
            Some(format!(
                "<li><a href=\"#decisive-{}\">{}</a>: {} = <b>{} {}</b>, limit {}</li>",
                g.key,
                g.title,
                c.quantity,
                c.value.map(fmt_num).unwrap_or_else(|| "none".into()),
                escape_html(c.unit),
                c.limit
            ))
        })
        .collect();
    if !decided.is_empty() {
        let _ = writeln!(h, "<p>Decided by:</p>\n<ul class=\"decided\">\n{}\n</ul>", decided.join("\n"));
    }
    h.push_str("<div class=\"scroll\"><table id=\"requirements-table\" class=\"requirements\">\n<thead><tr><th scope=\"col\">checked quantity</th><th scope=\"col\">unit</th><th scope=\"col\">value [unit]</th><th scope=\"col\">limit [unit]</th><th scope=\"col\">margin [unit]</th><th scope=\"col\">margin [% of limit]</th><th scope=\"col\">verdict</th></tr></thead>\n");
    for g in &groups {
        let decisive = g.decisive();
        let _ = writeln!(
            h,
            "<tbody id=\"req-{}\">\n<tr class=\"req-head {}\"><th colspan=\"7\" scope=\"rowgroup\">{} {}<div class=\"definition muted\">{}</div></th></tr>",
            g.key,
            pass_class(g.pass),
            g.title,
            badge(g.pass),
            g.definition
        );
        for (i, c) in g.checks.iter().enumerate() {
            let is_decisive = decisive == Some(i);
            let value = c.value.map(fmt_num).unwrap_or_else(|| "none".into());
            let value = if is_decisive { format!("<mark class=\"decisive\">{value}</mark>") } else { value };
            let _ = writeln!(
                h,
                "<tr class=\"check {}{}\"{}><td class=\"quantity\">{}<div class=\"muted small\">{}</div></td><td>{}</td><td class=\"num value\">{}</td><td class=\"num limit\">{}</td><td class=\"num margin\">{}</td><td class=\"num\">{}</td><td class=\"verdict {}\">{}</td></tr>",
                pass_class(c.pass),
                if is_decisive { " decisive" } else { "" },
                if is_decisive { format!(" id=\"decisive-{}\"", g.key) } else { String::new() },
                c.quantity,
                c.detail,
                escape_html(c.unit),
                value,
                c.limit,
                c.margin.map(fmt_margin).unwrap_or_else(|| "&mdash;".into()),
                c.margin_pct.map(fmt_margin).unwrap_or_else(|| "&mdash;".into()),
                pass_class(c.pass),
                if c.pass { "PASS" } else { "FAIL" },
            );
        }
        h.push_str("</tbody>\n");
    }
    h.push_str("</table></div>\n<p class=\"note\">Margin = limit &minus; value for an upper limit, value &minus; limit for a lower one: positive inside the limit, negative beyond it.");
    if failed > 0 {
        h.push_str(" The <mark class=\"decisive\">marked</mark> value of a failing requirement is its failing quantity furthest beyond the limit, relative to the limit: it decides the failure.");
    }
    h.push_str("</p>\n");
}

fn pass_class(pass: bool) -> &'static str {
    if pass { "pass" } else { "fail" }
}

fn badge(pass: bool) -> &'static str {
    if pass { "<span class=\"badge pass\">PASS</span>" } else { "<span class=\"badge fail\">FAIL</span>" }
}

fn mode_words(m: RunMode) -> &'static str {
    match m {
        RunMode::OpenLoop => "open loop, a constant generalized force",
        RunMode::OpenLoopThrusters => "open loop, constant thruster commands",
        RunMode::ClosedLoop => "closed loop, the centralized controller",
    }
}

fn reference_words(r: ReferenceKind) -> &'static str {
    match r {
        ReferenceKind::Trajectory => "trajectory (the minimum-snap mission)",
        ReferenceKind::Setpoint => "set point (a fixed target from the start)",
    }
}

fn allocation_words(a: AllocationMethod) -> &'static str {
    match a {
        AllocationMethod::PseudoInverse => "pseudo-inverse of T_a, then clipping to the limits (the paper's method)",
        AllocationMethod::Constrained => "constrained least squares within the thrust limits (box QP)",
    }
}

fn on_off(b: bool) -> &'static str {
    if b { "on" } else { "off" }
}

fn render_settings(h: &mut String, s: &RunSummary) {
    let mut rows = vec![
        ("mode", mode_words(s.mode).to_string()),
        ("duration [s]", fmt_num(s.duration)),
        ("step dt [s]", fmt_num(s.dt)),
        ("steps", s.steps.to_string()),
        ("mass of the combined body [kg]", fmt_num(s.mass)),
    ];
    rows.extend(environment_rows(&s.environment));
    if let Some(c) = &s.closed_loop {
        rows.extend(closed_loop_settings(c));
    }
    key_value_table(h, "settings", &rows);
}

/// The water of the run: its model (current, sea state, seabed) and what the run met at `O`.
fn environment_rows(e: &crate::app::summary::EnvironmentSummary) -> Vec<(&'static str, String)> {
    let mut rows = vec![("environment", escape_html(&e.description))];
    if let Some(w) = &e.waves {
        let gamma = w.gamma.map(|g| format!(", gamma {}", fmt_num(g))).unwrap_or_default();
        let crest = if w.spreading == 0.0 {
            "long-crested".to_string()
        } else {
            format!("cos^2s spreading, s = {}", fmt_num(w.spreading))
        };
        rows.push((
            "sea state",
            format!(
                "{} Hs {} m, Tp {} s{gamma}, toward {} deg from north, {crest}; {} components (seed {}), realised Hs {} m, shortest wavelength {} m",
                w.spectrum,
                fmt_num(w.hs),
                fmt_num(w.tp),
                fmt_num(w.direction_deg),
                w.components,
                w.seed,
                fmt_num(w.discrete_hs),
                fmt_num(w.shortest_wavelength)
            ),
        ));
    }
    let a = &e.at_origin;
    rows.push((
        "water met at O",
        format!(
            "current up to {} m/s (mean north {}, east {}, down {}); surface elevation {} to {} m (std {} m)",
            fmt_num(a.max_current_speed),
            fmt_num(a.mean_current[0]),
            fmt_num(a.mean_current[1]),
            fmt_num(a.mean_current[2]),
            fmt_num(a.elevation_min),
            fmt_num(a.elevation_max),
            fmt_num(a.elevation_std)
        ),
    ));
    rows
}

fn closed_loop_settings(c: &ClosedLoopSummary) -> Vec<(&'static str, String)> {
    let v = c.current_assumed_by_controller;
    let mut rows = vec![
        ("reference", reference_words(c.reference).to_string()),
        ("thrust allocation", escape_html(allocation_words(c.allocation))),
        (
            "feedforward",
            format!(
                "restoring (net hydrostatic force): {}; model (force of the desired motion): {}",
                on_off(c.feedforward.restoring),
                on_off(c.feedforward.model)
            ),
        ),
        (
            "current assumed by the controller, NED [m/s]",
            format!("north {}, east {}, down {}", fmt_num(v[0]), fmt_num(v[1]), fmt_num(v[2])),
        ),
    ];
    let feasibility = match &c.feasibility {
        None => "not checked".to_string(),
        Some(f) if f.feasible => "the thrusters can produce the mission's demand at every sample".to_string(),
        Some(f) => {
            let v = f.violations();
            if v.is_empty() {
                "the demand cannot be allocated jointly at every sample (see summary.json)".to_string()
            } else {
                format!("not feasible: {}", escape_html(&v.join("; ")))
            }
        }
    };
    rows.push(("feasibility check before the run", feasibility));
    if c.perturbation.is_some() {
        rows.push(("plant", "perturbed (robustness run; see summary.json)".to_string()));
    }
    rows
}

/// A two-column table of (name, value HTML) rows.
fn key_value_table(h: &mut String, id: &str, rows: &[(&str, String)]) {
    let _ = writeln!(h, "<div class=\"scroll\"><table id=\"{id}\">");
    for (k, v) in rows {
        let _ = writeln!(h, "<tr><th scope=\"row\">{}</th><td class=\"text\">{v}</td></tr>", escape_html(k));
    }
    h.push_str("</table></div>\n");
}

/// A column of a table: its header text and the cell class.
struct Col {
    head: &'static str,
    class: &'static str,
}

impl Col {
    /// A right-aligned number.
    fn num(head: &'static str) -> Self {
        Col { head, class: "num" }
    }
    /// Short text.
    fn plain(head: &'static str) -> Self {
        Col { head, class: "" }
    }
    /// Text that may wrap.
    fn text(head: &'static str) -> Self {
        Col { head, class: "text" }
    }
}

/// A table with a header row and rows of cells (already escaped HTML), inside a box that
/// scrolls when the table is wider than the page.
/// `groups` (text, number of columns) adds a row above the headers that spans columns sharing a
/// unit; empty: none.
fn table(h: &mut String, id: &str, groups: &[(&str, usize)], cols: &[Col], rows: &[Vec<String>]) {
    let _ = write!(h, "<div class=\"scroll\"><table id=\"{id}\">\n<thead>");
    if !groups.is_empty() {
        h.push_str("<tr class=\"groups\">");
        for (g, n) in groups {
            let _ = write!(h, "<th scope=\"colgroup\" colspan=\"{n}\">{}</th>", escape_html(g));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("<tr>");
    for c in cols {
        let _ = write!(h, "<th scope=\"col\">{}</th>", escape_html(c.head));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        h.push_str("<tr>");
        for (v, c) in r.iter().zip(cols) {
            if c.class.is_empty() {
                let _ = write!(h, "<td>{v}</td>");
            } else {
                let _ = write!(h, "<td class=\"{}\">{v}</td>", c.class);
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody>\n</table></div>\n");
}

fn render_metrics(h: &mut String, m: &Metrics, events: &[NamedEvent], impact: Option<&[FailureImpact]>) {
    let e = escape_html;
    let o = |v: Option<f64>| v.map(fmt_num).unwrap_or_else(|| "&mdash;".into());
    let axes: Vec<Vec<String>> = m
        .axes
        .iter()
        .map(|a| {
            vec![
                axis_cell(a.axis, if a.moving { "moving" } else { "holding" }),
                fmt_num(a.travel),
                fmt_num(a.tolerance),
                fmt_num(a.judged_max_error),
                fmt_num(a.max_abs_error),
                o(a.max_abs_error_after_settling),
                fmt_num(a.rms_error),
                fmt_num(a.time_of_max_error),
                o(a.settling_time),
                o(a.max_error_pct_of_travel),
                fmt_num(a.overshoot_pct),
                if a.within_tolerance { "yes".into() } else { "no".into() },
            ]
        })
        .collect();
    h.push_str("<h3>Tracking per axis</h3>\n");
    table(
        h,
        "axes",
        &[("", 1), (UNIT_M_RAD, 6), ("[s]", 2), ("[% of travel]", 2), ("", 1)],
        &[
            Col::plain("axis [unit], desired value"),
            Col::num("travel"),
            Col::num("band ±"),
            Col::num("judged max |e|"),
            Col::num("max |e|, every sample"),
            Col::num("max |e| after settling"),
            Col::num("RMS e"),
            Col::num("t of max |e|"),
            Col::num("settling time after the motion"),
            Col::num("judged max |e|"),
            Col::num("overshoot"),
            Col::plain("within band"),
        ],
        &axes,
    );
    h.push_str("<p class=\"note\">The judged max |e| is the one the tracking requirement uses: after settling for a set-point run whose axis settles, else over every sample. &mdash;: not applicable (axis not moving, run judged on every sample, or never settled).</p>\n");

    h.push_str("<h3>Attitude and control effort</h3>\n");
    table(
        h,
        "effort",
        &[],
        &[
            Col::num("max |roll| [deg]"),
            Col::num("max |pitch| [deg]"),
            Col::num("thrust impulse Σ|f| dt [N s]"),
            Col::num("RMS thrust [N]"),
        ],
        &[vec![
            fmt_num(m.max_abs_roll_deg),
            fmt_num(m.max_abs_pitch_deg),
            fmt_num(m.control_effort.thrust_impulse),
            fmt_num(m.control_effort.rms_thrust),
        ]],
    );

    h.push_str("<h3>Thrusters</h3>\n");
    let mut any_over = false;
    let th: Vec<Vec<String>> = m
        .thrusters
        .iter()
        .map(|t| {
            let pct = t.peak_fraction_of_limit * 100.0;
            let over = t.peak_fraction_of_limit > 1.0;
            any_over |= over;
            vec![
                e(&t.name),
                fmt_num(t.min),
                fmt_num(t.max),
                fmt_num(t.peak_reverse_thrust),
                fmt_num(t.peak_forward_thrust),
                if over { format!("<span class=\"over\">{}*</span>", fmt_num(pct)) } else { fmt_num(pct) },
                fmt_num(t.near_limit_fraction * 100.0),
                fmt_num(t.saturated_fraction * 100.0),
            ]
        })
        .collect();
    table(
        h,
        "thrusters",
        &[("", 1), ("bollard limit", 2), ("peak delivered thrust", 3), ("share of samples [%]", 2)],
        &[
            Col::plain("thruster"),
            Col::num("reverse [N]"),
            Col::num("forward [N]"),
            Col::num("reverse [N]"),
            Col::num("forward [N]"),
            Col::num("[% of limit]"),
            Col::num("delivered ≥ 95% of limit"),
            Col::num("saturated"),
        ],
        &th,
    );
    let _ = writeln!(
        h,
        "<p class=\"note\">{}Delivered thrust depends on the advance ratio J<sub>a</sub> = V<sub>a</sub>/(n D) (the inflow, eq. 1.8), so it can exceed the bollard limit (the thrust at zero inflow) while the shaft speed stays inside its limit. <b>Saturated</b> means the shaft speed or the commanded force is at its limit; it is not judged on the delivered force. Reverse thrust is negative; 0: the thruster never pushed that way.</p>",
        if any_over { "* Above 100%: " } else { "" }
    );

    if !m.connections.is_empty() {
        h.push_str("<h3>Connections</h3>\n");
        let cs: Vec<Vec<String>> = m
            .connections
            .iter()
            .map(|c| {
                vec![
                    e(&c.name),
                    o(c.rated_force),
                    o(c.rated_moment),
                    fmt_num(c.peak_force),
                    fmt_num(c.peak_moment),
                    fmt_num(c.joint_peak_force),
                    fmt_num(c.joint_peak_moment),
                    o(c.utilisation.map(|u| u * 100.0)),
                    match c.governing_end {
                        Some(ArmEnd::Root) => "root".into(),
                        Some(ArmEnd::Joint) => "joint".into(),
                        None => "&mdash;".into(),
                    },
                    o(c.time_of_max_utilisation),
                ]
            })
            .collect();
        table(
            h,
            "connections",
            &[
                ("", 1),
                ("rating", 2),
                ("peak at the root (payload side)", 2),
                ("peak at the joint (vehicle side)", 2),
                ("max |F|/F_r + |M|/M_r", 3),
            ],
            &[
                Col::plain("connection"),
                Col::num("|F| [N]"),
                Col::num("|M| [N m]"),
                Col::num("|F| [N]"),
                Col::num("|M| [N m]"),
                Col::num("|F| [N]"),
                Col::num("|M| [N m]"),
                Col::num("[% of rating]"),
                Col::plain("at"),
                Col::num("t [s]"),
            ],
            &cs,
        );
        if m.connections.iter().any(|c| c.utilisation.is_none()) {
            h.push_str("<p class=\"note\">&mdash;: no rating given.</p>\n");
        }
    }

    if !events.is_empty() {
        h.push_str("<h3>Events</h3>\n");
        let rows: Vec<Vec<String>> = events.iter().map(|ev| vec![fmt_num(ev.time), e(&ev.describe())]).collect();
        table(h, "events", &[], &[Col::num("t [s]"), Col::text("event")], &rows);
    }
    if let Some(impact) = impact {
        h.push_str("<h3>Cost of the thruster failures</h3>\n");
        let rows: Vec<Vec<String>> = impact
            .iter()
            .map(|f| {
                vec![
                    axis_cell(f.axis, ""),
                    fmt_num(f.tolerance),
                    fmt_num(f.max_abs_error_without_failure),
                    fmt_num(f.max_abs_error_with_failure),
                    fmt_num(f.tolerance_used_pct_without_failure),
                    fmt_num(f.tolerance_used_pct_with_failure),
                    fmt_num(f.tolerance_lost_pct),
                ]
            })
            .collect();
        table(
            h,
            "failure-impact",
            &[("", 1), (UNIT_M_RAD, 3), ("[% of band]", 3)],
            &[
                Col::plain("axis [unit]"),
                Col::num("band ±"),
                Col::num("max |e| without the failures"),
                Col::num("max |e| with them"),
                Col::num("band used without"),
                Col::num("band used with"),
                Col::num("band lost"),
            ],
            &rows,
        );
    }
}

/// An axis with its unit and a note under it: `x [m]`.
fn axis_cell(axis: crate::base::dof::Axis, note: &str) -> String {
    let note = if note.is_empty() { String::new() } else { format!("<br><span class=\"muted small\">{note}</span>") };
    format!("<b>{axis}</b> [{}]{note}", axis.unit())
}

/// The unit of an axis column: the header of a column group.
const UNIT_M_RAD: &str = "[m for x, y, z; rad for psi]";

/// A margin: 4 significant digits, `+` before a positive value.
fn fmt_margin(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return fmt_num(v);
    }
    let a = v.abs();
    let s = if (1e-3..1e6).contains(&a) {
        let d = (3 - a.log10().floor() as i32).clamp(0, 9) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        format!("{v:.3e}")
    };
    if v > 0.0 { format!("+{s}") } else { s }
}

/// A number for tables: 0 as `0`, moderate magnitudes with 6 significant digits, others in
/// exponent form.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return v.to_string();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let d = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        format!("{v:.4e}")
    }
}

fn render_body(h: &mut String, b: &BodyModel) {
    let v3 = |v: &Vector3| format!("[{}, {}, {}]", fmt_num(v[0]), fmt_num(v[1]), fmt_num(v[2]));
    let _ = write!(
        h,
        "<div class=\"scroll\"><table id=\"hydrostatics\">\n<tr><th>mass</th><td class=\"num\">{} kg</td></tr>\n<tr><th>weight W</th><td class=\"num\">{} N</td></tr>\n<tr><th>buoyancy B</th><td class=\"num\">{} N</td></tr>\n<tr><th>W - B</th><td class=\"num\">{} N</td></tr>\n<tr><th>centre of gravity r_g (body axes)</th><td class=\"num\">{} m</td></tr>\n<tr><th>centre of buoyancy r_b (body axes)</th><td class=\"num\">{} m</td></tr>\n</table></div>\n",
        fmt_num(b.mass),
        fmt_num(b.weight),
        fmt_num(b.buoyancy),
        fmt_num(b.weight - b.buoyancy),
        v3(&b.r_g),
        v3(&b.r_b),
    );
    h.push_str(
        "<p class=\"muted\">Matrices about the body origin, body axes, DOF order u, v, w, p, q, r; hydrodynamic matrices carry the positive (model) sign.</p>\n",
    );
    for (name, unit, m) in [
        ("M_RB (rigid-body mass)", "kg, kg m, kg m^2", &b.m_rb),
        ("M_A (added mass)", "kg, kg m, kg m^2", &b.hydro.added_mass),
        ("D_L (linear damping)", "N s/m, N s, N m s", &b.hydro.linear_damping),
        ("D_Q (quadratic damping coefficients)", "N s^2/m^2, N s^2/m, N m s^2", &b.hydro.quadratic_damping),
    ] {
        render_matrix(h, name, unit, m);
    }
}

fn render_matrix(h: &mut String, name: &str, unit: &str, m: &Matrix6) {
    const DOF: [&str; 6] = crate::base::dof::NU_NAMES;
    let _ = write!(
        h,
        "<h3>{} <span class=\"muted\">[{}]</span></h3>\n<div class=\"scroll\"><table class=\"matrix\">\n<tr><th></th>",
        escape_html(name),
        escape_html(unit)
    );
    for d in DOF {
        let _ = write!(h, "<th>{d}</th>");
    }
    h.push_str("</tr>\n");
    for (i, d) in DOF.iter().enumerate() {
        let _ = write!(h, "<tr><th>{d}</th>");
        for j in 0..6 {
            let _ = write!(h, "<td class=\"num\">{}</td>", fmt_num(m[(i, j)]));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table></div>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_formats() {
        assert_eq!(escape_html("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
        assert_eq!(fmt_num(460.0), "460");
        assert_eq!(fmt_num(0.125), "0.125");
        assert_eq!(fmt_num(1.0e-7), "1.0000e-7");
        assert_eq!(fmt_num(-2.5), "-2.5");
    }
}
