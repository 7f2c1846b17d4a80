//! The composite path: a G1-continuous route of line and arc segments, open or closed, and its
//! warm-started projection that walks from segment to segment.

use super::circle::ArcGeometry;
use super::{Path, PathFrame, Projection, check_finite_point, check_positive, finish, finish_warm};
use crate::error::ControlError;
use nalgebra::Vector2;
use std::f64::consts::FRAC_PI_2;

/// One piece of a composite path, as the user describes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentSpec {
    /// A straight piece of the given length (m).
    Line {
        /// Length (m), > 0.
        length_m: f64,
    },
    /// A circular arc of the given radius turning by `angle_rad` (> 0 left, < 0 right).
    Arc {
        /// Radius (m), > 0.
        radius_m: f64,
        /// Signed turning angle (rad), nonzero.
        angle_rad: f64,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    Line {
        start_m: Vector2<f64>,
        heading_rad: f64,
    },
    Arc(ArcGeometry),
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    piece: Piece,
    s_start_m: f64,
    length_m: f64,
}

impl Segment {
    fn frame_local(&self, s_local_m: f64) -> PathFrame {
        match self.piece {
            Piece::Line {
                start_m,
                heading_rad,
            } => {
                let f = PathFrame::new(start_m, heading_rad, 0.0);
                PathFrame {
                    point_m: start_m + f.tangent * s_local_m,
                    ..f
                }
            }
            Piece::Arc(arc) => arc.frame(s_local_m),
        }
    }

    /// Unclamped local foot-point arc length; for arcs, the one within half a turn of the
    /// segment's middle. `None` at an arc's centre.
    fn project_local(&self, point_m: Vector2<f64>) -> Option<f64> {
        match self.piece {
            Piece::Line {
                start_m,
                heading_rad,
            } => Some((point_m - start_m).dot(&Vector2::new(heading_rad.cos(), heading_rad.sin()))),
            Piece::Arc(arc) => arc.project_near(point_m, 0.5 * self.length_m),
        }
    }
}

/// A G1-continuous path of line and arc segments, open or closed.
///
/// Open paths are extended beyond their ends along the end tangents, so the projection stays
/// defined (and `s` runs below 0 or past the length) for points beyond an end.
#[derive(Clone, Debug, PartialEq)]
pub struct Composite {
    segments: Vec<Segment>,
    length_m: f64,
    closed: bool,
    max_left_per_m: f64,
    max_right_per_m: f64,
}

/// Tolerance for a closed composite path to meet its start (m, and rad for the heading).
pub const CLOSURE_TOLERANCE: f64 = 1e-6;

impl Composite {
    /// Builds the path from its start pose and segments.
    ///
    /// # Errors
    /// No segment, a non-positive length or radius, a zero arc angle, non-finite values, or
    /// `closed` when the end does not meet the start with the same heading.
    pub fn new(
        start_m: Vector2<f64>,
        heading_rad: f64,
        specs: &[SegmentSpec],
        closed: bool,
    ) -> Result<Self, ControlError> {
        check_finite_point("start_m", start_m)?;
        if !heading_rad.is_finite() {
            return Err(ControlError::invalid(
                "heading_rad",
                heading_rad,
                "must be finite",
            ));
        }
        if specs.is_empty() {
            return Err(ControlError::invalid(
                "segments",
                "[]",
                "needs at least one segment",
            ));
        }
        let mut segments = Vec::with_capacity(specs.len());
        let (mut p, mut heading, mut s) = (start_m, heading_rad, 0.0);
        let (mut max_left, mut max_right) = (0.0_f64, 0.0_f64);
        for spec in specs {
            let (piece, length_m) = match *spec {
                SegmentSpec::Line { length_m } => {
                    check_positive("length_m", length_m)?;
                    (
                        Piece::Line {
                            start_m: p,
                            heading_rad: heading,
                        },
                        length_m,
                    )
                }
                SegmentSpec::Arc {
                    radius_m,
                    angle_rad,
                } => {
                    check_positive("radius_m", radius_m)?;
                    if !angle_rad.is_finite() || angle_rad == 0.0 {
                        return Err(ControlError::invalid(
                            "angle_rad",
                            angle_rad,
                            "must be finite and nonzero",
                        ));
                    }
                    let sign = angle_rad.signum();
                    let normal = Vector2::new(-heading.sin(), heading.cos());
                    let center_m = p + normal * (sign * radius_m);
                    let start_polar_rad = heading - sign * FRAC_PI_2;
                    if sign > 0.0 {
                        max_left = max_left.max(1.0 / radius_m);
                    } else {
                        max_right = max_right.max(1.0 / radius_m);
                    }
                    let arc = ArcGeometry {
                        center_m,
                        radius_m,
                        start_polar_rad,
                        sign,
                    };
                    (Piece::Arc(arc), radius_m * angle_rad.abs())
                }
            };
            let seg = Segment {
                piece,
                s_start_m: s,
                length_m,
            };
            let end = seg.frame_local(length_m);
            p = end.point_m;
            heading = end.theta_r_rad;
            s += length_m;
            segments.push(seg);
        }
        if closed {
            let gap_m = (p - start_m).norm();
            let turn_err = crate::angle::wrap_to_pi(heading - heading_rad).abs();
            if gap_m > CLOSURE_TOLERANCE || turn_err > CLOSURE_TOLERANCE {
                return Err(ControlError::invalid(
                    "closed",
                    true,
                    format!(
                        "the end misses the start by {gap_m:.3e} m and {turn_err:.3e} rad of heading"
                    ),
                ));
            }
        }
        Ok(Self {
            segments,
            length_m: s,
            closed,
            max_left_per_m: max_left,
            max_right_per_m: max_right,
        })
    }

