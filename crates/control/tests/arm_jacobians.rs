//! Checks every arm formula against an independent computation.
//!
//! K_l (18) and K_s (20) are computed by the controller in one allocation-free pass that swaps
//! the order of the paper's sums. Here they are compared with central finite differences of the
//! measured Frenet errors (l_m, θ̃_m) and (l_m, s), which only use forward kinematics and the path
//! projection, composed with G2 from (4): for random arms with n = 2..5, random link lengths,
//! gear ratios, configurations and paths of either turning direction. The differences are
//! O(h²) ≈ 1e-10 here, so a tolerance of 1e-6 relative catches any wrong sign or index.
//! The paper's printed 3-pendulum entries are checked against the general form, and forward
//! kinematics against values worked out by hand.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::arm::{ArmGeometry, ArmInput, measure_arm, singular_values, solve_regularized};
use dnmm_control::path::{Circle, Path, Turn};
use nalgebra::{Matrix2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn random_case(rng: &mut ChaCha8Rng, n: usize) -> (ArmGeometry, Vec<f64>, Circle) {
    let links: Vec<f64> = (0..n).map(|_| rng.random_range(0.2..0.8)).collect();
    let ratios: Vec<f64> = (1..n).map(|_| rng.random_range(0.5..2.0)).collect();
    let q: Vec<f64> = (0..n).map(|_| rng.random_range(-PI..PI)).collect();
    let arm = ArmGeometry::new(links, ratios).unwrap();
    let ee = arm.forward_kinematics_m(&q);
    let radius = rng.random_range(0.3..1.0);
    let dist = radius * rng.random_range(0.5..1.5);
    let ang = rng.random_range(-PI..PI);
    let center = ee + dist * Vector2::new(ang.cos(), ang.sin());
    let turn = if rng.random_bool(0.5) {
        Turn::Left
    } else {
        Turn::Right
    };
    let circle = Circle::new(center, radius, turn, rng.random_range(-PI..PI)).unwrap();
    (arm, q, circle)
}

/// (l_m, θ̃_m, s) measured at q, projection warm-started at s0.
fn errors(arm: &ArmGeometry, path: &dyn Path, q: &[f64], s0: f64) -> [f64; 3] {
    let (e, _) = measure_arm(arm, path, q, s0);
    [e.l_m, e.theta_err_rad, e.s_m]
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn k_matrices_equal_finite_difference_jacobians_composed_with_g2() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let h = 1e-6;
    for trial in 0..200 {
        let n = 2 + trial % 4;
        let (arm, q, circle) = random_case(&mut rng, n);
        let s0 = circle.project_global(arm.forward_kinematics_m(&q)).s_m;
        let (_, jac) = measure_arm(&arm, &circle, &q, s0);
        let g2 = arm.g2(&q);
        // d(errors)/du_c = Σ_k ∂errors/∂q_k · G2[k, c]
        for col in 0..2 {
            let mut dq: Vec<f64> = (0..n).map(|k| g2[(k, col)]).collect();
            let scale = dq.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1.0);
            dq.iter_mut().for_each(|v| *v /= scale);
            let plus: Vec<f64> = q.iter().zip(&dq).map(|(a, d)| a + h * d).collect();
            let minus: Vec<f64> = q.iter().zip(&dq).map(|(a, d)| a - h * d).collect();
            let ep = errors(&arm, &circle, &plus, s0);
            let em = errors(&arm, &circle, &minus, s0);
            let fd: Vec<f64> = (0..3)
                .map(|r| (ep[r] - em[r]) / (2.0 * h) * scale)
                .collect();
            let ctx = format!("trial {trial}, n = {n}, column {col}, q = {q:?}");
            assert!(
                close(jac.k_l[(0, col)], fd[0], 1e-6),
                "K_l row l: {} vs {} ({ctx})",
                jac.k_l[(0, col)],
                fd[0]
            );
            assert!(
                close(jac.k_l[(1, col)], fd[1], 1e-6),
                "K_l row θ: {} vs {} ({ctx})",
                jac.k_l[(1, col)],
                fd[1]
            );
            assert!(close(jac.k_s[(0, col)], fd[0], 1e-6), "K_s row l: ({ctx})");
            assert!(
                close(jac.k_s[(1, col)], fd[2], 1e-6),
                "K_s row s: {} vs {} ({ctx})",
                jac.k_s[(1, col)],
                fd[2]
            );
            // End effector Jacobian against differences of forward kinematics.
            let dp = (arm.forward_kinematics_m(&plus) - arm.forward_kinematics_m(&minus))
                / (2.0 * h)
                * scale;
            assert!(
                close(jac.ee_from_u[(0, col)], dp.x, 1e-6)
                    && close(jac.ee_from_u[(1, col)], dp.y, 1e-6),
                "{ctx}"
            );
        }
    }
}

