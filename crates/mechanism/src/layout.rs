//! Where every part of the arm's mechanism sits, computed from a validated description: the
//! frames, the centres and radii of the rolling parts, the contact points, the preload forces
//! and the gear ratios a_i that the geometry gives.
//!
//! Frames. Each link i has a kinematic frame K_i: origin on joint i, x towards joint i+1, z
//! along the joint axis n̂ (all joint axes are parallel). K_0 is the arm base frame. The joint
//! frame J_i of gear i is K_{i−1} moved to joint i (for gear 1, K_0 itself): the ball hangs
//! there, on the previous link. In every K_i, e_s is the direction at angle −δ from x and
//! e_c = n̂ × e_s, with sin δ = (r_b + r_OWc)/l_1 the same on every link.
//!
//! Gear i: the ball's centre is on joint i's axis; the input wheel touches its pole on the +n̂
//! side and spins about e_s; on link i the sine wheel touches the equator at e_s and spins
//! about n̂ × e_s, the cosine wheel touches it at e_c and spins about −e_s on a shaft along the
//! link that carries the next gear's input wheel over the next ball. The sine wheel drives a
//! shaft (W1 near, W2 far) through a 90° bevel pair of spheres; W2 drives a sphere D on link
//! i+1, sliding along joint i+1's axis, through a second bevel pair with its apex on that axis.

use crate::spec::ArmSpec;
use nalgebra::Vector3;

/// Distance of the sine bevel pair's apex A from the sine wheel's centre, over r_OWs + r_W1.
/// The sine shaft slides along its axis under its spring, so friction at W1 can hold it
/// against its spring: the normal force there can grow to 1/(cos β − μ sin β) of what the
/// springs set, β the angle between W1's contact normal and the shaft axis. At 1/√2 (a
/// symmetric 45° bevel pair) that is 3.5 at μ = 0.6; at 0.4 (β = 24°), 1.5.
pub const W1_APEX_OFFSET: f64 = 0.4;

/// ω_B/ω_A for a rolling point contact at C between a body turning about axis `a` through
/// `pa` and one turning about `b` through `pb` (both rates relative to one frame).
#[must_use]
pub fn rolling_ratio(
    a: Vector3<f64>,
    pa: Vector3<f64>,
    b: Vector3<f64>,
    pb: Vector3<f64>,
    c: Vector3<f64>,
) -> f64 {
    let va = a.cross(&(c - pa));
    let vb = b.cross(&(c - pb));
    va.dot(&vb) / vb.norm_squared()
}

/// The cosine side of a gear (every gear but the last): a shaft along link i from the cosine
/// wheel to the next gear's input wheel. Positions in K_i (m).
#[derive(Clone, Debug, PartialEq)]
pub struct CosineShaft {
    /// Cosine wheel radius r_OWc (m).
    pub wheel_radius_m: f64,
    /// Cosine wheel centre, touching the ball's equator at e_c.
    pub wheel_in_link_m: Vector3<f64>,
    /// The next gear's input wheel radius (m).
    pub far_radius_m: f64,
    /// The next gear's input wheel centre, over the next ball's pole.
    pub far_in_link_m: Vector3<f64>,
    /// The shaft's centre (its body origin).
    pub center_in_link_m: Vector3<f64>,
    /// Spin axis (−e_s).
    pub axis: Vector3<f64>,
}

