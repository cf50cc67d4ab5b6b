//! Minimum-snap benchmarks: 1-D solve to piecewise coefficients for 1e3..1e6 waypoints
//! (uniform dt = 0.01 s, random values), the paper's 1000-waypoint case, the paper's literal
//! system by banded LU for comparison, and evaluation throughput.
//!
//! Run: `cargo bench --bench trajectory` (a couple of minutes).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use hauv::guidance::minsnap::{self, Workspace};
use hauv::guidance::paper_system::{Scaling, Solver, solve_paper};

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

criterion_group!(benches, solve_scaling, solve_nonuniform, paper_case, evaluation);
criterion_main!(benches);
