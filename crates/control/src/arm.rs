//! The nonholonomic n-pendulum: kinematics (3)–(4), forward kinematics (15), the Frenet
//! matrices H, G2, K_l (18) and K_s (20), and the laws (19) and (21)–(22).
//!
//! The arm moves in the XZ plane of its base; angles are measured from the base x axis towards
//! z, θ_m = Σθ_i is the end effector's orientation. The general forms K = H(q)·G2(q) are the
//! truth here; the paper's printed 3-pendulum entries are checked against them in the tests.

use crate::angle::wrap_to_pi;
use crate::error::ControlError;
use crate::path::{Path, PathFrame, Projection};
use crate::platform::MIN_FRENET_DENOMINATOR;
use nalgebra::{Dyn, Matrix2, OMatrix, U2, U3, Vector2};

/// The two inputs of the arm: u1 = θ̇1 and u2, the first gear's input wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmInput {
    /// Joint 1 rate (rad/s).
    pub u1_rad_s: f64,
    /// First gear's input rate (rad/s).
    pub u2_rad_s: f64,
}

impl ArmInput {
    /// As a vector (u1, u2).
    #[must_use]
    pub fn as_vector(&self) -> Vector2<f64> {
        Vector2::new(self.u1_rad_s, self.u2_rad_s)
    }
}

/// Link lengths and gear ratios of an n-link arm with n − 1 ball gears.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmGeometry {
    link_lengths_m: Vec<f64>,
    gear_ratios: Vec<f64>,
}

impl ArmGeometry {
    /// An arm with `link_lengths_m` (l_1..l_n) and `gear_ratios` (a_2..a_n).
    ///
    /// # Errors
    /// n < 2, a length or ratio that is not finite and positive, or n − 1 ratios missing.
    pub fn new(link_lengths_m: Vec<f64>, gear_ratios: Vec<f64>) -> Result<Self, ControlError> {
        let n = link_lengths_m.len();
        if n < 2 {
            return Err(ControlError::invalid(
                "link_lengths_m",
                format!("{link_lengths_m:?}"),
                "needs n ≥ 2 links",
            ));
        }
        if gear_ratios.len() != n - 1 {
            return Err(ControlError::invalid(
                "gear_ratios",
                format!("{gear_ratios:?}"),
                format!("needs n − 1 = {} ratios a_2..a_n for {n} links", n - 1),
            ));
        }
        for (i, l) in link_lengths_m.iter().enumerate() {
            if !(l.is_finite() && *l > 0.0) {
                return Err(ControlError::invalid(
                    format!("link_lengths_m[{i}]"),
                    l,
                    "must be finite and > 0",
                ));
            }
        }
        for (i, a) in gear_ratios.iter().enumerate() {
            if !(a.is_finite() && *a > 0.0) {
                return Err(ControlError::invalid(
                    format!("gear_ratios[{i}]"),
                    a,
                    "must be finite and > 0 (a_i > 0)",
                ));
            }
        }
        Ok(Self {
            link_lengths_m,
            gear_ratios,
        })
    }

    /// Number of joints n.
    #[must_use]
    pub fn n_joints(&self) -> usize {
        self.link_lengths_m.len()
    }

    /// l_1..l_n (m).
    #[must_use]
    pub fn link_lengths_m(&self) -> &[f64] {
        &self.link_lengths_m
    }

    /// a_2..a_n.
    #[must_use]
    pub fn gear_ratios(&self) -> &[f64] {
        &self.gear_ratios
    }

    /// Σ l_i (m): no point farther from the base is reachable.
    #[must_use]
    pub fn reach_m(&self) -> f64 {
        self.link_lengths_m.iter().sum()
    }

    /// Joint rates θ̇ = G2(q)·u of (3)–(4), written to `out` (length n).
    pub fn joint_rates(&self, q: &[f64], u: ArmInput, out: &mut [f64]) {
        debug_assert_eq!(q.len(), self.n_joints());
        out[0] = u.u1_rad_s;
        let mut cos_prod = 1.0; // Π_{j ≤ i−2} cos θ_j
        let n = q.len();
        for i in 1..n {
            out[i] = self.gear_ratios[i - 1] * q[i - 1].sin() * cos_prod * u.u2_rad_s;
            // The last joint's angle enters no product: skip its cosine.
            if i + 1 < n {
                cos_prod *= q[i - 1].cos();
            }
        }
    }

