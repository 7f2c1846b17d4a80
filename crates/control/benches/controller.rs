//! Cost of one controller evaluation: platform (Samson law on a line) and 3-link arm (law 19 on
//! the paper's circle), with projections, Frenet matrices, regularized solve and limits.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dnmm_control::{
    ActuatorLimits, ArmGeometry, ArmLaw, Circle, Controller, Line, PlatformPose, SamsonLaw,
    Sensors, Turn,
};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;
use std::hint::black_box;

fn paper_controller(law: ArmLaw) -> Controller {
    Controller::new(
        Box::new(Line::new(Vector2::zeros(), PI / 4.0).unwrap()),
        SamsonLaw::new(1.0, 0.1, 1.0).unwrap(),
        ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap(),
        Box::new(Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap()),
        law,
        1e-3,
        ActuatorLimits::new(Some(3.0), Some(3.0), None, None).unwrap(),
    )
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let sensors = Sensors {
        platform: PlatformPose {
            x_m: 0.3,
            y_m: 1.2,
            theta_rad: 1.9,
        },
        joints_rad: vec![0.2, 0.6, -1.0],
    };
    for (name, law) in [
        (
            "evaluate/orientation",
            ArmLaw::orientation(Matrix2::identity()).unwrap(),
        ),
        (
            "evaluate/no-orientation",
            ArmLaw::no_orientation(1.0, 0.1).unwrap(),
        ),
    ] {
        let ctl = paper_controller(law);
        let state = ctl.initial_state(&sensors);
        c.bench_function(name, |b| {
            b.iter(|| ctl.evaluate(black_box(&sensors), black_box(&state)));
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
