//! Wall time of the ideal engine on the paper scenario: 60 s at a 1 kHz control rate (60 001
//! ticks of sense → control → limits → RK4 step), with no output. Target: under 20 ms.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dnmm_engine::{NullSink, RunOptions};
use dnmm_ideal::{IdealEngine, IdealMode};

fn bench(c: &mut Criterion) {
    let (name, text) = dnmm_scenario::builtin("paper-orientation").unwrap();
    let scenario = dnmm_scenario::load_str(&name, text, &[]).unwrap();
    let built = scenario
        .build(&name, dnmm_scenario::Engines::Ideal)
        .unwrap();
    let options = RunOptions {
        duration_s: 60.0,
        control_period_s: 1e-3,
    };
    let mut group = c.benchmark_group("ideal");
    group.sample_size(20);
    for (label, mode, opts) in [
        (
            "paper-60s-1kHz-sampled",
            IdealMode::Sampled { substeps: 1 },
            options,
        ),
        (
            "paper-60s-100Hz-continuous",
            IdealMode::Continuous {
                rtol: 1e-10,
                atol: 1e-12,
            },
            RunOptions {
                control_period_s: 0.01,
                ..options
            },
        ),
    ] {
        group.bench_function(label, |b| {
            b.iter(|| {
                let mut engine = IdealEngine::new(
                    built.controller.arm().clone(),
                    built.initial_pose,
                    &built.initial_joints_rad,
                    mode,
                )
                .unwrap();
                dnmm_engine::run(&mut [&mut engine], &built.controller, &opts, &mut NullSink)
                    .unwrap()
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
