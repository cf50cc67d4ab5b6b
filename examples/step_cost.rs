//! The cost of one closed-loop step of `paper-trajectory-realistic` in each navigation mode:
//! `truth` (the controller on the true state), `ideal` (sensors and the EKF, an ideal link),
//! `tether` and `acoustic` (the scenario's links), and of `paper` (the paper's mission,
//! `paper-trajectory.toml`, the Performance table's reference row), without output (the
//! engine with a no-op recorder), as the criterion bench `benches/closed_loop.rs` runs it.
//! Prints the best time per step over the repetitions; `scripts/step-cost.sh` runs it under
//! callgrind for instruction counts, which a loaded machine does not change.
//!
//! ```sh
//! cargo run --release --example step_cost -- ideal          # MODE [DURATION_S [REPETITIONS]]
//! ```

use std::path::Path;

use hauv::app::run::{clock, closed_loop_driver, plant};
use hauv::comms::CommunicationSettings;
use hauv::navigation::NavigationMode;
use hauv::record::NoRecorder;
use hauv::scenario::load;
use hauv::sim::simulate;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "ideal".into());
    let duration: f64 = args.next().map_or(Ok(30.0), |d| d.parse())?;
    let repetitions: usize = args.next().map_or(Ok(1), |r| r.parse())?;
    let file = match mode.as_str() {
        "acoustic" => "paper-trajectory-acoustic.toml",
        "paper" => "paper-trajectory.toml",
        _ => "paper-trajectory-realistic.toml",
    };
    let mut s = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file))?;
    match mode.as_str() {
        "truth" => {
            s.navigation.mode = NavigationMode::Truth;
            s.communication = CommunicationSettings::default();
        }
        "ideal" => s.communication = CommunicationSettings::default(),
        "tether" | "acoustic" | "paper" => {}
        other => return Err(format!("mode must be truth, ideal, tether, acoustic or paper, got {other}").into()),
    }
    s.duration = duration;
    let p = plant(&s, None)?;
    let fleet = s.fleet().ok_or("the scenario has no fleet")?;
    let cfg = s.closed_loop().ok_or("the scenario is not closed-loop")?;
    let mut best = f64::INFINITY;
    for _ in 0..repetitions.max(1) {
        let t0 = std::time::Instant::now();
        let mut d = closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true)?;
        simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut NoRecorder)?;
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!("{mode}: {} steps, best {:.3} us per step", s.steps(), best / s.steps() as f64 * 1e6);
    Ok(())
}
