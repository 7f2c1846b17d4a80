//! The contact forces as arrows coloured by their slip.

use crate::f3;

/// Length of a contact force's arrow per newton (m/N): 1 cm per 25 N, so a drive wheel's load
/// (about 200 N) and a gear contact's (0.4–1.1 kN) read at the follow camera's distance.
pub const ARROW_M_PER_N: f64 = 4e-4;

/// Colour of a contact by its slip speed: green at rest, yellow at 1 cm/s, red from 10 cm/s
/// (a logarithmic scale from 1 mm/s).
fn slip_color(slip_m_s: f64) -> [u8; 4] {
    let x = ((slip_m_s.max(1e-3) / 1e-3).log10() / 2.0).clamp(0.0, 1.0);
    let (r, g) = if x < 0.5 {
        (2.0 * x, 1.0)
    } else {
        (1.0, 2.0 - 2.0 * x)
    };
    [(255.0 * r) as u8, (220.0 * g) as u8, 40, 255]
}

/// The contact forces as arrows whose tips are the patch centres, in the order of the engine's
/// `*_force` diagnostics (a contact that does not touch is an arrow of length zero). The tip is
/// where the force acts, so the arrow lies outside the part it pushes and is not hidden in it.
pub(crate) fn contact_arrows(contacts: &[dnmm_engine::ContactForce]) -> rerun::Arrows3D {
    let vector = |c: &dnmm_engine::ContactForce| c.force_n.map(|f| f * ARROW_M_PER_N);
    rerun::Arrows3D::from_vectors(contacts.iter().map(|c| f3(vector(c))))
        .with_origins(contacts.iter().map(|c| {
            let v = vector(c);
            f3([0, 1, 2].map(|k| c.point_m[k] - v[k]))
        }))
        .with_colors(contacts.iter().map(|c| slip_color(c.slip_m_s)))
        .with_radii([0.006])
}
