//! The paper's two experiments (section 4) under realistic motor bounds, on the ideal and the
//! physical engine in lockstep with the same controller, limits and scenario file
//! (`bounded-orientation`, `bounded-no-orientation`, gravity on, steer-then-follow).
//!
//! Both engines run the full 60 s (no divergence), every command they receive respects the
//! same bounds (|u1|, |u2| ≤ 3 rad/s, |v| ≤ 1.5 m/s, |ω| ≤ 2 rad/s), and the ideal engine
//! meets its targets. The physical robot meets the targets: platform |l| < 1 cm and
//! |θ̃| < 0.01 rad over the last second (its law converges with a time constant of 8.9 s on
//! both engines alike), arm |l_m| < 2 mm over the whole last 10 s (not at one instant: an arm
//! that wanders may pass through the target at t = 60 s), with |θ̃_m| < 0.02 rad (orientation)
//! or ṡ of v2's sign with |ṡ| ≥ 0.8·|v2| over the last 10 s (no orientation). The platform's commands respect the
//! acceleration bounds (1 m/s², 2 rad/s²) on both engines, and the arm's commands do not jump
//! when kernel following takes over from steering; no body comes within a factor ten of
//! the guard's bounds (50 m/s, 5000 rad/s), which lie ten times below Rapier's speed cap (spin
//! is not capped); the drive wheels slip less than 1 % of v after the first 0.1 s (wherever
//! |v| > 0.1 m/s) and the chassis tilts less than 2°. Its error curves stay within RMS 5 mm
//! (l), 2 mm (l_m) and, with orientation, 0.02 rad (θ̃_m) of the ideal ones over the last 30 s:
//! the same scale as the targets, so that the two engines agree, not only both converge.
//! Every rolling contact of the arm stays below its material's static contact limit at the
//! peak normal force of the run: the Hertz pressure `dnmm inspect` gives for the contact at
//! rest, scaled by (peak / rest)^(1/3) as Hertz's law for a fixed pair of spheres says.
//! And the physical robot has no mode of its own: over the last 30 s, between 1 and 100 Hz, its
//! arm error's difference from the ideal engine's has no spectral line above 10 µm, and no wheel
//! or caster load a line above 0.05 % of its mean (in f32, Rapier's rounding of slow rotations
//! let joint 2 ring at 5 Hz: 0.17 mm, and the rear caster's load 0.23 %).
//!
//! Every value a check reads goes through `common::finite`: a NaN, an infinity or an empty
//! cell fails the check (a fold with `f64::max` would drop it), and so does a contact whose
//! peak force reads zero or below its force at rest.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::finite::{cell, finite, max_abs, min, positive};
use common::rows::{Rows, check_contact_pressures, run};
use dnmm_engine::ArmTask;
use dnmm_scenario::Engines;

/// Every tick on both engines, inside the same bounds, and the ideal engine on target.
fn check_bounds_and_ideal(scenario: &str, ideal: &Rows, physical: &Rows) {
    for (name, rows) in [("ideal", ideal), ("physical", physical)] {
        assert_eq!(rows.rows.len(), 60_001, "{scenario} {name}: every tick");
        for (column, bound) in [("u1", 3.0), ("u2", 3.0), ("v", 1.5), ("omega", 2.0)] {
            let peak = max_abs(column, &rows.col(column)).unwrap();
            assert!(
                peak <= bound + 1e-9,
                "{scenario} {name}: |{column}| peaks at {peak} > {bound}"
            );
        }
        // Kernel following takes over from steering without a step: the arm's commands move
        // by at most 5 rad/s² × 1 ms per period as it begins (arm_phase 3 is following).
        let (phase, u1, u2) = (rows.col("arm_phase"), rows.col("u1"), rows.col("u2"));
        let following = |k: usize| (phase[k] - 3.0).abs() < 0.5;
        let entries: Vec<usize> = (1..phase.len() - 1)
            .filter(|&k| following(k) && !following(k - 1))
            .collect();
        assert!(
            scenario == "bounded-orientation" || !entries.is_empty(),
            "{scenario} {name}: kernel following never began"
        );
        for k in entries {
            for j in [k, k + 1] {
                let du = (u1[j] - u1[j - 1]).abs().max((u2[j] - u2[j - 1]).abs());
                assert!(
                    du <= 5e-3 * (1.0 + 1e-9),
                    "{scenario} {name}: the command jumps by {du} rad/s at t = {} s as kernel following begins",
                    j as f64 * 1e-3
                );
            }
        }
        // The platform's accelerations, per 1 ms period (from rest at t = 0).
        for (column, per_s2) in [("v", 1.0), ("omega", 2.0)] {
            let c = rows.col(column);
            let steps: Vec<f64> = std::iter::once(c[0])
                .chain(c.windows(2).map(|w| w[1] - w[0]))
                .collect();
            let peak = max_abs(column, &steps).unwrap() / 1e-3;
            assert!(
                peak <= per_s2 * (1.0 + 1e-9),
                "{scenario} {name}: |d{column}/dt| peaks at {peak} > {per_s2}"
            );
        }
    }
    assert!(ideal.last("l").abs() < 0.01 && ideal.last("theta_err").abs() < 0.01);
    assert!(ideal.last("l_m").abs() < 1e-3, "{scenario}: ideal l_m");
    if scenario == "bounded-orientation" {
        assert!(ideal.last("theta_m_err").abs() < 0.01);
    }
}