    /// G2(q), n × 2 (allocates; for analysis and tests).
    #[must_use]
    pub fn g2(&self, q: &[f64]) -> OMatrix<f64, Dyn, U2> {
        let n = self.n_joints();
        let mut g = OMatrix::<f64, Dyn, U2>::zeros(n);
        let mut col = vec![0.0; n];
        self.joint_rates(
            q,
            ArmInput {
                u1_rad_s: 0.0,
                u2_rad_s: 1.0,
            },
            &mut col,
        );
        g[(0, 0)] = 1.0;
        for (i, c) in col.iter().enumerate() {
            g[(i, 1)] = *c;
        }
        g
    }

    /// End effector position (x, z) in the arm base frame (15) (m).
    #[must_use]
    pub fn forward_kinematics_m(&self, q: &[f64]) -> Vector2<f64> {
        let mut phi = 0.0;
        let mut p = Vector2::zeros();
        for (l, th) in self.link_lengths_m.iter().zip(q) {
            phi += th;
            p += *l * Vector2::new(phi.cos(), phi.sin());
        }
        p
    }

    /// Joint positions from the base to the end effector, n + 1 points (m, base frame XZ).
    #[must_use]
    pub fn joint_points_m(&self, q: &[f64]) -> Vec<Vector2<f64>> {
        let mut pts = Vec::with_capacity(q.len() + 1);
        let (mut phi, mut p) = (0.0, Vector2::zeros());
        pts.push(p);
        for (l, th) in self.link_lengths_m.iter().zip(q) {
            phi += th;
            p += *l * Vector2::new(phi.cos(), phi.sin());
            pts.push(p);
        }
        pts
    }

    /// End effector orientation θ_m = Σ θ_i (rad).
    #[must_use]
    pub fn orientation_rad(q: &[f64]) -> f64 {
        q.iter().sum()
    }

    /// H(q, ξ_m), 3 × n: rows map θ̇ to l̇_m (16), θ̃̇_m (17) and ṡ (14) (allocates).
    #[must_use]
    pub fn frenet_h(&self, q: &[f64], frame: &PathFrame, l_m: f64) -> OMatrix<f64, U3, Dyn> {
        let n = self.n_joints();
        let denom = 1.0 - frame.curvature_per_m * l_m;
        let mut h = OMatrix::<f64, U3, Dyn>::zeros(n);
        let mut phi = Vec::with_capacity(n);
        let mut acc = 0.0;
        for th in q {
            acc += th;
            phi.push(acc);
        }
        for k in 0..n {
            let (mut sc, mut ss) = (0.0, 0.0);
            for (l, p) in self.link_lengths_m[k..].iter().zip(&phi[k..]) {
                sc += l * (frame.theta_r_rad - p).cos();
                ss += l * (frame.theta_r_rad - p).sin();
            }
            h[(0, k)] = sc;
            h[(1, k)] = 1.0 - frame.curvature_per_m / denom * ss;
            h[(2, k)] = ss / denom;
        }
        h
    }