    fn segment_index(&self, s_local_m: f64) -> usize {
        // Few segments: a linear scan beats a binary search in practice.
        self.segments
            .iter()
            .rposition(|seg| seg.s_start_m <= s_local_m)
            .unwrap_or(0)
    }

    /// Local (within one lap) foot point searched from segment `k`, walking to neighbours while
    /// the unclamped projection runs off the segment.
    fn walk(&self, point_m: Vector2<f64>, mut k: usize) -> f64 {
        let n = self.segments.len();
        let mut came_from: Option<usize> = None;
        for _ in 0..=n {
            let seg = &self.segments[k];
            let Some(t) = seg.project_local(point_m) else {
                return seg.s_start_m + 0.5 * seg.length_m;
            };
            let before = t < 0.0;
            let after = t > seg.length_m;
            let next = if before {
                if k > 0 {
                    Some(k - 1)
                } else if self.closed {
                    Some(n - 1)
                } else {
                    None
                }
            } else if after {
                if k + 1 < n {
                    Some(k + 1)
                } else if self.closed {
                    Some(0)
                } else {
                    None
                }
            } else {
                None
            };
            match next {
                Some(j) if came_from != Some(j) && n > 1 => {
                    came_from = Some(k);
                    k = j;
                }
                Some(_) => return seg.s_start_m + t.clamp(0.0, seg.length_m),
                None if before || after => return self.extension_s(point_m, k, before, t),
                None => return seg.s_start_m + t,
            }
        }
        self.segments[k].s_start_m
    }

    /// Foot point beyond an end of an open path (extended along the end tangent), or at the end.
    fn extension_s(&self, point_m: Vector2<f64>, k: usize, before: bool, t: f64) -> f64 {
        let seg = &self.segments[k];
        if matches!(seg.piece, Piece::Line { .. }) {
            return seg.s_start_m + t;
        }
        let s_end = if before { 0.0 } else { self.length_m };
        let frame = self.frame(s_end);
        let along = (point_m - frame.point_m).dot(&frame.tangent());
        if (before && along < 0.0) || (!before && along > 0.0) {
            s_end + along
        } else {
            s_end
        }
    }

    fn lap_split(&self, s_m: f64) -> (f64, f64) {
        if self.closed {
            let lap = (s_m / self.length_m).floor();
            (lap * self.length_m, s_m - lap * self.length_m)
        } else {
            (0.0, s_m)
        }
    }
}

