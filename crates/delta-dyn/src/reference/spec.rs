//! The reference of a run as data: which trajectory, with its parameters,
//! as it is written in a run description (TOML or JSON).

use crate::error::Error;
use crate::reference::circle::Circle;
use crate::reference::pick_place::PickPlace;
use crate::reference::trajectory::Trajectory;
use crate::reference::waypoints::Waypoints;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A tool-centre trajectory in a [`RunSpec`](crate::sim::spec::RunSpec), tagged by
/// `kind`:
///
/// ```toml
/// [trajectory]
/// kind = "pick-place"   # or "circle", "helix", "waypoints"
/// cycle_s = 1.5
/// ```
///
/// Waypoints carry their points, so a description (and a log that stores
/// it) replays without the CSV file it was read from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// The circle of Eq. (62) ([`Circle::paper`]).
    Circle {},
    /// Eq. (63), the circle with a sinusoidal height ([`Circle::helix`]).
    Helix {},
    /// The 25/305/25 mm pick-and-place cycle ([`PickPlace`], every field
    /// optional).
    PickPlace(PickPlace),
    /// A clamped cubic spline through `(t, x, y, z)` points, s and m
    /// ([`Waypoints`]).
    Waypoints {
        /// The points, at least two, times strictly increasing from ≥ 0.
        points: Vec<[f64; 4]>,
    },
    /// The caller's own trajectory (a Python function), given to
    /// [`ValidRun::with_trajectory`](crate::sim::valid::ValidRun::with_trajectory).
    External {},
}

impl Default for TrajectorySpec {
    /// The helix of Eq. (63), the trajectory of the paper's sim 3.
    fn default() -> Self {
        Self::Helix {}
    }
}

impl TrajectorySpec {
    /// The trajectory's short name, as reports and the CLI call it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Circle {} => "circle",
            Self::Helix {} => "helix",
            Self::PickPlace(_) => "pick-place",
            Self::Waypoints { .. } => "waypoints",
            Self::External {} => "external",
        }
    }

    /// The trajectory, its parameters checked.
    pub fn build(&self) -> Result<Arc<dyn Trajectory>, Error> {
        Ok(match self {
            Self::Circle {} => Arc::new(Circle::paper()),
            Self::Helix {} => Arc::new(Circle::helix()),
            Self::PickPlace(p) => {
                p.validate()?;
                Arc::new(p.clone())
            }
            Self::Waypoints { points } => Arc::new(Waypoints::new(points)?),
            Self::External {} => {
                return Err(Error::External {
                    what: "trajectory",
                    message: "the description names the caller's own trajectory (a function); \
                              give the function too (from Python: simulate(trajectory=f))"
                        .into(),
                });
            }
        })
    }
}
