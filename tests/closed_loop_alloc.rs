//! The closed loop's per-step work does not touch the heap: a run of 3000 steps allocates as
//! often as a run of 300 (setup only), counted with a global allocator, with the streaming
//! metrics and the connection loads computed every step; also with sensors, the EKF and the
//! tether or acoustic link.

use std::path::Path;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn closed_loop_steps_allocate_nothing() {
    for file in [
        "paper-trajectory.toml",
        "improved-trajectory.toml",
        "paper-trajectory-realistic.toml",
        "paper-trajectory-acoustic.toml",
    ] {
        let mut s = hauv::scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap();
        let p = hauv::app::plant(&s, None).unwrap();
        let count = |steps: f64, s: &mut hauv::scenario::Scenario| {
            s.duration = steps * s.dt;
            let (fleet, cfg) = (s.fleet().unwrap(), s.closed_loop().unwrap());
            let spec = hauv::app::run::metrics_spec(s, cfg, fleet);
            let mut d = hauv::app::run::closed_loop_driver(s, cfg, fleet, &p, [0.0; 4], true).unwrap();
            let mut m = hauv::analysis::RunMetrics::new(spec);
            let clock = hauv::app::run::clock(s);
            let before = allocations();
            // the engine with the streaming metrics, connection loads included
            hauv::sim::simulate(&p, Some(fleet), clock, &s.initial, &mut d, &mut m).unwrap();
            allocations() - before
        };
        let short = count(300.0, &mut s);
        let long = count(3000.0, &mut s);
        assert_eq!(short, long, "{file}: allocations grow with the number of steps ({short} vs {long})");
    }
}
