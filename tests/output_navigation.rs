//! The outputs of an EKF run, from synthetic records: the `navigation` figure renders in both
//! formats with its labels and the NEES bounds, a spec that asks for it without the estimate
//! columns is refused, the report gains a navigation section only for EKF runs, and the
//! truth-mode layout of a shipped scenario has no navigation column.

use hauv::analysis::NavigationMetrics;
use hauv::app::summary::NavigationSummary;
use hauv::app::{RunOptions, run_scenario};
use hauv::comms::{CommunicationSettings, LinkPreset, LinkStats};
use hauv::model::kinematics::wrap_to_pi;
use hauv::navigation::{NavigationMode, NavigationSettings, SensorKind};
use hauv::output::plots::{Figure, PlotSpec, render_all};
use hauv::output::report::{ReportInput, render_report};
use hauv::output::{ColumnLayout, TimeSeries};
use hauv::record::NoRecorder;
use hauv::sim::{ChannelPayload, ChannelReport, NavigationReport};

fn layout() -> ColumnLayout {
    ColumnLayout { closed_loop: true, navigation: true, ..Default::default() }
}

fn spec() -> PlotSpec {
    PlotSpec {
        title: "synthetic ekf".into(),
        tolerance: Some(0.05),
        navigation: Some("EKF, sensor seed 7; link acoustic; master V1".into()),
        ..Default::default()
    }
}

/// A filter whose error is a slow sine well inside its shrinking sigma, and a NEES that leaves
/// the 95% band for a while.
fn synthetic(rows: usize) -> TimeSeries {
    let l = layout();
    let mut ts = TimeSeries::new(l.clone(), rows);
    for i in 0..rows {
        let mut row = vec![0.0; l.width()];
        let t = 100.0 * i as f64 / (rows - 1) as f64;
        row[ColumnLayout::T] = t;
        for k in 0..12 {
            let x = 0.1 * t * (k as f64 + 1.0).sqrt();
            let sigma = 0.05 + 0.5 * (-t / 10.0).exp();
            row[l.state(k)] = if k == 5 { 3.1 + 0.01 * t } else { x };
            let est = row[l.state(k)] + sigma * (0.3 * t + k as f64).sin();
            // the filter reports psi wrapped, the truth here runs past +pi
            row[l.estimate(k).unwrap()] = if k == 5 { wrap_to_pi(est) } else { est };
            row[l.variance(k).unwrap()] = sigma * sigma;
        }
        row[l.nees().unwrap()] = if (40.0..50.0).contains(&t) { 30.0 } else { 12.0 + 3.0 * (t * 0.2).sin() };
        ts.push(&row).unwrap();
    }
    ts
}

fn figure<'a>(figs: &'a [Figure], name: &str) -> &'a Figure {
    figs.iter().find(|f| f.name == name).unwrap_or_else(|| panic!("figure {name} missing"))
}

fn has_text(svg: &str, needle: &str) -> bool {
    svg.split("<text").skip(1).any(|chunk| {
        let Some(open_end) = chunk.find('>') else { return false };
        chunk[open_end + 1..chunk.find("</text>").unwrap_or(chunk.len())].contains(needle)
    })
}

#[test]
fn the_navigation_figure_renders_with_bands_and_nees_bounds() {
    let figs = render_all(&synthetic(2001), &spec()).expect("render");
    let f = figure(&figs, "navigation");
    assert!(f.svg.len() > 10_000, "SVG only {} bytes", f.svg.len());
    assert!(!f.svg.contains("NaN"));
    assert!(f.svg.contains("<polygon"), "no shaded 3-sigma band");
    for t in [
        "Navigation",
        "x: estimate vs truth",
        "psi (yaw) [deg]",
        "w (heave) [m/s]",
        "x_hat ± 3 sigma",
        "100.0% of samples inside ± 3 sigma",
        "chi2_12(0.025) = 4.404",
        "chi2_12(0.975) = 23.337",
        "NEES (12 degrees of freedom): 90.0% of samples inside",
        "synthetic ekf",
        "master V1",
    ] {
        assert!(has_text(&f.svg, t), "no <text> containing {t:?}");
    }
    assert!(f.png.len() > 5_000 && f.png.starts_with(b"\x89PNG"));
    // psi crosses +pi in truth (3.1 + 0.01 t): the wrapped error stays inside its band, so the
    // containment is 100% as for the other axes
    assert!(has_text(&f.svg, "psi_hat - psi: 100.0%"));
    // a truth run's spec draws no navigation figure
    let figs = render_all(&synthetic(50), &PlotSpec { navigation: None, ..spec() }).unwrap();
    assert!(figs.iter().all(|f| f.name != "navigation"));
}

#[test]
fn a_navigation_spec_without_estimate_columns_is_refused() {
    let mut ts = TimeSeries::new(ColumnLayout { closed_loop: true, ..Default::default() }, 2);
    ts.push(&vec![0.0; ts.width()]).unwrap();
    let e = render_all(&ts, &spec()).unwrap_err().to_string();
    assert!(e.contains("navigation"), "{e}");
}