/// One gear's parts. Positions in the frame each field names (m).
#[derive(Clone, Debug, PartialEq)]
pub struct GearLayout {
    /// Input wheel radius r_IW (m).
    pub input_radius_m: f64,
    /// Ball centre in the joint frame J_i.
    pub ball_in_joint_m: Vector3<f64>,
    /// The input wheel's centre in J_i (over the ball's pole).
    pub input_in_joint_m: Vector3<f64>,
    /// Sine wheel radius (m).
    pub sine_radius_m: f64,
    /// Sine wheel centre in K_i (on the ball's equator at e_s).
    pub sine_in_link_m: Vector3<f64>,
    /// Sine wheel spin axis n̂ × e_s.
    pub sine_axis: Vector3<f64>,
    /// Sine shaft axis in K_i (from near the sine wheel up to joint i+1's axis).
    pub shaft_axis: Vector3<f64>,
    /// Sine shaft centre in K_i (its body origin).
    pub shaft_in_link_m: Vector3<f64>,
    /// W1 (near wheel, driven by the sine wheel) centre in K_i and radius (m).
    pub w1_in_link_m: Vector3<f64>,
    /// W1 radius (m).
    pub w1_radius_m: f64,
    /// W2 (far wheel, drives the joint sphere) centre in K_i.
    pub w2_in_link_m: Vector3<f64>,
    /// W2 radius (m).
    pub w2_radius_m: f64,
    /// Spring force on the sine wheel towards the ball (N). W1 presses the sine wheel into the
    /// ball too, so the spring adds only what makes the ball contact the gear preload.
    pub sine_push_n: f64,
    /// Axial spring force on the sine shaft (N, signed along `shaft_axis`): with D's push on
    /// W2, it makes the W1 contact's normal force the drive preload.
    pub shaft_push_n: f64,
    /// Joint sphere D centre in K_{i+1} (on joint i+1's axis) and radius (m).
    pub sphere_in_next_m: Vector3<f64>,
    /// Joint sphere radius (m).
    pub sphere_radius_m: f64,
    /// Spring force on D along n̂ (N, signed): the part of the drive preload along D's travel,
    /// so the W2–D contact's normal force is the drive preload.
    pub sphere_push_n: f64,
    /// Contact point sine wheel – W1, in K_i.
    pub contact_sine_w1_in_link_m: Vector3<f64>,
    /// Contact point W2 – D, in K_i.
    pub contact_w2_sphere_in_link_m: Vector3<f64>,
    /// The cosine shaft; `None` for the last gear.
    pub cosine: Option<CosineShaft>,
    /// Rolling ratios relative to link i: sine wheel → sine shaft, sine shaft → joint i+1.
    pub stage_ratios: [f64; 2],
    /// The gear ratio a_{i+1}: θ̇_{i+1} = a_{i+1} sin θ_i · (input of gear i's chain).
    pub gear_ratio: f64,
}

/// The whole arm mechanism's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmLayout {
    /// δ (rad): angle between a link's gear axis e_s and its joint-to-joint line.
    pub delta_rad: f64,
    /// e_s in every K_i.
    pub e_s: Vector3<f64>,
    /// e_c = n̂ × e_s in every K_i.
    pub e_c: Vector3<f64>,
    /// Gears 1..n−1.
    pub gears: Vec<GearLayout>,
}

