//! Progress display (hidden when stderr is not a terminal or with `--quiet`) and verdict lines.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use crate::analysis::Requirements;
use crate::analysis::metrics::ArmEnd;
use crate::base::error::Error;
use crate::record::{Recorder, StepRecord};

/// Steps between two updates of a [`StepProgress`] bar.
const STEP_UPDATE: usize = 2048;

/// A bar over the simulation's steps with its rate and ETA, fed as a [`Recorder`]; invisible
/// unless stderr is a terminal, and only for runs of more than 20 000 steps (shorter ones end
/// before a bar is worth drawing).
#[derive(Debug)]
pub struct StepProgress {
    bar: Option<ProgressBar>,
}

impl StepProgress {
    /// A bar over `steps` steps (hidden when `quiet`, not a terminal, or a short run).
    pub fn new(quiet: bool, steps: usize) -> Self {
        if quiet || steps <= 20_000 || !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::new(steps as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>10} [{bar:30}] {percent:>3}% simulating, step {human_pos}/{human_len}, ETA {eta}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix("hauv");
        Self { bar: Some(bar) }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Recorder for StepProgress {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        if let Some(b) = &self.bar
            && r.step % STEP_UPDATE == 0
        {
            b.set_position(r.step as u64);
        }
        Ok(())
    }
}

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

/// One line per requirement: `PASS tracking_within_tolerance ...`.
pub fn verdict_lines(r: &Requirements) -> String {
    let mut out = format!("requirements: {}", if r.all_met() { "all met" } else { "NOT all met" });
    let mark = |ok: bool| if ok { "PASS" } else { "FAIL" };
    let c = &r.connection_intact;
    let arms: Vec<String> = c
        .connections
        .iter()
        .map(|a| match (a.utilisation, a.governing_end) {
            (Some(u), Some(ArmEnd::Root)) => format!("{}: {:.0}% of rating (at the root)", a.name, u * 100.0),
            (Some(u), Some(ArmEnd::Joint)) => format!("{}: {:.0}% of rating (at the joint)", a.name, u * 100.0),
            _ => format!("{}: unrated", a.name),
        })
        .collect();
    out.push_str(&format!("\n  {} connection_intact: {}", mark(c.pass), arms.join(", ")));
    let t = &r.tracking_within_tolerance;
    let axes: Vec<String> = t
        .axes
        .iter()
        .map(|a| format!("{}: judged max |e| {:.4} (band {:.4})", a.axis, a.judged_max_error, a.tolerance))
        .collect();
    out.push_str(&format!(
        "\n  {} tracking_within_tolerance ({}%): {}",
        mark(t.pass),
        t.tolerance_fraction * 100.0,
        axes.join(", ")
    ));
    if let Some(s) = &r.submerged {
        out.push_str(&format!(
            "\n  {} submerged: smallest clearance below the surface {:.3} m ({} at t = {:.2} s)",
            mark(s.pass),
            s.min_clearance_m,
            s.part,
            s.time
        ));
    }
    let a = &r.attitude_stable;
    out.push_str(&format!(
        "\n  {} attitude_stable: max |roll| {:.2} deg, |pitch| {:.2} deg (limit {:.0})",
        mark(a.pass),
        a.max_abs_roll_deg,
        a.max_abs_pitch_deg,
        a.limit_deg
    ));
    out
}
