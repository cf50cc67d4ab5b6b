//! The closed loop: one step (control, allocation, thrusters, RK4) and the paper's 3000-step
//! mission without output, with the paper's controller and with the improved one.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hauv::scenario::load;
use hauv::sim::setup::{closed_loop, plant};

fn bench(c: &mut Criterion) {
    for (name, file) in [("paper", "paper-trajectory.toml"), ("improved", "improved-trajectory.toml")] {
        let mut s = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap();
        s.duration = 30.0;
        let p = plant(&s, None).unwrap();
        let prop = s.propulsion.clone().unwrap();
        c.bench_function(&format!("mission_3000_steps_{name}"), |b| {
            b.iter(|| closed_loop(&s, &p, &prop).unwrap().run(false).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