    /// Sums over the links that every Frenet matrix is linear in, in one allocation-free pass
    /// with n sin/cos evaluations.
    #[must_use]
    pub fn link_sums(&self, q: &[f64]) -> LinkSums {
        // Swapping the sums of H·G2: Σ_k g_k Σ_{i≥k} h_i = Σ_i h_i G_i with G_i = Σ_{k≤i} g_k,
        // and cos(θ_r − φ_i) = cos θ_r cos φ_i + sin θ_r sin φ_i takes θ_r out of the loop.
        let mut sums = LinkSums::default();
        let (mut phi, mut big_g, mut cos_prod) = (0.0, 0.0, 1.0);
        let (mut sin_phi_prev, mut cos_phi_prev) = (0.0, 1.0);
        let (mut sin_th_prev, mut cos_th_prev) = (0.0, 1.0);
        for (i, (l, th)) in self.link_lengths_m.iter().zip(q).enumerate() {
            if i >= 1 {
                // g_i = a_i sin θ_{i−1} Π_{j ≤ i−2} cos θ_j
                big_g += self.gear_ratios[i - 1] * sin_th_prev * cos_prod;
                cos_prod *= cos_th_prev;
            }
            phi += th;
            let (sin_phi, cos_phi) = phi.sin_cos();
            // θ_i = φ_i − φ_{i−1}, without another sin/cos.
            sin_th_prev = sin_phi * cos_phi_prev - cos_phi * sin_phi_prev;
            cos_th_prev = cos_phi * cos_phi_prev + sin_phi * sin_phi_prev;
            (sin_phi_prev, cos_phi_prev) = (sin_phi, cos_phi);
            let (lc, ls) = (l * cos_phi, l * sin_phi);
            sums.ee_m += Vector2::new(lc, ls);
            sums.ee_g_m += Vector2::new(lc * big_g, ls * big_g);
        }
        sums.g_total = big_g;
        sums.theta_m_rad = phi;
        sums
    }

    /// K_l, K_s and the end effector Jacobian at q, for a path frame and distance.
    #[must_use]
    pub fn jacobians(&self, q: &[f64], frame: &PathFrame, l_m: f64) -> ArmJacobians {
        ArmJacobians::from_sums(&self.link_sums(q), frame, l_m)
    }
}

/// Sums over the links from which forward kinematics and every Frenet matrix follow.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkSums {
    /// (Σ l_i cos φ_i, Σ l_i sin φ_i): the end effector (x, z) (m).
    pub ee_m: Vector2<f64>,
    /// The same sums weighted by G_i = Σ_{k≤i} (G2)_{k,2} (m).
    pub ee_g_m: Vector2<f64>,
    /// G_n.
    pub g_total: f64,
    /// θ_m = φ_n (rad).
    pub theta_m_rad: f64,
}

/// The 2 × 2 matrices that map the arm inputs u to error and end effector rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmJacobians {
    /// K_l: u ↦ (l̇_m, θ̃̇_m), (18).
    pub k_l: Matrix2<f64>,
    /// K_s: u ↦ (l̇_m, ṡ), (20).
    pub k_s: Matrix2<f64>,
    /// u ↦ (ẋ, ż) of the end effector.
    pub ee_from_u: Matrix2<f64>,
    /// End effector position (x, z) in the base frame (m).
    pub ee_m: Vector2<f64>,
    /// θ_m (rad).
    pub theta_m_rad: f64,
}

impl ArmJacobians {
    /// The matrices from the link sums, a path frame at the foot point and the distance l_m.
    #[must_use]
    pub fn from_sums(sums: &LinkSums, frame: &PathFrame, l_m: f64) -> Self {
        let (cos_r, sin_r) = (frame.tangent.x, frame.tangent.y);
        let c = frame.curvature_per_m;
        let denom = (1.0 - c * l_m).max(MIN_FRENET_DENOMINATOR);
        let (x, z) = (sums.ee_m.x, sums.ee_m.y);
        let (xg, zg) = (sums.ee_g_m.x, sums.ee_g_m.y);
        // Σ l_i cos(θ_r − φ_i) and Σ l_i sin(θ_r − φ_i), plain and G-weighted.
        let a_c = cos_r * x + sin_r * z;
        let a_s = sin_r * x - cos_r * z;
        let b_c = cos_r * xg + sin_r * zg;
        let b_s = sin_r * xg - cos_r * zg;
        let kappa = c / denom;
        Self {
            k_l: Matrix2::new(a_c, b_c, 1.0 - kappa * a_s, sums.g_total - kappa * b_s),
            k_s: Matrix2::new(a_c, b_c, a_s / denom, b_s / denom),
            ee_from_u: Matrix2::new(-z, -zg, x, xg),
            ee_m: sums.ee_m,
            theta_m_rad: sums.theta_m_rad,
        }
    }

