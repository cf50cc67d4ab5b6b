use hauv::record::{Recorder, StepRecord};
use std::path::Path;
struct Probe {
    max_e: [f64; 12],
    sum_nees: f64,
    n: usize,
    max_track: [f64; 4],
    meas: usize,
}
impl Recorder for Probe {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), hauv::base::error::Error> {
        if let Some(n) = r.navigation {
            let e = hauv::sim::navigation_loop::estimation_error(&n.estimate, r.state);
            for i in 0..12 {
                self.max_e[i] = self.max_e[i].max(e[i].abs());
            }
            self.sum_nees += n.nees;
            self.n += 1;
        }
        if let Some(c) = r.control {
            for i in 0..4 {
                self.max_track[i] = self.max_track[i].max(c.error[i].abs());
            }
        }
        self.meas += r.measurements.len();
        Ok(())
    }
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).cloned().unwrap_or("paper-trajectory.toml".into());
    let mut s = hauv::scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(&file)).unwrap();
    if std::env::var("TRUTH").is_err() {
        s.navigation.mode = hauv::navigation::NavigationMode::Ekf;
    }
    if let Some(l) = args.get(2) {
        match l.as_str() {
            "tether" => {
                s.communication.preset = hauv::comms::LinkPreset::Tether;
                s.communication.spec = hauv::comms::LinkSpec::tether();
            }
            "acoustic" => {
                s.communication.spec = hauv::comms::LinkSpec::acoustic();
            }
            _ => {}
        }
    }
    if let Some(q) = args.get(3) {
        let q: f64 = q.parse().unwrap();
        s.navigation.tuning.process_noise = hauv::navigation::ekf::ProcessNoise::new(q, q / 10.0).unwrap();
    }
    if std::env::var("NOBIAS").is_ok() {
        for v in &mut s.navigation.sensors {
            for sp in v.iter_mut() {
                match sp {
                    hauv::navigation::SensorSpec::Depth(d) => {
                        d.bias_std = 0.0;
                    }
                    hauv::navigation::SensorSpec::Ahrs(a) => {
                        a.gyro_bias_std = 0.0;
                        a.gyro_bias_walk = 0.0;
                    }
                    _ => {}
                }
            }
        }
    }
    if let Ok(w) = std::env::var("WD") {
        s.environment = hauv::environment::Environment::new(
            s.environment.current().clone(),
            s.environment.waves().cloned(),
            w.parse().unwrap(),
        )
        .unwrap();
    }
    let p = hauv::app::plant(&s, None).unwrap();
    let (fleet, cfg) = (s.fleet().unwrap(), s.closed_loop().unwrap());
    let mut d = hauv::app::run::closed_loop_driver(&s, cfg, fleet, &p, [0.0; 4], true).unwrap();
    let mut pr = Probe { max_e: [0.0; 12], sum_nees: 0.0, n: 0, max_track: [0.0; 4], meas: 0 };
    let t0 = std::time::Instant::now();
    let r = hauv::sim::simulate(&p, Some(fleet), hauv::app::run::clock(&s), &s.initial, &mut d, &mut pr);
    let el = t0.elapsed();
    println!("result ok={} {:?}", r.is_ok(), r.err());
    println!("steps {} time {:?} per step {:.2} us", pr.n, el, el.as_secs_f64() / pr.n as f64 * 1e6);
    println!("max est err {:?}", pr.max_e.map(|v| (v * 1e4).round() / 1e4));
    println!("mean NEES {:.2}  measurements {}", pr.sum_nees / pr.n as f64, pr.meas);
    println!("max track err x y z psi {:?}", pr.max_track);
    let rep = d.navigation_report();
    println!("{:?}", rep.ekf);
    for c in &rep.channels {
        println!(
            "ch {}->{} {:?} delivered {} lost {} maxlat {:?}",
            c.from, c.to, c.payload, c.stats.delivered, c.stats.lost, c.stats.max_latency
        );
    }
    println!("taken {} delivered {} safe {}", rep.measurements_taken, rep.measurements_delivered, rep.safe_state_time);
}
