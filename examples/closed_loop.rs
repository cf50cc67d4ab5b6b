//! Load a scenario, run it through the library (no CLI), and print the paper's requirements.
//!
//! ```sh
//! cargo run --release --example closed_loop                          # the paper mission
//! cargo run --release --example closed_loop -- scenarios/improved-trajectory.toml
//! ```

use std::path::PathBuf;

use hauv::app::{RunOptions, run_scenario};
use hauv::record::NoRecorder;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map(PathBuf::from);
    let scenario = hauv::scenario::load_or_default(path.as_deref())?;
    // NoRecorder: no time series is kept; the metrics stream through the run.
    let summary = run_scenario(&scenario, &RunOptions::default(), &mut NoRecorder)?;
    let Some(cl) = &summary.closed_loop else {
        println!("{}: open-loop run, final state {:?}", scenario.name, summary.final_state);
        return Ok(());
    };
    let r = &cl.requirements;
    println!("{} ({} steps of {} s)", scenario.name, summary.steps, summary.dt);
    for c in &r.connection_intact.connections {
        let u = c.utilisation.map(|u| format!("{:.0}% of rating", u * 100.0)).unwrap_or_else(|| "unrated".into());
        println!(
            "  connection {}: root |F| {:.1} N, |M| {:.1} N m; joint |F| {:.1} N, |M| {:.1} N m ({u}, {:?} end)",
            c.name, c.peak_force, c.peak_moment, c.joint_peak_force, c.joint_peak_moment, c.governing_end
        );
    }
    for a in &r.tracking_within_tolerance.axes {
        println!(
            "  {:>3} {:>6}: judged max |e| {:.4} {} of band {:.4} -> {}",
            a.axis.name(),
            if a.moving { "moving" } else { "hold" },
            a.judged_max_error,
            a.axis.unit(),
            a.tolerance,
            if a.pass { "PASS" } else { "FAIL" }
        );
    }
    let att = &r.attitude_stable;
    println!("  attitude: max |roll| {:.2} deg, |pitch| {:.2} deg", att.max_abs_roll_deg, att.max_abs_pitch_deg);
    println!("all requirements met: {}", r.all_met());
    Ok(())
}