    /// Yoshikawa manipulability of the end effector position through the two inputs:
    /// √det(J Jᵀ) = |det J| for the square J = ∂(ẋ, ż)/∂u (m²).
    #[must_use]
    pub fn manipulability(&self) -> f64 {
        self.ee_from_u.determinant().abs()
    }
}

/// Frenet errors of the end effector relative to Π(s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmErrors {
    /// Signed distance l_m (m), left positive.
    pub l_m: f64,
    /// θ̃_m = θ_m − θ_rm(s), wrapped to (−π, π] (rad).
    pub theta_err_rad: f64,
    /// Arc length of the foot point (m).
    pub s_m: f64,
    /// Frame of Π at the foot point.
    pub frame: PathFrame,
    /// Whether the end effector is where the projection is unique.
    pub in_region: bool,
}

impl ArmErrors {
    /// Errors from a projection of the end effector and its orientation.
    #[must_use]
    pub fn from_projection(theta_m_rad: f64, proj: &Projection) -> Self {
        Self {
            l_m: proj.l_m,
            theta_err_rad: wrap_to_pi(theta_m_rad - proj.frame.theta_r_rad),
            s_m: proj.s_m,
            frame: proj.frame,
            in_region: proj.in_region,
        }
    }

    /// ξ_m = (l_m, θ̃_m).
    #[must_use]
    pub fn xi(&self) -> Vector2<f64> {
        Vector2::new(self.l_m, self.theta_err_rad)
    }
}

/// Singular values (σ_max, σ_min) of a 2 × 2 matrix, closed form.
#[must_use]
pub fn singular_values(m: &Matrix2<f64>) -> (f64, f64) {
    let e = 0.5 * (m[(0, 0)] + m[(1, 1)]);
    let f = 0.5 * (m[(0, 0)] - m[(1, 1)]);
    let g = 0.5 * (m[(1, 0)] + m[(0, 1)]);
    let h = 0.5 * (m[(1, 0)] - m[(0, 1)]);
    // No overflow risk at these magnitudes; sqrt is several times cheaper than hypot.
    let q = (e * e + h * h).sqrt();
    let r = (f * f + g * g).sqrt();
    (q + r, (q - r).abs())
}

/// Solution of K·u = b, exact where σ_min(K) ≥ `sigma_threshold`, damped least squares with a
/// damping that grows continuously from 0 below it (so u stays finite and continuous through a
/// singularity, |u| ≤ |b| / sigma_threshold).
#[must_use]
pub fn solve_regularized(k: &Matrix2<f64>, b: Vector2<f64>, sigma_threshold: f64) -> Regularized {
    let (_, sigma_min) = singular_values(k);
    let det = k.determinant();
    if sigma_min >= sigma_threshold && det != 0.0 {
        let inv = Matrix2::new(k[(1, 1)], -k[(0, 1)], -k[(1, 0)], k[(0, 0)]) / det;
        return Regularized {
            u: inv * b,
            sigma_min,
            det,
            singular: false,
        };
    }
    let ratio = sigma_min / sigma_threshold;
    let damping2 = sigma_threshold * sigma_threshold * (1.0 - ratio * ratio).max(0.0);
    let kkt = k * k.transpose() + Matrix2::identity() * damping2;
    let u = kkt
        .try_inverse()
        .map_or_else(Vector2::zeros, |inv| k.transpose() * (inv * b));
    Regularized {
        u,
        sigma_min,
        det,
        singular: true,
    }
}

/// Result of [`solve_regularized`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regularized {
    /// The solution.
    pub u: Vector2<f64>,
    /// σ_min of K.
    pub sigma_min: f64,
    /// det K.
    pub det: f64,
    /// Whether the damped form was used (K within the threshold of a singularity).
    pub singular: bool,
}

