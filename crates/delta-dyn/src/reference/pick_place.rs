//! The industry's standard pick-and-place cycle: up 25 mm, across 305 mm,
//! down 25 mm, and back, each segment on a smooth jerk-limited profile.

use crate::error::{Error, check};
use crate::model::params::HOME;
use crate::reference::trajectory::{Pose, Trajectory};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The 25 / 305 / 25 mm cycle along +x, starting at rest at `pick`.
///
/// Each half cycle spends 20 % of its time going up, 60 % across and 20 %
/// down. Every segment follows the 7th-order rest-to-rest profile
/// `s(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷`, whose velocity, acceleration and
/// jerk vanish at both ends: the path is C³ and the jerk bounded
/// (`|s'''| ≤ 52.5 / T³` per unit length).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PickPlace {
    /// Where each cycle starts and ends, m.
    pub pick: [f64; 3],
    /// Lift height, m. Default 0.025.
    pub lift_m: f64,
    /// Horizontal distance from pick to place, m. Default 0.305.
    pub span_m: f64,
    /// Duration of one full cycle (there and back), s. Default 2.0.
    pub cycle_s: f64,
}

impl Default for PickPlace {
    fn default() -> Self {
        Self {
            pick: [-0.1525, 0.0, HOME[2]],
            lift_m: 0.025,
            span_m: 0.305,
            cycle_s: 2.0,
        }
    }
}

/// The rest-to-rest profile and its first two derivatives at τ ∈ [0, 1].
fn septic(tau: f64) -> (f64, f64, f64) {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    let t4 = t3 * tau;
    (
        t4 * (35.0 - 84.0 * tau + 70.0 * t2 - 20.0 * t3),
        t3 * (140.0 - 420.0 * tau + 420.0 * t2 - 140.0 * t3),
        t2 * (420.0 - 1680.0 * tau + 2100.0 * t2 - 840.0 * t3),
    )
}

impl PickPlace {
    /// The default cycle with another cycle time, validated.
    pub fn with_cycle(cycle_s: f64) -> Result<Self, Error> {
        let p = Self {
            cycle_s,
            ..Self::default()
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks the cycle's parameters.
    pub fn validate(&self) -> Result<(), Error> {
        check("cycle_s", self.cycle_s, self.cycle_s > 0.0, "(0, inf)")?;
        check("lift_m", self.lift_m, self.lift_m >= 0.0, "[0, inf)")?;
        check("span_m", self.span_m, self.span_m >= 0.0, "[0, inf)")?;
        for &c in &self.pick {
            check("pick", c, true, "finite coordinates")?;
        }
        Ok(())
    }

    /// The corners of one cycle and the duration of each segment.
    fn segments(&self) -> [(Vector3<f64>, Vector3<f64>, f64); 6] {
        let p0 = Vector3::from(self.pick);
        let up = Vector3::z() * self.lift_m;
        let across = Vector3::x() * self.span_m;
        let half = self.cycle_s / 2.0;
        let (tv, th) = (0.2 * half, 0.6 * half);
        let (p1, p2) = (p0 + up, p0 + up + across);
        let p3 = p0 + across;
        [
            (p0, p1, tv),
            (p1, p2, th),
            (p2, p3, tv),
            (p3, p2, tv),
            (p2, p1, th),
            (p1, p0, tv),
        ]
    }
}

impl Trajectory for PickPlace {
    fn name(&self) -> &str {
        "pick-place"
    }
    fn pose(&self, t: f64) -> Pose {
        let mut tc = t.max(0.0) % self.cycle_s;
        for (a, b, dur) in self.segments() {
            if tc <= dur {
                let (s, ds, dds) = septic(tc / dur);
                let d = b - a;
                return Pose {
                    x: a + d * s,
                    xd: d * (ds / dur),
                    xdd: d * (dds / (dur * dur)),
                };
            }
            tc -= dur;
        }
        Pose {
            x: Vector3::from(self.pick),
            xd: Vector3::zeros(),
            xdd: Vector3::zeros(),
        }
    }
}