fn ekf_summary(mode: NavigationMode, preset: LinkPreset) -> NavigationSummary {
    let mut settings = NavigationSettings::truth(2);
    settings.mode = mode;
    let comm = CommunicationSettings { preset, spec: preset.spec(), master: 0 };
    let stats = LinkStats {
        offered: 20,
        sent: 20,
        delivered: 17,
        lost: 3,
        max_latency: Some(1.4),
        mean_latency: Some(1.2),
        ..Default::default()
    };
    let report = NavigationReport {
        mode,
        ekf: None,
        channels: vec![
            ChannelReport {
                from: 1,
                to: 0,
                payload: ChannelPayload::Sensor { sensor: SensorKind::Usbl, instance: 0 },
                stats,
            },
            ChannelReport { from: 0, to: 1, payload: ChannelPayload::Commands, stats },
        ],
        measurements_taken: 100,
        measurements_delivered: 90,
        safe_state_time: 0.0,
    };
    let mut m = NavigationMetrics::new();
    let stats = (mode == NavigationMode::Ekf).then(|| {
        use hauv::record::Recorder;
        let x = hauv::base::math::Vector12::zeros();
        let tau = hauv::base::math::Vector6::zeros();
        let nav = hauv::record::NavigationRecord {
            estimate: hauv::base::math::Vector12::from_element(0.25),
            variance: hauv::base::math::Vector12::from_element(0.01),
            nees: 12.0,
        };
        m.record(&hauv::record::StepRecord {
            step: 0,
            t: 0.0,
            state: &x,
            tau: &tau,
            thrust: &[],
            saturated: &[],
            control: None,
            detail: None,
            clearance: None,
            water: Default::default(),
            navigation: Some(&nav),
            measurements: &[],
        })
        .unwrap();
        m.finish().unwrap()
    });
    NavigationSummary::new(&settings, &comm, stats.as_ref(), &report, &["V1".into(), "V2".into()]).unwrap()
}

#[test]
fn the_report_has_a_navigation_section_for_ekf_runs_only() {
    let s = hauv::scenario::builtin_default().unwrap();
    let mut summary = run_scenario(&s, &RunOptions::default(), &mut NoRecorder).unwrap();
    let figs = render_all(&synthetic(300), &spec()).unwrap();
    let html = |summary: &hauv::app::RunSummary| {
        render_report(&ReportInput {
            title: "t",
            scenario_name: "n",
            scenario_description: "",
            scenario_source: "<built-in>",
            scenario_text: "",
            summary,
            figures: &figs,
            params: &hauv::scenario::param::ParamLog::default(),
            body: None,
        })
    };
    // truth over an ideal link (today's runs): no section
    assert_eq!(summary.navigation, None);
    for nav in [None, Some(ekf_summary(NavigationMode::Truth, LinkPreset::Ideal))] {
        summary.navigation = nav;
        let h = html(&summary);
        assert!(!h.contains("id=\"navigation") && !h.contains("Link channels"), "truth run shows navigation");
    }
    summary.navigation = Some(ekf_summary(NavigationMode::Ekf, LinkPreset::Acoustic));
    let h = html(&summary);
    for needle in [
        "href=\"#navigation\"",
        "id=\"navigation-settings\"",
        "id=\"navigation-error\"",
        "id=\"navigation-nees\"",
        "id=\"navigation-links\"",
        "V2 -&gt; V1 usbl[0]",
        "V1 -&gt; V2 commands",
        "acoustic (latency 1.0066",
        "rate 0.5 Hz",
    ] {
        assert!(h.contains(needle), "report lacks {needle}");
    }
    // the figure sits in the navigation section, once
    assert_eq!(h.matches("id=\"fig-navigation\"").count(), 1);
    assert!(h.find("id=\"fig-navigation\"").unwrap() < h.find("id=\"figures\"").unwrap());
    // the error table: a constant 0.25 error gives RMS = max = 0.25 on every row
    let table = &h[h.find("id=\"navigation-error\"").unwrap()..];
    let table = &table[..table.find("</table>").unwrap()];
    assert_eq!(table.matches("<td class=\"num\">0.25</td>").count(), 24, "{table}");
    // a truth run over an acoustic link shows its link, without error table
    summary.navigation = Some(ekf_summary(NavigationMode::Truth, LinkPreset::Acoustic));
    let h = html(&summary);
    assert!(h.contains("id=\"navigation-links\"") && !h.contains("id=\"navigation-error\""));
}

#[test]
fn a_truth_scenario_lays_out_no_navigation_column() {
    let s = hauv::scenario::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper-trajectory.toml"
    )))
    .unwrap();
    let l = ColumnLayout::for_scenario(&s);
    assert!(l.closed_loop && !l.navigation);
    assert_eq!(l.nees(), None);
    assert!(PlotSpec::for_scenario(&s).navigation.is_none());
}
