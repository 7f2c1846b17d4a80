//! Mass and inertia from shape and material: every body of the robot is a list of solids (a
//! shape of a named material placed in the body's frame), and its mass model is their sum.

use crate::material::Material;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// A solid's shape, in its own frame: centred on its origin, the axis of a round part along x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A solid ball.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// A hollow ball.
    Shell {
        /// Outer radius (m).
        radius_m: f64,
        /// Wall (m).
        wall_m: f64,
    },
    /// A solid cylinder along x.
    Rod {
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A tube along x.
    Tube {
        /// Outer radius (m).
        radius_m: f64,
        /// Wall (m).
        wall_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A solid box.
    Cuboid {
        /// Edge lengths along x, y, z (m).
        size_m: [f64; 3],
    },
    /// A closed box of sheet.
    BoxShell {
        /// Outer edge lengths along x, y, z (m).
        size_m: [f64; 3],
        /// Wall (m).
        wall_m: f64,
    },
}

impl Shape {
    /// `kind` and dimensions (m) as inventories print them.
    #[must_use]
    pub fn describe(&self) -> (&'static str, Vec<(&'static str, f64)>) {
        match *self {
            Self::Sphere { radius_m } => ("sphere", vec![("radius_m", radius_m)]),
            Self::Shell { radius_m, wall_m } => (
                "hollow sphere",
                vec![("radius_m", radius_m), ("wall_m", wall_m)],
            ),
            Self::Rod { radius_m, length_m } => {
                ("rod", vec![("radius_m", radius_m), ("length_m", length_m)])
            }
            Self::Tube {
                radius_m,
                wall_m,
                length_m,
            } => (
                "tube",
                vec![
                    ("radius_m", radius_m),
                    ("wall_m", wall_m),
                    ("length_m", length_m),
                ],
            ),
            Self::Cuboid { size_m } => (
                "box",
                vec![("x_m", size_m[0]), ("y_m", size_m[1]), ("z_m", size_m[2])],
            ),
            Self::BoxShell { size_m, wall_m } => (
                "hollow box",
                vec![
                    ("x_m", size_m[0]),
                    ("y_m", size_m[1]),
                    ("z_m", size_m[2]),
                    ("wall_m", wall_m),
                ],
            ),
        }
    }

    /// Volume (m³) and principal inertia per unit density (m⁵) about the centre, along the
    /// shape's x, y, z.
    fn unit(&self) -> (f64, Vector3<f64>) {
        match *self {
            Self::Sphere { radius_m: r } => {
                let v = 4.0 / 3.0 * PI * r.powi(3);
                (v, Vector3::repeat(0.4 * v * r * r))
            }
            Self::Shell {
                radius_m: r,
                wall_m,
            } => {
                let a = (r - wall_m).max(0.0);
                let v = 4.0 / 3.0 * PI * (r.powi(3) - a.powi(3));
                let i = 0.4 * 4.0 / 3.0 * PI * (r.powi(5) - a.powi(5));
                (v, Vector3::repeat(i))
            }
            Self::Rod {
                radius_m: r,
                length_m: l,
            } => {
                let v = PI * r * r * l;
                let across = v * (3.0 * r * r + l * l) / 12.0;
                (v, Vector3::new(0.5 * v * r * r, across, across))
            }
            Self::Tube {
                radius_m: r,
                wall_m,
                length_m: l,
            } => {
                let a = (r - wall_m).max(0.0);
                let v = PI * (r * r - a * a) * l;
                let sq = r * r + a * a;
                let across = v * (3.0 * sq + l * l) / 12.0;
                (v, Vector3::new(0.5 * v * sq, across, across))
            }
            Self::Cuboid { size_m: [x, y, z] } => box_unit(x, y, z),
            Self::BoxShell { size_m, wall_m } => {
                let [x, y, z] = size_m;
                let (vo, io) = box_unit(x, y, z);
                let inner = size_m.map(|s| (s - 2.0 * wall_m).max(0.0));
                let (vi, ii) = box_unit(inner[0], inner[1], inner[2]);
                (vo - vi, io - ii)
            }
        }
    }
}

fn box_unit(x: f64, y: f64, z: f64) -> (f64, Vector3<f64>) {
    let v = x * y * z;
    (
        v,
        Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) * (v / 12.0),
    )
}

/// A shape of a material placed in a body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// What it is ("tyre", "counterweight").
    pub part: &'static str,
    /// Its shape.
    pub shape: Shape,
    /// Its material.
    pub material: Material,
    /// Its centre in the body's frame (m).
    pub center_m: Vector3<f64>,
    /// The direction of the shape's x axis in the body's frame (its axis, for round parts).
    pub axis: Vector3<f64>,
}

impl Solid {
    /// A solid whose axis is the body's x.
    #[must_use]
    pub fn new(part: &'static str, shape: Shape, material: Material) -> Self {
        Self {
            part,
            shape,
            material,
            center_m: Vector3::zeros(),
            axis: Vector3::x(),
        }
    }

    /// The same solid centred at `center_m`.
    #[must_use]
    pub fn at(mut self, center_m: Vector3<f64>) -> Self {
        self.center_m = center_m;
        self
    }