/// Ticks in the last `seconds` of a 60 001-row run.
fn tail(rows: &Rows, name: &str, seconds: usize) -> Vec<f64> {
    let c = rows.col(name);
    c[c.len() - seconds * 1000 - 1..].to_vec()
}

fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// The physical targets: the platform's at 60 s (its law converges slowly, with a time
/// constant of 8.9 s, on both engines alike, so over the last second), the arm's over the whole
/// last 10 s (not at one instant: an arm that wanders may pass through the target at t = 60 s);
/// and the RMS difference between the physical and the ideal error curves over the last 30 s.
fn check_physical_targets(scenario: &str, ideal: &Rows, physical: &Rows) {
    let platform = |name: &str| max_abs(name, &tail(physical, name, 1)).unwrap();
    let arm = |name: &str| max_abs(name, &tail(physical, name, 10)).unwrap();
    let gap = |name: &str| rms_difference(&tail(ideal, name, 30), &tail(physical, name, 30));
    eprintln!(
        "{scenario}, physical: platform over the last 1 s max |l| = {:.3e} m, |θ̃| = {:.3e} rad; \
         arm over the last 10 s max |l_m| = {:.3e} m, |θ̃_m| = {:.3e} rad; RMS physical − ideal over the last 30 s: l {:.3e} m, l_m {:.3e} m, \
         θ̃_m {:.3e} rad",
        platform("l"),
        platform("theta_err"),
        arm("l_m"),
        arm("theta_m_err"),
        gap("l"),
        gap("l_m"),
        gap("theta_m_err"),
    );
    // Rapier's speed cap is ten times the guard's 50 m/s; the guard is ten times the fastest
    // body (the arm's tip or the chassis).
    let fastest = max_abs("fastest_speed", &physical.col("fastest_speed")).unwrap();
    let spin = max_abs("fastest_spin", &physical.col("fastest_spin")).unwrap();
    // Drive wheel slip once the platform's ramp has begun, relative to the commanded speed.
    let v = physical.col("v");
    let moving: Vec<usize> = (100..v.len()).filter(|&k| v[k].abs() > 0.1).collect();
    assert!(
        moving.len() > 10_000,
        "{scenario}: the platform moves faster than 0.1 m/s in only {} ms",
        moving.len()
    );
    let mut slip = 0.0_f64;
    for wheel in ["wheel_left_slip", "wheel_right_slip"] {
        let c = physical.col(wheel);
        let ratios: Vec<f64> = moving.iter().map(|&k| c[k] / v[k]).collect();
        slip = slip.max(max_abs(wheel, &ratios).unwrap());
    }
    eprintln!(
        "{scenario}, physical: fastest body {fastest:.2} m/s, fastest spin {spin:.1} rad/s; \
         largest drive-wheel slip after 0.1 s (where |v| > 0.1 m/s, {} ms): {:.2} % of v",
        moving.len(),
        100.0 * slip
    );
    // The casters bear load at rest in every pose (physical_support.rs); the arm's fastest
    // swings may lift one for a moment, which is reported.
    for caster in ["caster_front_force", "caster_rear_force"] {
        let c = physical.col(caster);
        let lifted_ms = c[100..].iter().filter(|f| **f <= 0.0).count();
        eprintln!(
            "{scenario}, physical: {caster} least {:.0} N, most {:.0} N after 0.1 s; off the floor {lifted_ms} ms",
            min(caster, &c[100..]).unwrap(),
            max_abs(caster, &c[100..]).unwrap()
        );
    }
    let tilt = max_abs("roll", &physical.col("roll"))
        .unwrap()
        .max(max_abs("pitch", &physical.col("pitch")).unwrap());
    eprintln!(
        "{scenario}, physical: largest roll or pitch {:.2}°",
        tilt.to_degrees()
    );
    assert!(slip < 0.01, "{scenario}: drive-wheel slip {slip} of v");
    assert!(tilt.to_degrees() < 2.0, "{scenario}: tilt {tilt} rad");
    assert!(fastest < 5.0, "{scenario}: fastest body {fastest} m/s");
    assert!(spin < 500.0, "{scenario}: fastest spin {spin} rad/s");
    assert!(platform("l") < 0.01, "{scenario}: platform |l|");
    assert!(platform("theta_err") < 0.01, "{scenario}: platform |θ̃|");
    assert!(arm("l_m") < 2e-3, "{scenario}: arm |l_m|");
    assert!(gap("l") < 5e-3, "{scenario}: RMS Δl");
    assert!(gap("l_m") < 2e-3, "{scenario}: RMS Δl_m");
    if scenario == "bounded-orientation" {
        assert!(arm("theta_m_err") < 0.02, "{scenario}: arm |θ̃_m|");
        assert!(gap("theta_m_err") < 0.02, "{scenario}: RMS Δθ̃_m");
    } else {
        // The one verdict on the arm's motion along Π (dnmm_engine::ArmTask), from the law the
        // scenario builds.
        let (name, s) = dnmm_sim::load_scenario(Some(scenario), &[]).unwrap();
        let built = s.build(&name, Engines::Ideal).unwrap();
        let task = ArmTask::of(built.controller.arm_law());
        let s = tail(physical, "s_m", 10);
        let rate = (s[s.len() - 1] - s[0]) / 10.0;
        assert!(
            matches!(task, ArmTask::Follow { .. }) && task.moves_as_asked(rate),
            "{scenario}: ṡ over the last 10 s = {rate}, asked {task:?}"
        );
    }
}