#[test]
fn fast_pass_equals_h_times_g2() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for trial in 0..100 {
        let n = 2 + trial % 6;
        let (arm, q, circle) = random_case(&mut rng, n);
        let p = circle.project_global(arm.forward_kinematics_m(&q));
        let jac = arm.jacobians(&q, &p.frame, p.l_m);
        let k = arm.frenet_h(&q, &p.frame, p.l_m) * arm.g2(&q);
        for c in 0..2 {
            assert!(close(jac.k_l[(0, c)], k[(0, c)], 1e-12));
            assert!(close(jac.k_l[(1, c)], k[(1, c)], 1e-12));
            assert!(close(jac.k_s[(1, c)], k[(2, c)], 1e-12));
        }
    }
}

#[test]
fn printed_three_pendulum_entries_agree_with_the_general_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..50 {
        let (arm, q, circle) = random_case(&mut rng, 3);
        let p = circle.project_global(arm.forward_kinematics_m(&q));
        let jac = arm.jacobians(&q, &p.frame, p.l_m);
        let (l, a) = (arm.link_lengths_m(), arm.gear_ratios());
        let (a2, a3) = (a[0], a[1]);
        let (s1, c1, s2) = (q[0].sin(), q[0].cos(), q[1].sin());
        let tr = p.frame.theta_r_rad;
        let c = p.frame.curvature_per_m;
        let kappa = c / (1.0 - c * p.l_m);
        // Σ_{j ≤ i} θ_j, the reading under which the printed entries are right (docs/paper-conventions.md).
        let phi = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        let cs = |i: usize| l[i] * (tr - phi[i]).cos();
        let sn = |i: usize| l[i] * (tr - phi[i]).sin();
        let k11 = cs(0) + cs(1) + cs(2);
        let k12 = a2 * s1 * (cs(1) + cs(2)) + a3 * s2 * c1 * cs(2);
        let k21 = 1.0 - kappa * (sn(0) + sn(1) + sn(2));
        let k22 = a2 * s1 * (1.0 - kappa * (sn(1) + sn(2))) + a3 * s2 * c1 * (1.0 - kappa * sn(2));
        let printed = Matrix2::new(k11, k12, k21, k22);
        assert!(
            (printed - jac.k_l).abs().max() < 1e-12,
            "{printed} vs {}",
            jac.k_l
        );
        // Printed K_s: first row as K_l; its second row carries an extra factor c(s), i.e. it is
        // the row of θ̇_rm = c·ṡ, not of ṡ. The general form (20) is ṡ; check the relation.
        let ks21 = kappa * (sn(0) + sn(1) + sn(2));
        let ks22 = a2 * s1 * kappa * (sn(1) + sn(2)) + a3 * s2 * c1 * kappa * sn(2);
        assert!((ks21 - c * jac.k_s[(1, 0)]).abs() < 1e-12);
        assert!((ks22 - c * jac.k_s[(1, 1)]).abs() < 1e-12);
        assert!((k11 - jac.k_s[(0, 0)]).abs() < 1e-12 && (k12 - jac.k_s[(0, 1)]).abs() < 1e-12);
    }
}

