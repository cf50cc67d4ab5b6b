//! The closed loop's per-step work does not touch the heap: a run of 3000 steps allocates as
//! often as a run of 300 (setup only), counted with a global allocator.

use std::path::Path;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn closed_loop_steps_allocate_nothing() {
    for file in ["paper-trajectory.toml", "improved-trajectory.toml"] {
        let mut s = hauv::scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap();
        let p = hauv::sim::setup::plant(&s, None).unwrap();
        let prop = s.propulsion.clone().unwrap();
        let count = |steps: f64, s: &mut hauv::scenario::Scenario| {
            s.duration = steps * s.dt;
            let lp = hauv::sim::setup::closed_loop(s, &p, &prop).unwrap();
            let before = allocations();
            let r = lp.run(false).unwrap();
            let n = allocations() - before;
            drop(r);
            n
        };
        let short = count(300.0, &mut s);
        let long = count(3000.0, &mut s);
        assert_eq!(short, long, "{file}: allocations grow with the number of steps ({short} vs {long})");
    }
}