/// The paper's arm path following laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmLaw {
    /// With orientation (19): u = −K_l⁻¹ Λ ξ_m, so that ξ̇_m = −Λ ξ_m.
    Orientation {
        /// Λ = Λᵀ > 0 (1/s).
        lambda_per_s: Matrix2<f64>,
    },
    /// Without orientation (21)–(22), sign corrected (docs/paper-conventions.md): u = K_s⁻¹ v with
    /// v = (−λ l_m, v2), so that l̇_m = −λ l_m and ṡ = v2.
    NoOrientation {
        /// λ > 0 (1/s).
        lambda_per_s: f64,
        /// Constant speed along Π (m/s).
        v2_m_s: f64,
    },
}

impl ArmLaw {
    /// The orientation law (19) with a validated Λ.
    ///
    /// # Errors
    /// Λ not finite, not symmetric or not positive definite.
    pub fn orientation(lambda_per_s: Matrix2<f64>) -> Result<Self, ControlError> {
        let scale = lambda_per_s.abs().max();
        let asym = (lambda_per_s[(0, 1)] - lambda_per_s[(1, 0)]).abs();
        let ok = lambda_per_s.iter().all(|v| v.is_finite())
            && asym <= 1e-12 * scale
            && lambda_per_s[(0, 0)] > 0.0
            && lambda_per_s.determinant() > 0.0;
        if ok {
            Ok(Self::Orientation { lambda_per_s })
        } else {
            Err(ControlError::invalid(
                "lambda_per_s",
                format!(
                    "[[{}, {}], [{}, {}]]",
                    lambda_per_s[(0, 0)],
                    lambda_per_s[(0, 1)],
                    lambda_per_s[(1, 0)],
                    lambda_per_s[(1, 1)]
                ),
                "Λ must be symmetric positive definite",
            ))
        }
    }

    /// The no-orientation law (21)–(22).
    ///
    /// # Errors
    /// λ not finite and positive, v2 not finite.
    pub fn no_orientation(lambda_per_s: f64, v2_m_s: f64) -> Result<Self, ControlError> {
        if !(lambda_per_s.is_finite() && lambda_per_s > 0.0) {
            return Err(ControlError::invalid(
                "lambda_per_s",
                lambda_per_s,
                "must be finite and > 0",
            ));
        }
        if !v2_m_s.is_finite() {
            return Err(ControlError::invalid("v2_m_s", v2_m_s, "must be finite"));
        }
        Ok(Self::NoOrientation {
            lambda_per_s,
            v2_m_s,
        })
    }

    /// The matrix the law inverts and the right-hand side it solves for.
    #[must_use]
    pub fn system(&self, jac: &ArmJacobians, e: &ArmErrors) -> (Matrix2<f64>, Vector2<f64>) {
        match *self {
            Self::Orientation { lambda_per_s } => (jac.k_l, -(lambda_per_s * e.xi())),
            Self::NoOrientation {
                lambda_per_s,
                v2_m_s,
            } => (jac.k_s, Vector2::new(-lambda_per_s * e.l_m, v2_m_s)),
        }
    }

    /// The inputs the law asks for (before actuator limits).
    #[must_use]
    pub fn input(
        &self,
        jac: &ArmJacobians,
        e: &ArmErrors,
        sigma_threshold: f64,
    ) -> (ArmInput, Regularized) {
        let (k, b) = self.system(jac, e);
        let sol = solve_regularized(&k, b, sigma_threshold);
        (
            ArmInput {
                u1_rad_s: sol.u.x,
                u2_rad_s: sol.u.y,
            },
            sol,
        )
    }
}

/// Measures the arm's Frenet errors and Jacobians: one projection, one O(n) pass.
#[must_use]
pub fn measure_arm(
    geometry: &ArmGeometry,
    path: &dyn Path,
    q: &[f64],
    s_guess_m: f64,
) -> (ArmErrors, ArmJacobians) {
    let sums = geometry.link_sums(q);
    let proj = path.project(sums.ee_m, s_guess_m);
    let errors = ArmErrors::from_projection(sums.theta_m_rad, &proj);
    (
        errors,
        ArmJacobians::from_sums(&sums, &proj.frame, proj.l_m),
    )
}