/// Amplitude spectrum over 1–100 Hz of `x`, one sample per millisecond: each bin's sinusoid
/// amplitude (Hann window, mean and linear trend removed), at the bins k / T of the window.
fn spectrum(x: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len();
    let nf = n as f64;
    let mid = (nf - 1.0) / 2.0;
    let mean = x.iter().sum::<f64>() / nf;
    let (sxy, sxx) = x.iter().enumerate().fold((0.0, 0.0), |(sxy, sxx), (i, v)| {
        let d = i as f64 - mid;
        (sxy + d * (v - mean), sxx + d * d)
    });
    let slope = sxy / sxx;
    let tau = std::f64::consts::TAU;
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (tau * i as f64 / (nf - 1.0)).cos())
        .collect();
    let y: Vec<f64> = x
        .iter()
        .zip(&window)
        .enumerate()
        .map(|(i, (v, w))| (v - mean - slope * (i as f64 - mid)) * w)
        .collect();
    let gain = 2.0 / window.iter().sum::<f64>();
    let window_s = nf * 1e-3;
    let bins = (window_s.ceil() as usize)..=((100.0 * window_s).floor() as usize);
    bins.map(|k| {
        let (step_sin, step_cos) = (tau * k as f64 / nf).sin_cos();
        let (mut re, mut im, mut c, mut s) = (0.0, 0.0, 1.0, 0.0);
        for v in &y {
            re += v * c;
            im -= v * s;
            (c, s) = (c * step_cos - s * step_sin, s * step_cos + c * step_sin);
        }
        (k as f64 / window_s, gain * re.hypot(im))
    })
    .collect()
}

/// Amplitude of a line of the arm error's difference from the ideal engine's (m): 0.5 % of the
/// 2 mm target.
const MODE_ARM_M: f64 = 10e-6;
/// A wheel or caster load's largest line, as a fraction of its mean load.
const MODE_LOAD_FRACTION: f64 = 5e-4;