impl Path for Composite {
    fn length_m(&self) -> f64 {
        self.length_m
    }
    fn is_closed(&self) -> bool {
        self.closed
    }
    fn frame(&self, s_m: f64) -> PathFrame {
        let (_, s_local) = self.lap_split(s_m);
        if !self.closed && s_local < 0.0 {
            let f = self.segments[0].frame_local(0.0);
            return PathFrame {
                point_m: f.point_m + f.tangent() * s_local,
                curvature_per_m: 0.0,
                ..f
            };
        }
        if !self.closed && s_local > self.length_m {
            let last = &self.segments[self.segments.len() - 1];
            let f = last.frame_local(last.length_m);
            let beyond = s_local - self.length_m;
            return PathFrame {
                point_m: f.point_m + f.tangent() * beyond,
                curvature_per_m: 0.0,
                ..f
            };
        }
        let seg = &self.segments[self.segment_index(s_local)];
        seg.frame_local(s_local - seg.s_start_m)
    }
    fn max_left_curvature_per_m(&self) -> f64 {
        self.max_left_per_m
    }
    fn max_right_curvature_per_m(&self) -> f64 {
        self.max_right_per_m
    }
    fn project(&self, point_m: Vector2<f64>, s_guess_m: f64) -> Projection {
        let guess = if s_guess_m.is_finite() {
            s_guess_m
        } else {
            0.0
        };
        let (lap_start, s_local) = self.lap_split(guess);
        let k = self.segment_index(s_local.clamp(0.0, self.length_m));
        let found_local = self.walk(point_m, k);
        let mut s_m = lap_start + found_local;
        if self.closed {
            // The representative nearest to the guess keeps s continuous across the closure.
            let half = 0.5 * self.length_m;
            while s_m - guess > half {
                s_m -= self.length_m;
            }
            while guess - s_m > half {
                s_m += self.length_m;
            }
        }
        finish_warm(self, point_m, s_m, guess)
    }
    fn project_global(&self, point_m: Vector2<f64>) -> Projection {
        let mut best: Option<Projection> = None;
        for k in 0..self.segments.len() {
            let candidate = finish(self, point_m, self.walk(point_m, k));
            if best.is_none_or(|b| candidate.l_m.abs() < b.l_m.abs() - 1e-12) {
                best = Some(candidate);
            }
        }
        best.unwrap_or_else(|| finish(self, point_m, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    fn stadium() -> Composite {
        // Two 2 m straights joined by two left half-turns of radius 1 m.
        let specs = [
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc {
                radius_m: 1.0,
                angle_rad: PI,
            },
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc {
                radius_m: 1.0,
                angle_rad: PI,
            },
        ];
        Composite::new(Vector2::zeros(), 0.0, &specs, true).unwrap()
    }

    #[test]
    fn composite_frames_are_g1_and_length_adds_up() {
        let path = stadium();
        assert!((path.length_m() - (4.0 + TAU)).abs() < 1e-12);
        // The first arc's top is at (3, 1).
        let top = path.frame(2.0 + PI / 2.0);
        assert!((top.point_m - Vector2::new(3.0, 1.0)).norm() < 1e-12);
        assert!((top.curvature_per_m - 1.0).abs() < 1e-12);
        for i in 0..200 {
            let s = f64::from(i) * path.length_m() / 200.0;
            let a = path.frame(s);
            let b = path.frame(s + 1e-7);
            assert!(
                (b.point_m - a.point_m).norm() < 1.01e-7,
                "position jump at s = {s}"
            );
            assert!(crate::angle::wrap_to_pi(b.theta_r_rad - a.theta_r_rad).abs() < 1e-6);
        }
    }

    #[test]
    fn composite_projection_tracks_a_point_around_laps() {
        let path = stadium();
        let mut s = path.project_global(Vector2::new(0.5, -0.2)).s_m;
        assert!((s - 0.5).abs() < 1e-12);
        for i in 1..=2000 {
            let s_true = 0.5 + f64::from(i) * 0.01;
            let p = path.point_m(s_true) + path.frame(s_true).normal() * 0.3;
            let proj = path.project(p, s);
            assert!(
                (proj.s_m - s_true).abs() < 1e-9,
                "i={i}: {} vs {s_true}",
                proj.s_m
            );
            assert!((proj.l_m - 0.3).abs() < 1e-9);
            assert!(proj.in_region);
            s = proj.s_m;
        }
        // The left side is limited by the unit radius of the turns.
        let far_left = path.project(Vector2::new(1.0, 1.5), 1.0);
        assert!(!far_left.in_region);
    }

    #[test]
    fn open_composite_extends_along_end_tangents() {
        let specs = [SegmentSpec::Arc {
            radius_m: 1.0,
            angle_rad: FRAC_PI_2,
        }];
        let path = Composite::new(Vector2::zeros(), 0.0, &specs, false).unwrap();
        // Behind the start, along −x.
        let p = path.project(Vector2::new(-2.0, 0.1), 0.0);
        assert!((p.s_m + 2.0).abs() < 1e-12 && (p.l_m - 0.1).abs() < 1e-12);
        // Beyond the end (1, 1) heading +y.
        let q = path.project(Vector2::new(1.0, 3.0), 1.0);
        assert!((q.s_m - (FRAC_PI_2 + 2.0)).abs() < 1e-12 && q.l_m.abs() < 1e-12);
    }

    #[test]
    fn bad_composites_are_rejected() {
        let open = [SegmentSpec::Line { length_m: 1.0 }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &open, true).is_err());
        assert!(Composite::new(Vector2::zeros(), 0.0, &[], false).is_err());
        let bad = [SegmentSpec::Arc {
            radius_m: -1.0,
            angle_rad: 1.0,
        }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &bad, false).is_err());
        let circle = [SegmentSpec::Arc {
            radius_m: 0.5,
            angle_rad: -TAU,
        }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &circle, true).is_ok());
    }
}
