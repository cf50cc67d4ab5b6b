//! The closed loop: the paper's 3000-step mission without output (the engine with a no-op
//! recorder), and with the streaming metrics (connection loads included), with the paper's
//! controller and with the improved one, and the paper mission in a Gauss-Markov current and in
//! sea state 4 (the flow sampled at every part in every RK4 stage), and on sensors and the EKF
//! (`paper-trajectory-realistic`: with the ideal link, with its tether, and with the acoustic
//! link).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hauv::analysis::RunMetrics;
use hauv::app::run::{clock, closed_loop_driver, metrics_spec, plant};
use hauv::record::NoRecorder;
use hauv::scenario::load;
use hauv::sim::simulate;

fn bench(c: &mut Criterion) {
    for (name, file) in [
        ("paper", "paper-trajectory.toml"),
        ("improved", "improved-trajectory.toml"),
        ("current_gm", "paper-trajectory-current-gm.toml"),
        ("sea_state_4", "paper-trajectory-sea-state-4.toml"),
        ("ekf_ideal_link", "paper-trajectory-realistic.toml"),
        ("ekf_tether", "paper-trajectory-realistic.toml"),
        ("ekf_acoustic", "paper-trajectory-acoustic.toml"),
    ] {
        let mut s = load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap();
        if name == "ekf_ideal_link" {
            s.communication = hauv::comms::CommunicationSettings::default();
        }
        s.duration = 30.0;
        let p = plant(&s, None).unwrap();
        let fleet = s.fleet().unwrap();
        let cfg = s.closed_loop().unwrap();
        c.bench_function(&format!("mission_3000_steps_{name}"), |b| {
            b.iter(|| {
                let mut d = closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true).unwrap();
                simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut NoRecorder).unwrap()
            })
        });
        let spec = metrics_spec(&s, cfg, fleet);
        c.bench_function(&format!("mission_3000_steps_{name}_metrics"), |b| {
            b.iter(|| {
                let mut d = closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true).unwrap();
                let mut m = RunMetrics::new(spec.clone());
                simulate(&p, Some(fleet), clock(&s), &s.initial, &mut d, &mut m).unwrap();
                m.finish().unwrap()
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