impl ArmLayout {
    /// The layout of `spec` on links `link_lengths_m`, with the input wheel radii resolved
    /// (`input_radii_m`, one per gear). Call on a description that passed
    /// [`crate::validate`]: the geometry's square roots and arcsine are then in their domains.
    #[must_use]
    pub fn new(spec: &ArmSpec, link_lengths_m: &[f64], input_radii_m: &[f64]) -> Self {
        let n = link_lengths_m.len();
        let rb = spec.ball_radius_m;
        let delta = ((rb + spec.cosine_radius_m) / link_lengths_m.first().copied().unwrap_or(1.0))
            .clamp(-1.0, 1.0)
            .asin();
        let es = Vector3::new(delta.cos(), -delta.sin(), 0.0);
        let ec = Vector3::new(delta.sin(), delta.cos(), 0.0);
        let nz = Vector3::z();
        let fd = spec.drive_preload_n;
        let fg = spec.gear_preload_n;
        let mut gears = Vec::with_capacity(n.saturating_sub(1));
        // Ball centre along n̂ in the K frames, and Π (r_IW/r_OWc) of the cosine shafts so far.
        let mut lateral = 0.0_f64;
        let mut input_chain = 1.0_f64;
        for g in 0..n.saturating_sub(1) {
            let r_iw = input_radii_m[g];
            let ball_local = Vector3::new(0.0, 0.0, lateral);
            let r_os = spec.sine_radius_m;
            let o_center = ball_local + es * (rb + r_os);
            let t_s = nz.cross(&es);
            let l = link_lengths_m[g];
            let joint_next = Vector3::new(l, 0.0, 0.0);
            // Sine shaft from A on the sine wheel's axis line (on the −e_c side) to B on joint
            // i+1's axis, raised along n̂ away from the cosine shaft. A near the sine wheel's
            // centre makes W1's contact normal nearly axial (see `W1_APEX_OFFSET`).
            let r_w1 = spec.shaft_near_radius_m;
            let h_a = W1_APEX_OFFSET * (r_os + r_w1);
            let a_pt = o_center - ec * h_a;
            let b_pt = joint_next + nz * (lateral + 4.0 * rb);
            let axis = (b_pt - a_pt).normalize();
            // W1 on the shaft touching the sine wheel: |A + σ axis − O| = r_os + r_w1.
            let ao = a_pt - o_center;
            let (bq, cq) = (
                2.0 * ao.dot(&axis),
                ao.norm_squared() - (r_os + r_w1).powi(2),
            );
            let sigma1 = 0.5 * (-bq + (bq * bq - 4.0 * cq).max(0.0).sqrt());
            let w1 = a_pt + axis * sigma1;
            // W2 σ2 before B; D on the joint axis ζ beyond B, touching W2: a bevel pair with
            // its apex at B. |−σ2·axis − ζ·n̂| = r_w2 + r_d.
            let r_w2 = spec.shaft_far_radius_m;
            let r_d = spec.joint_sphere_radius_m;
            let sigma2 = 2.0 * r_w2;
            let w2 = b_pt - axis * sigma2;
            let an = axis.dot(&nz);
            let disc = (sigma2 * an).powi(2) - (sigma2 * sigma2 - (r_w2 + r_d).powi(2));
            let zeta = -sigma2 * an + disc.max(0.0).sqrt();
            let d_center = b_pt + nz * zeta;
            let u1 = (w1 - o_center).normalize();
            let u2 = (w2 - d_center).normalize();
            let axial = u1.dot(&axis);
            let c1 = o_center + u1 * r_os;
            let to_shaft = rolling_ratio(t_s, o_center, axis, w1, c1);
            let c2 = d_center + u2 * r_d;
            let to_joint = rolling_ratio(axis, w2, nz, joint_next, c2);
            // ω_OWs = −(r_IW/r_OWs) sin θ · ω_IW.
            let gear_ratio = -(r_iw / r_os) * to_shaft * to_joint * input_chain;
            let cosine = (g + 2 < n).then(|| {
                let r_oc = l * delta.sin() - rb;
                let c_center = ball_local + ec * (rb + r_oc);
                let r_iw_next = input_radii_m[g + 1];
                let next_lateral = lateral - rb - r_iw_next;
                let far_center = joint_next + nz * (next_lateral + rb + r_iw_next);
                input_chain *= r_iw / r_oc;
                lateral = next_lateral;
                CosineShaft {
                    wheel_radius_m: r_oc,
                    wheel_in_link_m: c_center,
                    far_radius_m: r_iw_next,
                    far_in_link_m: far_center,
                    center_in_link_m: 0.5 * (c_center + far_center),
                    axis: -es,
                }
            });
            gears.push(GearLayout {
                input_radius_m: r_iw,
                ball_in_joint_m: ball_local,
                input_in_joint_m: ball_local + nz * (rb + r_iw),
                sine_radius_m: r_os,
                sine_in_link_m: o_center,
                sine_axis: t_s,
                shaft_axis: axis,
                shaft_in_link_m: 0.5 * (w1 + w2),
                w1_in_link_m: w1,
                w1_radius_m: r_w1,
                w2_in_link_m: w2,
                w2_radius_m: r_w2,
                sine_push_n: fg - fd * u1.dot(&es),
                shaft_push_n: -fd * (axial + u2.dot(&axis)),
                sphere_in_next_m: d_center - joint_next,
                sphere_radius_m: r_d,
                sphere_push_n: fd * u2.dot(&nz),
                contact_sine_w1_in_link_m: c1,
                contact_w2_sphere_in_link_m: c2,
                cosine,
                stage_ratios: [to_shaft, to_joint],
                gear_ratio,
            });
        }
        Self {
            delta_rad: delta,
            e_s: es,
            e_c: ec,
            gears,
        }
    }

    /// The gear ratios a_2..a_n the geometry gives.
    #[must_use]
    pub fn gear_ratios(&self) -> Vec<f64> {
        self.gears.iter().map(|g| g.gear_ratio).collect()
    }
}