/// The largest line of a spectrum: (frequency, amplitude); every amplitude must be finite.
fn largest_line(scenario: &str, what: &str, spectrum: &[(f64, f64)]) -> (f64, f64) {
    assert!(
        spectrum.iter().all(|(_, a)| a.is_finite()),
        "{scenario}: {what} is not finite over the last 30 s"
    );
    spectrum
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

/// No mode of its own: over the last 30 s, between 1 and 100 Hz (below, the path's and the
/// controller's own motion), the physical arm error's difference from the ideal engine's has no
/// line above [`MODE_ARM_M`], and no line of a wheel's or a caster's load exceeds
/// [`MODE_LOAD_FRACTION`] of its mean (the ideal engine has no loads).
fn check_modes(scenario: &str, ideal: &Rows, physical: &Rows) {
    let difference: Vec<f64> = tail(physical, "l_m", 30)
        .iter()
        .zip(tail(ideal, "l_m", 30))
        .map(|(p, i)| p - i)
        .collect();
    let (f_hz, line_m) = largest_line(scenario, "l_m", &spectrum(&difference));
    eprintln!(
        "{scenario}, modes: largest line of the arm error's difference from the ideal {:.2} µm at {f_hz:.2} Hz (bound {:.0} µm)",
        line_m * 1e6,
        MODE_ARM_M * 1e6
    );
    assert!(
        line_m < MODE_ARM_M,
        "{scenario}: the physical arm error has a line of {line_m} m at {f_hz} Hz that the ideal engine has not"
    );
    for column in [
        "wheel_left_force",
        "wheel_right_force",
        "caster_front_force",
        "caster_rear_force",
    ] {
        let load = tail(physical, column, 30);
        let mean_n = load.iter().map(|v| v.abs()).sum::<f64>() / load.len() as f64;
        let (f_hz, line_n) = largest_line(scenario, column, &spectrum(&load));
        eprintln!(
            "{scenario}, modes: {column} largest line {line_n:.2e} N at {f_hz:.2} Hz, {:.4} % of its mean {mean_n:.0} N (bound {:.2} %)",
            100.0 * line_n / mean_n,
            100.0 * MODE_LOAD_FRACTION
        );
        assert!(
            line_n < MODE_LOAD_FRACTION * mean_n,
            "{scenario}: {column} has a line of {line_n} N at {f_hz} Hz ({mean_n} N mean)"
        );
    }
}

/// The gate the checks read through refuses what a fold with `f64::max` accepted: a NaN among
/// the values (`f64::max` drops it), a missing cell (read as NaN), an infinity, no value at
/// all (the fold's 0), and a zero where a peak force must be.
#[test]
fn the_checks_fail_on_a_nan_a_missing_cell_or_no_value() {
    let with_nan = [0.1, f64::NAN, 0.3];
    let with_missing = [cell("0.1"), cell(""), cell("0.3")];
    let old_max_abs = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(old_max_abs(&with_nan) < 1.0 && old_max_abs(&with_missing) < 1.0);
    assert!(max_abs("slip", &with_nan).is_err());
    assert!(max_abs("slip", &with_missing).is_err());
    assert!(max_abs("slip", &[0.1, f64::INFINITY]).is_err());
    assert!(max_abs("slip", &[]).is_err());
    assert!(min("caster", &with_nan).is_err());
    assert!(positive("peak force", 0.0).is_err());
    assert!(positive("peak force", f64::NAN).is_err());
    assert_eq!(max_abs("slip", &[0.1, -0.3]), Ok(0.3));
    assert_eq!(min("caster", &[0.1, -0.3]), Ok(-0.3));
    let err = finite("tilt", &with_missing).unwrap_err();
    assert!(
        err.contains("tilt") && err.contains("value 1 of 3"),
        "{err}"
    );
}

/// The spectrum reads a sinusoid's amplitude and frequency, on a bin and between two, over a
/// trend and beside a slow swing below its band.
#[test]
fn the_mode_spectrum_reads_a_line_at_its_amplitude() {
    for (f_hz, amplitude) in [(5.0, 2e-6), (24.55, 1e-3)] {
        let x: Vec<f64> = (0..30_001)
            .map(|i| {
                let t = f64::from(i) * 1e-3;
                amplitude * (std::f64::consts::TAU * f_hz * t).sin()
                    + 0.03 * (std::f64::consts::TAU * 0.2 * t).sin()
                    + 0.01 * t
            })
            .collect();
        let (found_hz, found) = largest_line("synthetic", "x", &spectrum(&x));
        assert!(
            (found_hz - f_hz).abs() < 0.04,
            "{found_hz} Hz for {f_hz} Hz"
        );
        // A line between two bins loses at most 15 % to the Hann window (1.42 dB).
        assert!(
            (0.84..=1.01).contains(&(found / amplitude)),
            "{found} for {amplitude} at {f_hz} Hz"
        );
    }
}

#[test]
fn with_orientation_both_engines_run_within_the_bounds_and_the_physical_robot_meets_the_targets() {
    let (ideal, physical) = run("bounded-orientation", &[]);
    check_bounds_and_ideal("bounded-orientation", &ideal, &physical);
    check_physical_targets("bounded-orientation", &ideal, &physical);
    check_contact_pressures("bounded-orientation", &[], &physical);
    check_modes("bounded-orientation", &ideal, &physical);
}

#[test]
fn without_orientation_both_engines_run_within_the_bounds_and_the_physical_robot_meets_the_targets()
{
    let (ideal, physical) = run("bounded-no-orientation", &[]);
    check_bounds_and_ideal("bounded-no-orientation", &ideal, &physical);
    check_physical_targets("bounded-no-orientation", &ideal, &physical);
    check_contact_pressures("bounded-no-orientation", &[], &physical);
    check_modes("bounded-no-orientation", &ideal, &physical);
}
