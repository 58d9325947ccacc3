//! The log's JSON messages (events and the 3-D view) as typed structs,
//! serialized by serde straight into a buffer: the JSON the schemas of
//! [`schema`](crate::schemas::schema) describe, with no value trees built per
//! message.

use delta_dyn::Vector3;
use serde::Serialize;

/// Nanoseconds of simulation time `t` (s), the log time of its messages.
pub fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// A Foxglove time.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stamp {
    pub(crate) sec: u64,
    pub(crate) nsec: u64,
}

impl Stamp {
    /// The stamp a message template is made with
    /// ([`crate::json_template`]): no log reaches 4·10⁹ s.
    pub(crate) const PLACEHOLDER: Stamp = Stamp {
        sec: 4_000_000_001,
        nsec: 987_654_321,
    };
}

/// The time `t` (s) as a Foxglove time.
pub fn stamp(t: f64) -> Stamp {
    let ns = nanos(t);
    Stamp {
        sec: ns / 1_000_000_000,
        nsec: ns % 1_000_000_000,
    }
}

/// `/events`: a payload change or a controller switch (a joints log's:
/// a takeover, a warning, an interruption).
#[derive(Serialize)]
pub struct Event<'a> {
    timestamp: Stamp,
    kind: &'a str,
    description: String,
}

impl<'a> Event<'a> {
    /// An event at `t`.
    pub fn new(t: f64, kind: &'a str, description: String) -> Self {
        Self {
            timestamp: stamp(t),
            kind,
            description,
        }
    }
}

/// A point, m.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Point {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

impl From<&Vector3<f64>> for Point {
    fn from(v: &Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Quaternion {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) w: f64,
}

const IDENTITY: Quaternion = Quaternion {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

/// A pose without rotation at `position`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Pose {
    pub(crate) position: Point,
    pub(crate) orientation: Quaternion,
}

impl Pose {
    /// The pose at `x`, unrotated.
    pub fn at(x: &Vector3<f64>) -> Self {
        Self {
            position: x.into(),
            orientation: IDENTITY,
        }
    }
}

/// `/tf`: the platform frame in the world.
#[derive(Serialize)]
pub struct FrameTransform {
    timestamp: Stamp,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: Point,
    rotation: Quaternion,
}

impl FrameTransform {
    /// The platform at `x` (m) at `timestamp`.
    pub fn platform(timestamp: Stamp, x: &Vector3<f64>) -> Self {
        Self {
            timestamp,
            parent_frame_id: "world",
            child_frame_id: "platform",
            translation: x.into(),
            rotation: IDENTITY,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Color {
    pub(crate) r: f64,
    pub(crate) g: f64,
    pub(crate) b: f64,
    pub(crate) a: f64,
}

const fn color(r: f64, g: f64, b: f64) -> Color {
    Color { r, g, b, a: 1.0 }
}

#[derive(Serialize)]
pub(crate) struct Primitive {
    pub(crate) pose: Pose,
    pub(crate) size: Point,
    pub(crate) color: Color,
}

#[derive(Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    pose: Pose,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<Point>,
    color: Color,
    colors: [(); 0],
    indices: [(); 0],
}

#[derive(Serialize)]
struct Entity {
    timestamp: Stamp,
    frame_id: &'static str,
    id: &'static str,
    lifetime: Stamp,
    frame_locked: bool,
    metadata: [(); 0],
    arrows: [(); 0],
    cylinders: [(); 0],
    triangles: [(); 0],
    texts: [(); 0],
    models: [(); 0],
    cubes: [Primitive; 1],
    spheres: [Primitive; 1],
    lines: [Line; 3],
}

/// `/robot`: the base, arms and forearms as lines, the platform as a cube
/// and the target as a sphere.
#[derive(Serialize)]
pub struct SceneUpdate {
    deletions: [(); 0],
    entities: [Entity; 1],
}

impl SceneUpdate {
    /// The robot at `timestamp`: the platform at `x`, `platform_m` wide,
    /// the target at `x_ref` (m), and the polylines `[base (closed), arms,
    /// forearms]` (segments as point pairs for the last two).
    pub fn delta(
        timestamp: Stamp,
        x: &Vector3<f64>,
        x_ref: &Vector3<f64>,
        platform_m: f64,
        [base, arms, forearms]: [Vec<Point>; 3],
    ) -> Self {
        let origin = Pose::at(&Vector3::zeros());
        let line = |kind, points, thickness, color| Line {
            kind,
            pose: origin,
            thickness,
            scale_invariant: false,
            points,
            color,
            colors: [],
            indices: [],
        };
        Self {
            deletions: [],
            entities: [Entity {
                timestamp,
                frame_id: "world",
                id: "delta",
                lifetime: stamp(0.0),
                frame_locked: false,
                metadata: [],
                arrows: [],
                cylinders: [],
                triangles: [],
                texts: [],
                models: [],
                cubes: [Primitive {
                    pose: Pose::at(x),
                    size: Point {
                        x: platform_m,
                        y: platform_m,
                        z: 0.01,
                    },
                    color: color(0.9, 0.6, 0.1),
                }],
                spheres: [Primitive {
                    pose: Pose::at(x_ref),
                    size: Point {
                        x: 0.01,
                        y: 0.01,
                        z: 0.01,
                    },
                    color: color(0.1, 0.8, 0.2),
                }],
                lines: [
                    line(0, base, 0.01, color(0.5, 0.5, 0.5)),
                    line(2, arms, 0.02, color(0.2, 0.4, 0.9)),
                    line(2, forearms, 0.008, color(0.7, 0.7, 0.75)),
                ],
            }],
        }
    }
}
