//! Cost of 1 ms of simulated time of the whole robot (platform, 3-link arm on its 1.7 m mast,
//! two ball gears: 20 bodies, 13 rolling contacts) at a few solver settings, with all four
//! actuators driven: the real-time factor of a physical run is 1 ms over this cost. Beside it,
//! the same robot with its colliders off: the floor its joints set under any contact model.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use dnmm_engine::Engine;
use dnmm_mechanism::SolverSettings;
use dnmm_physics::rapier3d::prelude::Vector;
use dnmm_physics::rigs::robot::driven_robot;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("robot-step");
    group.sample_size(30);
    // One iteration advances 1 ms of simulated time (several steps when dt < 1 ms), so a cost of
    // 50 µs is 20× real time.
    let setting = |dt_s, substeps, pgs_iterations| SolverSettings {
        dt_s,
        substeps,
        pgs_iterations,
        ..SolverSettings::default()
    };
    for settings in [
        SolverSettings::default(),
        setting(1e-3, 12, 6),
        setting(1e-3, 16, 6),
        setting(1e-3, 16, 8),
        setting(5e-4, 16, 4),
        setting(5e-4, 16, 2),
        setting(1e-3, 8, 8),
        setting(5e-4, 16, 1),
        setting(2.5e-4, 8, 1),
        setting(1e-3, 8, 2),
        setting(1e-3, 4, 2),
    ] {
        let label = format!(
            "1ms-of-sim/dt{}ms-{}sub-{}pgs",
            settings.dt_s * 1e3,
            settings.substeps,
            settings.pgs_iterations
        );
        let mut engine = driven_robot(settings).unwrap();
        group.bench_function(&label, |b| b.iter(|| engine.step(1e-3)));
    }
    group.finish();

    // The floor under the default setting: the same robot and drive with every collider off and
    // no gravity, so only its bodies, joints, springs and servos are stepped.
    let mut group = c.benchmark_group("robot-step-without-contacts");
    group.sample_size(30);
    for substeps in [10, 1] {
        let mut engine = driven_robot(setting(1e-3, substeps, 6)).unwrap();
        engine.world.gravity = Vector::ZERO;
        for (_, collider) in engine.world.colliders.iter_mut() {
            collider.set_enabled(false);
        }
        let label = format!("1ms-of-sim/dt1ms-{substeps}sub-6pgs");
        group.bench_function(&label, |b| b.iter(|| engine.step(1e-3)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