#[test]
fn forward_kinematics_by_hand() {
    let arm = ArmGeometry::new(vec![1.0, 1.0, 1.0], vec![1.0, 1.0]).unwrap();
    let p = arm.forward_kinematics_m(&[0.0, FRAC_PI_2, -FRAC_PI_2]);
    assert!((p - Vector2::new(2.0, 1.0)).norm() < 1e-12);
    let p = arm.forward_kinematics_m(&[FRAC_PI_2, FRAC_PI_2, FRAC_PI_2]);
    assert!((p - Vector2::new(-1.0, 0.0)).norm() < 1e-12);
    // The paper's start with l = (0.65, 0.65, 0.2): x = 0.65 + 0.65 cos 0.6732 + 0.2 cos(0.6732 − π/3).
    let arm = ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap();
    let q = [0.0, 0.6732, -PI / 3.0];
    let x = 0.65 + 0.65 * 0.6732_f64.cos() + 0.2 * (0.6732 - PI / 3.0).cos();
    let z = 0.65 * 0.6732_f64.sin() + 0.2 * (0.6732 - PI / 3.0).sin();
    assert!((arm.forward_kinematics_m(&q) - Vector2::new(x, z)).norm() < 1e-12);
    assert!((x - 1.3444).abs() < 1e-3 && (z - 0.3321).abs() < 1e-3);
    let pts = arm.joint_points_m(&q);
    assert_eq!(pts.len(), 4);
    assert!((pts[1] - Vector2::new(0.65, 0.0)).norm() < 1e-12);
}

#[test]
fn joint_rates_follow_equation_four() {
    let arm = ArmGeometry::new(vec![0.5; 4], vec![1.5, 0.7, 2.0]).unwrap();
    let q = [0.3, -1.1, 0.8, 2.0];
    let mut rates = [0.0; 4];
    arm.joint_rates(
        &q,
        ArmInput {
            u1_rad_s: 0.4,
            u2_rad_s: -1.3,
        },
        &mut rates,
    );
    let u2 = -1.3;
    let expected = [
        0.4,
        1.5 * q[0].sin() * u2,
        0.7 * q[1].sin() * q[0].cos() * u2,
        2.0 * q[2].sin() * q[0].cos() * q[1].cos() * u2,
    ];
    for (r, e) in rates.iter().zip(expected) {
        assert!((r - e).abs() < 1e-15);
    }
}

#[test]
fn singular_values_and_regularized_solve() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..100 {
        let m = Matrix2::from_fn(|_, _| rng.random_range(-2.0..2.0));
        let (smax, smin) = singular_values(&m);
        let svd = m.svd(false, false).singular_values;
        assert!((smax - svd.max()).abs() < 1e-12 && (smin - svd.min()).abs() < 1e-12);
        let b = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let sol = solve_regularized(&m, b, 1e-3);
        if !sol.singular {
            assert!((m * sol.u - b).norm() < 1e-9);
        }
    }
    // Exactly singular and nearly singular: finite and bounded by |b| / threshold.
    let b = Vector2::new(1.0, -1.0);
    for eps in [0.0, 1e-15, 1e-9, 1e-5] {
        let m = Matrix2::new(1.0, 2.0, 0.5, 1.0 + eps);
        let sol = solve_regularized(&m, b, 1e-3);
        assert!(sol.singular);
        assert!(sol.u.iter().all(|v| v.is_finite()));
        assert!(sol.u.norm() <= b.norm() / 1e-3);
    }
}

#[test]
fn geometry_is_validated() {
    assert!(ArmGeometry::new(vec![1.0], vec![]).is_err());
    assert!(ArmGeometry::new(vec![1.0, -1.0], vec![1.0]).is_err());
    assert!(ArmGeometry::new(vec![1.0, 1.0], vec![0.0]).is_err());
    assert!(ArmGeometry::new(vec![1.0, 1.0], vec![1.0, 1.0]).is_err());
    assert!(ArmGeometry::new(vec![1.0, f64::NAN], vec![1.0]).is_err());
}
