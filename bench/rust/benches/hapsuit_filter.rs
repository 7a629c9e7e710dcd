//! Time per update of hapsuit's own orientation filter against the paper's, on the same 9-axis
//! samples in one run (issue 8: at most 2× the paper's time). Prints the ratio. Times are the
//! thread's CPU time (`common/cpu_time.rs`), so a machine shared with other jobs gives a quiet one's.
//!
//! The input: 20 s at BROAD's 285.714 Hz of a sensor turning about all axes at up to ~300 °/s,
//! with gyroscope bias, accelerometer bursts and a hard-iron offset, so every branch runs.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
#[path = "common/cpu_time.rs"]
mod cpu_time;
use cpu_time::{thread_cpu_ns, ThreadCpuTime};
use hapsuit_core::orientation::{build, Method, OrientationEstimator, Params};
use nalgebra::{UnitQuaternion, Vector3};

const RATE_HZ: f64 = 285.714;

type Sample = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

fn samples() -> Vec<Sample> {
    let dt = 1.0 / RATE_HZ;
    let mut q = UnitQuaternion::identity();
    (0..(20.0 * RATE_HZ) as usize)
        .map(|k| {
            let t = k as f64 * dt;
            let w = Vector3::new((1.3 * t).sin() * 4.0, (0.7 * t + 1.0).cos() * 3.0, (0.4 * t).sin() * 2.0);
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let burst = if (t % 3.0) < 0.2 { Vector3::new(15.0, -8.0, 3.0) } else { Vector3::zeros() };
            let acc = q.inverse() * Vector3::new(0.0, 0.0, 9.81) + burst;
            let mag = q.inverse() * Vector3::new(20.0, 0.0, -40.0) + Vector3::new(5.0, -3.0, 2.0);
            (w + Vector3::new(0.01, -0.02, 0.005), acc, mag)
        })
        .collect()
}

/// All samples through a new estimator of `method`; returns a value so nothing is optimised out.
fn run(method: Method, input: &[Sample]) -> f64 {
    let mut e = build(method, &Params::new()).expect("defaults are valid");
    let mut sum = 0.0;
    for (g, a, m) in input {
        e.update(g, a, Some(m), 1.0 / RATE_HZ);
        sum += e.orientation().w;
    }
    sum
}

/// The best of several timed runs [ns per update], both methods interleaved.
fn ns_per_update(input: &[Sample]) -> (f64, f64) {
    let (mut paper, mut ours) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..15 {
        for (m, best) in [(Method::Paper, &mut paper), (Method::Hapsuit, &mut ours)] {
            let t0 = thread_cpu_ns();
            black_box(run(m, black_box(input)));
            *best = best.min((thread_cpu_ns() - t0) as f64 / input.len() as f64);
        }
    }
    (paper, ours)
}

fn bench(c: &mut Criterion<ThreadCpuTime>) {
    let input = samples();
    let mut g = c.benchmark_group("orientation update, 9-axis, 285.714 Hz");
    g.throughput(Throughput::Elements(input.len() as u64));
    for m in [Method::Paper, Method::Hapsuit] {
        g.bench_function(m.name(), |b| b.iter(|| run(m, black_box(&input))));
    }
    g.finish();
    let (paper, ours) = ns_per_update(&input);
    println!("time per update: paper {paper:.0} ns, hapsuit {ours:.0} ns; hapsuit/paper = {:.2}× (goal ≤ 2×)", ours / paper);
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = bench
}
criterion_main!(benches);
