//! Minimum-snap benchmarks: 1-D solve to piecewise coefficients for 1e3..1e6 waypoints
//! (uniform dt = 0.01 s, random values), the paper's 1000-waypoint case, the paper's literal
//! system by banded LU for comparison, and evaluation throughput.
//!
//! `hauv trajectory`'s stages on 10^6 waypoints (issue 11): parse the JSON text, solve, exact
//! peaks, sample and write the CSV (into memory, `std::io::sink`).
//!
//! Run: `cargo bench --bench trajectory` (a couple of minutes); the stages alone:
//! `cargo bench --bench trajectory -- cli_stages`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use hauv::cli::trajectory as cli;
use hauv::guidance::minsnap::{self, Workspace};
use hauv::guidance::paper_system::{Scaling, Solver, solve_paper};
use hauv::guidance::peaks;

fn case(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let t = (0..n).map(|i| i as f64 * 0.01).collect();
    let y = (0..n)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    (t, y)
}

fn solve_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("solve_1d");
    g.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let (t, y) = case(n);
        let mut ws = Workspace::default();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(minsnap::solve_with(black_box(&t), black_box(&y), &[], &mut ws).unwrap()))
        });
    }
    g.finish();
    // Re-planning into existing buffers (no allocation, no page faults on fresh memory).
    let mut g = c.benchmark_group("solve_1d_into_reused_buffers");
    g.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for n in [1_000usize, 1_000_000] {
        let (t, y) = case(n);
        let mut ws = Workspace::default();
        let mut out = minsnap::solve(&t, &y, &[]).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| minsnap::solve_into(black_box(&t), black_box(&y), &[], &mut ws, &mut out).unwrap())
        });
    }
    g.finish();
}

fn solve_nonuniform(c: &mut Criterion) {
    // Same sizes with random interval lengths in [0.3, 1.7] * 0.01 s (no repeated blocks).
    let mut g = c.benchmark_group("solve_1d_nonuniform");
    g.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let (_, y) = case(n);
        let mut t = Vec::with_capacity(n);
        let mut acc = 0.0;
        for (i, v) in y.iter().enumerate() {
            t.push(acc);
            acc += (0.3 + 1.4 * (v + 0.5) * 0.5 + 0.7 * ((i % 7) as f64 / 7.0)) * 0.01;
        }
        let mut ws = Workspace::default();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(minsnap::solve_with(black_box(&t), black_box(&y), &[], &mut ws).unwrap()))
        });
    }
    g.finish();
}

fn paper_case(c: &mut Criterion) {
    let (t, y) = case(1000);
    let mut g = c.benchmark_group("paper_n1000");
    g.sample_size(50).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    let mut ws = Workspace::default();
    g.bench_function("linear_solver", |b| {
        b.iter(|| black_box(minsnap::solve_with(black_box(&t), black_box(&y), &[], &mut ws).unwrap()))
    });
    g.bench_function("literal_system_banded_lu", |b| {
        b.iter(|| black_box(solve_paper(&t, &y, &[], Scaling::RowsByTk, Solver::Banded).unwrap()))
    });
    g.finish();
}

fn evaluation(c: &mut Criterion) {
    let (t, y) = case(1000);
    let p = minsnap::solve(&t, &y, &[]).unwrap();
    // 100 samples per segment, sequential, all derivatives 0..6
    let samples = 99_900;
    let end = p.end();
    let mut g = c.benchmark_group("evaluate");
    g.sample_size(20).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(samples as u64));
    g.bench_function("sequential_cursor_d0_to_d6", |b| {
        b.iter(|| {
            let mut cur = p.cursor();
            let mut acc = 0.0;
            for k in 0..samples {
                let d = cur.eval(end * k as f64 / (samples - 1) as f64);
                acc += d[0] + d[1] + d[2];
            }
            black_box(acc)
        })
    });
    g.bench_function("binary_search_d0_to_d6", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..samples {
                let d = p.eval(end * k as f64 / (samples - 1) as f64);
                acc += d[0] + d[1] + d[2];
            }
            black_box(acc)
        })
    });
    g.finish();
}

/// The stages of `hauv trajectory W.json --out W.csv` on the 10^6-waypoint case of
/// `scripts/trajectory_vs_scipy.py` (1-D, times k * 0.01 s, random values, CSV every 0.01 s).
fn cli_stages(c: &mut Criterion) {
    let n = 1_000_000;
    let (t, y) = case(n);
    let list = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    let text = format!(r#"{{"times": [{}], "values": [{}], "names": ["x"]}}"#, list(&t), list(&y));
    let file = std::path::Path::new("w.json");
    let input = cli::parse(file, &text).unwrap();
    let (traj, names) = cli::build(file, &input).unwrap();
    let times = cli::output_times(file, &input, &traj, 0.01).unwrap();
    let mut g = c.benchmark_group("cli_stages_1e6");
    g.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("parse_json", |b| b.iter(|| black_box(cli::parse(file, black_box(&text)).unwrap())));
    g.bench_function("solve", |b| b.iter(|| black_box(cli::build(file, black_box(&input)).unwrap())));
    g.bench_function("peaks_exact", |b| b.iter(|| black_box(peaks::peaks(black_box(&traj)).unwrap())));
    g.bench_function("check_samples", |b| b.iter(|| traj.check_samples(black_box(&times), 4).unwrap()));
    g.bench_function("sample_and_write_csv", |b| {
        b.iter(|| cli::write_csv(&mut std::io::sink(), &names, black_box(&traj), black_box(&times)).unwrap())
    });
    // the former peaks (grid of the CSV step plus 16 points in every piece shorter than 16 steps)
    g.bench_function("peaks_sampled_before", |b| {
        b.iter(|| black_box(peaks::sampled_peaks(black_box(&traj), 0.01).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, solve_scaling, solve_nonuniform, paper_case, evaluation, cli_stages);
criterion_main!(benches);
