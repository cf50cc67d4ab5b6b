//! Progress display (hidden when stderr is not a terminal or with `--quiet`) and verdict lines.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::Value;

/// A bar over the stages of a command; invisible unless stderr is a terminal.
#[derive(Debug)]
pub struct Stages {
    bar: Option<ProgressBar>,
}

impl Stages {
    /// A bar for `n` stages (hidden when `quiet` or not a terminal).
    pub fn new(quiet: bool, n: usize) -> Self {
        Self::with_style(quiet, n as u64, "{prefix:>10} [{bar:30}] {pos}/{len} {msg}")
    }

    /// A bar over `n` items with a custom template.
    pub fn with_style(quiet: bool, n: u64, template: &str) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::new(n);
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix("hauv");
        Self { bar: Some(bar) }
    }

    /// Start the next stage.
    pub fn stage(&self, name: &str) {
        if let Some(b) = &self.bar {
            b.set_message(name.to_string());
            b.inc(1);
        }
    }

    /// Advance by one item.
    pub fn inc(&self) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// One line per requirement: `PASS tracking_within_5pct ...`.
pub fn verdict_lines(summary: &Value, pass: bool) -> String {
    let mut out = format!("requirements: {}", if pass { "all met" } else { "NOT all met" });
    if let Some(req) = summary.get("requirements").and_then(|r| r.as_object()) {
        for (name, v) in req {
            let ok = v.get("pass").and_then(|p| p.as_bool()).unwrap_or(false);
            let detail = match name.as_str() {
                "tracking_within_5pct" => v
                    .as_object()
                    .map(|o| {
                        o.iter()
                            .filter_map(|(axis, a)| {
                                let e = a.get("max_abs_error")?.as_f64()?;
                                let tol = a.get("tolerance")?.as_f64()?;
                                Some(format!("{axis}: max |e| {e:.4} (band {tol:.4})"))
                            })
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
                    .unwrap_or_default(),
                "connection_intact" => v
                    .as_object()
                    .map(|o| {
                        o.iter()
                            .filter_map(|(arm, a)| {
                                let u = a.get("utilisation")?.as_f64()?;
                                Some(format!("{arm}: {:.0}% of rating", u * 100.0))
                            })
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
                    .unwrap_or_default(),
                "attitude_stable" => format!(
                    "max |roll| {:.2} deg, |pitch| {:.2} deg (limit {:.0})",
                    v["max_abs_roll_deg"].as_f64().unwrap_or(f64::NAN),
                    v["max_abs_pitch_deg"].as_f64().unwrap_or(f64::NAN),
                    v["limit_deg"].as_f64().unwrap_or(f64::NAN)
                ),
                _ => String::new(),
            };
            out.push_str(&format!("\n  {} {name}: {detail}", if ok { "PASS" } else { "FAIL" }));
        }
    }
    out
}
