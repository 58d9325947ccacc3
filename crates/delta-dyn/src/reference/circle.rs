//! The paper's circle (Eq. 62) and the helix of Eq. (63).

use crate::model::params::HOME;
use crate::reference::trajectory::{Pose, Trajectory};
use nalgebra::Vector3;

/// A circle in a horizontal plane, optionally with a sinusoidal height:
/// `x = cx + r cos(ω t + φ)`, `y = cy + r sin(ω t + φ)`,
/// `z = z0 − a sin(2π f t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Circle {
    /// Name reported by [`Trajectory::name`].
    pub name: &'static str,
    /// Centre (x, y), m.
    pub center: [f64; 2],
    /// Radius, m.
    pub radius: f64,
    /// Angular rate ω, rad/s.
    pub omega: f64,
    /// Phase φ, rad.
    pub phase: f64,
    /// Mean height z0, m.
    pub z0: f64,
    /// Height amplitude a, m.
    pub z_amp: f64,
    /// Height frequency f, Hz.
    pub z_freq: f64,
}

impl Circle {
    /// The circle of Eq. (62): centre (0.1, 0), radius 0.1 m, one lap in
    /// 4 s, starting at (0, 0, −0.6769).
    pub fn paper() -> Self {
        Self {
            name: "circle",
            center: [0.1, 0.0],
            radius: 0.1,
            omega: core::f64::consts::FRAC_PI_2,
            phase: core::f64::consts::PI,
            z0: HOME[2],
            z_amp: 0.0,
            z_freq: 0.0,
        }
    }

    /// The trajectory of Eq. (63), which we call `helix`: the same circle
    /// with `z = −0.025 sin(2π t) − 0.6769`.
    pub fn helix() -> Self {
        Self {
            name: "helix",
            z_amp: 0.025,
            z_freq: 1.0,
            ..Self::paper()
        }
    }
}

impl Trajectory for Circle {
    fn name(&self) -> &str {
        self.name
    }
    fn pose(&self, t: f64) -> Pose {
        let (w, r) = (self.omega, self.radius);
        let (s, c) = (w * t + self.phase).sin_cos();
        let wz = 2.0 * core::f64::consts::PI * self.z_freq;
        let (sz, cz) = (wz * t).sin_cos();
        Pose {
            x: Vector3::new(
                self.center[0] + r * c,
                self.center[1] + r * s,
                self.z0 - self.z_amp * sz,
            ),
            xd: Vector3::new(-r * w * s, r * w * c, -self.z_amp * wz * cz),
            xdd: Vector3::new(-r * w * w * c, -r * w * w * s, self.z_amp * wz * wz * sz),
        }
    }
}
