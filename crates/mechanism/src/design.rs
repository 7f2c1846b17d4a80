//! Inverse gear design: the input wheel radii that give the arm the gear ratios a scenario
//! asks for.
//!
//! The rule. Gear i's ratio is a product of rolling ratios along its chain (see
//! [`crate::ArmLayout`]): a_{i+1} = (r_IW,i / r_OWs) · s_i · Π_{j<i} (r_IW,j / r_OWc,j), with s_i
//! the two stages of gear i's sine side. Only the input wheels' radii r_IW,j enter it without
//! moving any other part: a larger input wheel lifts the next ball further along the joint axis,
//! which carries the whole sine side with it and changes none of its rolling ratios. So a_{i+1}
//! is linear in r_IW,i once the wheels before it are chosen, and the radii follow one by one
//! from the base outwards. The sine, shaft and joint wheels, the balls and δ stay as
//! `[physical.arm]` gives them; masses and counterweights follow from the new wheels.
//!
//! The limits. An input wheel is a solid bearing-steel ball pressed into its ball by the gear
//! preload. Its smallest radius keeps the Hertz pressure at [`DESIGN_LOAD_OVER_PRELOAD`] times
//! that preload (the loads the bounded runs reach) under the material's static limit; its
//! largest is [`MAX_INPUT_RADIUS_M`]. A request outside what those radii give is refused with the
//! range they do give.

use crate::error::MechanismError;
use crate::layout::ArmLayout;
use crate::material::{BEARING_STEEL, hertz};
use crate::spec::ArmSpec;

/// A transmission contact's largest load over its preload in the bounded runs: friction wedges
/// the sine side's contacts to about twice their preload (0.8 kN at 0.4 kN).
pub const DESIGN_LOAD_OVER_PRELOAD: f64 = 2.0;

/// Largest input wheel (m): a 100 mm bearing ball, 4.1 kg, as heavy as the link that carries it
/// may reasonably bear (link 1 is 0.6 kg).
pub const MAX_INPUT_RADIUS_M: f64 = 0.05;