    /// The same solid with its axis along `axis`.
    #[must_use]
    pub fn along(mut self, axis: Vector3<f64>) -> Self {
        self.axis = axis.normalize();
        self
    }

    /// Its mass (kg).
    #[must_use]
    pub fn mass_kg(&self) -> f64 {
        self.shape.unit().0 * self.material.density_kg_m3
    }

    /// Its mass model in the body's frame.
    #[must_use]
    pub fn mass_model(&self) -> MassModel {
        let (v, unit) = self.shape.unit();
        let rho = self.material.density_kg_m3;
        let rot = UnitQuaternion::rotation_between(&Vector3::x(), &self.axis)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI));
        let r = rot.to_rotation_matrix();
        let inertia = r.matrix() * Matrix3::from_diagonal(&(unit * rho)) * r.matrix().transpose();
        MassModel {
            mass_kg: v * rho,
            com_m: self.center_m,
            inertia_kg_m2: inertia,
        }
    }
}

/// Mass, centre of mass and inertia tensor about the centre of mass, in a body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassModel {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass (m).
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass (kg·m²).
    pub inertia_kg_m2: Matrix3<f64>,
}

impl MassModel {
    /// The sum of `solids` (parallel-axis theorem); zero mass for none.
    #[must_use]
    pub fn of(solids: &[Solid]) -> Self {
        let parts: Vec<Self> = solids.iter().map(Solid::mass_model).collect();
        let mass_kg: f64 = parts.iter().map(|p| p.mass_kg).sum();
        let com_m = if mass_kg > 0.0 {
            parts
                .iter()
                .map(|p| p.com_m * p.mass_kg)
                .sum::<Vector3<f64>>()
                / mass_kg
        } else {
            Vector3::zeros()
        };
        let inertia_kg_m2 = parts
            .iter()
            .map(|p| {
                let d = p.com_m - com_m;
                p.inertia_kg_m2
                    + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass_kg
            })
            .sum();
        Self {
            mass_kg,
            com_m,
            inertia_kg_m2,
        }
    }
}

/// A body of the robot as parts: its name and its solids in its frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PartBody {
    /// Its name in the scene.
    pub name: String,
    /// What it is made of.
    pub solids: Vec<Solid>,
}

impl PartBody {
    /// A body of `solids`.
    #[must_use]
    pub fn new(name: impl Into<String>, solids: Vec<Solid>) -> Self {
        Self {
            name: name.into(),
            solids,
        }
    }

    /// Its mass model.
    #[must_use]
    pub fn mass_model(&self) -> MassModel {
        MassModel::of(&self.solids)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::material::{ALUMINIUM, BEARING_STEEL};

    #[test]
    fn a_steel_ball_weighs_what_a_handbook_says() {
        // A 40 mm bearing ball: 0.262 kg.
        let s = Solid::new("ball", Shape::Sphere { radius_m: 0.02 }, BEARING_STEEL);
        assert!((s.mass_kg() - 0.2617).abs() < 1e-3, "{}", s.mass_kg());
        let m = s.mass_model();
        assert!((m.inertia_kg_m2[(0, 0)] - 0.4 * 0.2617 * 4e-4).abs() < 1e-7);
    }

    #[test]
    fn a_thin_shell_tends_to_two_thirds_m_r_squared_and_a_thin_tube_to_m_r_squared() {
        let shell = Solid::new(
            "s",
            Shape::Shell {
                radius_m: 0.1,
                wall_m: 1e-5,
            },
            BEARING_STEEL,
        )
        .mass_model();
        let ratio = shell.inertia_kg_m2[(0, 0)] / (shell.mass_kg * 0.01);
        assert!((ratio - 2.0 / 3.0).abs() < 1e-3, "{ratio}");
        let tube = Solid::new(
            "t",
            Shape::Tube {
                radius_m: 0.02,
                wall_m: 1e-6,
                length_m: 1.0,
            },
            ALUMINIUM,
        )
        .along(Vector3::z())
        .mass_model();
        let spin = tube.inertia_kg_m2[(2, 2)] / (tube.mass_kg * 4e-4);
        assert!((spin - 1.0).abs() < 1e-3, "{spin}");
        let across = tube.inertia_kg_m2[(0, 0)] / tube.mass_kg;
        assert!(
            (across - (4e-4 / 2.0 + 1.0 / 12.0)).abs() < 1e-4,
            "{across}"
        );
    }

    #[test]
    fn two_masses_combine_by_the_parallel_axis_theorem() {
        let ball = Solid::new("b", Shape::Sphere { radius_m: 0.01 }, BEARING_STEEL);
        let m = ball.mass_kg();
        let both = MassModel::of(&[
            ball.clone().at(Vector3::new(-0.5, 0.0, 0.0)),
            ball.at(Vector3::new(0.5, 0.0, 0.0)),
        ]);
        assert!(both.com_m.norm() < 1e-12);
        let expected = 2.0 * (0.4 * m * 1e-4 + m * 0.25);
        assert!((both.inertia_kg_m2[(1, 1)] - expected).abs() < 1e-9);
        assert!((both.inertia_kg_m2[(0, 0)] - 2.0 * 0.4 * m * 1e-4).abs() < 1e-12);
    }
}