/// The radii an input wheel of `spec`'s arm may have (m): from the smallest whose Hertz pressure
/// on its ball at [`DESIGN_LOAD_OVER_PRELOAD`] times the gear preload stays under bearing
/// steel's static limit, to [`MAX_INPUT_RADIUS_M`].
#[must_use]
pub fn input_radius_range_m(spec: &ArmSpec) -> (f64, f64) {
    let load_n = DESIGN_LOAD_OVER_PRELOAD * spec.gear_preload_n;
    let pressure = |r: f64| {
        hertz(
            load_n,
            (r, &BEARING_STEEL),
            (spec.ball_radius_m, &BEARING_STEEL),
        )
        .pressure_pa
    };
    // The pressure falls as the wheel grows: bisect for the radius at the limit.
    let (mut lo, mut hi) = (1e-5_f64, MAX_INPUT_RADIUS_M);
    if pressure(hi) > BEARING_STEEL.contact_limit_pa {
        return (hi, hi);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if pressure(mid) > BEARING_STEEL.contact_limit_pa {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (hi, MAX_INPUT_RADIUS_M)
}

/// The input wheel radii (m, one per gear) with which the arm of `spec` on `link_lengths_m`
/// realizes `ratios` (a_2..a_n). `spec.input_radii_m` is ignored: these replace it.
///
/// # Errors
/// A list of the wrong length, a ratio that is not finite and positive, or one outside what the
/// input wheel's radius range gives after the wheels before it: the error names the ratio
/// (`gear_ratios[i]`) and the range.
pub fn input_radii_for_ratios(
    spec: &ArmSpec,
    link_lengths_m: &[f64],
    ratios: &[f64],
) -> Result<Vec<f64>, MechanismError> {
    let gears = link_lengths_m.len().saturating_sub(1);
    if ratios.len() != gears {
        return Err(MechanismError::invalid(
            "gear_ratios",
            format!("{ratios:?}"),
            format!(
                "needs one ratio per gear ({gears} for {} links)",
                link_lengths_m.len()
            ),
        ));
    }
    let (r_lo, r_hi) = input_radius_range_m(spec);
    let mut radii = ArmSpec {
        input_radii_m: Vec::new(),
        ..spec.clone()
    }
    .input_radii_for(gears);
    for (g, &wanted) in ratios.iter().enumerate() {
        let field = format!("gear_ratios[{g}]");
        if !(wanted.is_finite() && wanted > 0.0) {
            return Err(MechanismError::invalid(
                field,
                wanted,
                "a gear ratio must be finite and positive",
            ));
        }
        // a_{g+2} is proportional to r_IW,g with the wheels before it fixed.
        let now = ArmLayout::new(spec, link_lengths_m, &radii).gears[g].gear_ratio;
        let per_m = now / radii[g];
        let (lo, hi) = (per_m * r_lo, per_m * r_hi);
        let r = wanted / per_m;
        if !(r_lo..=r_hi).contains(&r) {
            let before = if g == 0 {
                String::new()
            } else {
                " with the ratios before it as listed".to_owned()
            };
            return Err(MechanismError::invalid(
                field,
                wanted,
                format!(
                    "the ball-gear arm realizes a_{} in [{lo:.4}, {hi:.4}]{before}: gear {}'s \
                     input wheel can measure {:.1} to {:.0} mm (a smaller one would press its \
                     ball past bearing steel's {} GPa static limit at {DESIGN_LOAD_OVER_PRELOAD} \
                     times the {} N gear preload)",
                    g + 2,
                    g + 1,
                    r_lo * 1e3,
                    r_hi * 1e3,
                    BEARING_STEEL.contact_limit_pa / 1e9,
                    spec.gear_preload_n,
                ),
            ));
        }
        radii[g] = r;
    }
    Ok(radii)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    const LINKS_M: [f64; 3] = [0.65, 0.65, 0.2];

    fn ratios(spec: &ArmSpec, radii: &[f64]) -> Vec<f64> {
        ArmLayout::new(spec, &LINKS_M, radii).gear_ratios()
    }

    #[test]
    fn the_designed_radii_give_the_requested_ratios() {
        let spec = ArmSpec::default();
        for wanted in [[1.0, 2.0], [0.3, 0.3], [1.5, 1.2], [0.25, 1.0]] {
            let radii = input_radii_for_ratios(&spec, &LINKS_M, &wanted).unwrap();
            let got = ratios(&spec, &radii);
            for (g, w) in got.iter().zip(wanted) {
                assert!((g / w - 1.0).abs() < 1e-12, "{got:?} for {wanted:?}");
            }
        }
    }

    #[test]
    fn geometry_to_ratios_to_geometry_is_the_identity() {
        let spec = ArmSpec {
            input_radii_m: vec![0.013, 0.027],
            ..ArmSpec::default()
        };
        let given = ratios(&spec, &spec.input_radii_m);
        let radii = input_radii_for_ratios(&spec, &LINKS_M, &given).unwrap();
        for (r, s) in radii.iter().zip(&spec.input_radii_m) {
            assert!((r - s).abs() < 1e-15, "{radii:?}");
        }
    }

    #[test]
    fn the_paper_s_ratios_need_a_31_mm_first_input_wheel() {
        let radii = input_radii_for_ratios(&ArmSpec::default(), &LINKS_M, &[1.0, 2.0]).unwrap();
        assert!((radii[0] - 0.0312).abs() < 2e-4, "{radii:?}");
        assert!((radii[1] - 0.02).abs() < 2e-4, "{radii:?}");
    }

    #[test]
    fn the_smallest_wheel_sits_at_the_pressure_limit() {
        let spec = ArmSpec::default();
        let (lo, hi) = input_radius_range_m(&spec);
        let p = hertz(
            DESIGN_LOAD_OVER_PRELOAD * spec.gear_preload_n,
            (lo, &BEARING_STEEL),
            (spec.ball_radius_m, &BEARING_STEEL),
        )
        .pressure_pa;
        assert!(
            (p / BEARING_STEEL.contact_limit_pa - 1.0).abs() < 1e-9,
            "{p}"
        );
        assert!(
            lo > 0.005 && lo < 0.01 && hi == MAX_INPUT_RADIUS_M,
            "{lo} {hi}"
        );
    }

    #[test]
    fn a_request_out_of_reach_names_the_ratio_and_the_range() {
        let spec = ArmSpec::default();
        for (wanted, index) in [([100.0, 2.0], 0), ([1.0, 1e-3], 1), ([f64::NAN, 1.0], 0)] {
            let e = input_radii_for_ratios(&spec, &LINKS_M, &wanted)
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("gear_ratios[{index}]")), "{e}");
            if wanted[index].is_finite() {
                assert!(e.contains("realizes a_") && e.contains("mm"), "{e}");
            }
        }
        let e = input_radii_for_ratios(&spec, &LINKS_M, &[1.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("one ratio per gear (2"), "{e}");
    }
}
