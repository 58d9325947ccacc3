//! The MCAP log of a run on a robot of any number of joints (a MuJoCo
//! model under `slit2fnn.mujoco.track`): the Delta log's `/joint_state`
//! and `/torque` channels with one entry per joint, its `/events`, and a
//! 3-D scene (`/robot`) of the model's shapes where they were and where
//! the reference puts them.
//!
//! The log is written whole from the run's record when the run ends: its
//! file is opened by [`JointsLog::create`] before the run (a path that
//! cannot be written is said before any simulation), written to a
//! temporary file beside the path, and renamed over it only when complete
//! ([`delta_files::AtomicFile`]); a log dropped unwritten leaves nothing.
//!
//! ```
//! use delta_log::joints_log::{JointsLog, JointsLogOptions, JointsRecord};
//!
//! let dir = std::env::temp_dir().join(format!("joints-log-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("two-joints.mcap");
//! let options = JointsLogOptions::new(vec!["shoulder".into(), "elbow".into()]);
//! let log = JointsLog::create(&path, options)?;
//! // Two control periods of two joints, row-major.
//! let (t, zeros) = ([0.0, 0.01], [0.0; 4]);
//! let q = [0.1, 0.2, 0.11, 0.19];
//! let record = JointsRecord {
//!     t_s: &t,
//!     q: &q,
//!     q_ref: &q,
//!     qd: &zeros,
//!     qd_ref: &zeros,
//!     tau: &zeros,
//!     tau_pd: &zeros,
//!     tau_nn: &zeros,
//!     ctrl: &zeros,
//!     gear: &[1.0, 1.0],
//!     saturated: &[false; 4],
//! };
//! let counts = log.write(&record, None, &[])?;
//! assert_eq!(counts["/joint_state"], 2);
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), delta_dyn::Error>(())
//! ```

use crate::compression::LogCompression;
use crate::errors::mcap_err;
use crate::messages::{Color, Event, Point, Pose, Primitive, Quaternion, Stamp, stamp};
use crate::seek_buf::SeekBuf;
use crate::writer::{Channels, Mcap, fill_data_section_crc, mcap_writer};
use delta_files::AtomicFile;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The topics of a joints log and the schema each uses: the numeric ones
/// `ros2msg` / `cdr` (their definitions below), the others `jsonschema` /
/// `json` (those of [`crate::schemas::schema`]). The numeric schemas'
/// names differ from the Delta log's, whose arrays hold three entries.
pub const JOINTS_TOPICS: [(&str, &str); 4] = [
    ("/joint_state", "slit2fnn/msg/JointStates"),
    ("/torque", "slit2fnn/msg/JointTorques"),
    ("/events", "slit2fnn.Event"),
    ("/robot", "foxglove.SceneUpdate"),
];

/// The ROS 2 definition of `/joint_state` in a joints log: the Delta
/// log's fields as sequences of one entry per joint.
pub const JOINT_STATE_DEFINITION: &str =
    "# Joint angles (rad) and rates (rad/s) with their references, error = q_ref - q;
# one entry per joint, in the order of the log's `joints` metadata.
builtin_interfaces/Time timestamp
float64[] q
float64[] q_ref
float64[] qd
float64[] qd_ref
float64[] error
";

/// The ROS 2 definition of `/torque` in a joints log.
pub const TORQUE_DEFINITION: &str =
    "# The controller's torque and its PD and learned parts, N m (tau = tau_pd - tau_nn;
# computed torque: tau_pd is its feedback and -tau_nn its model's part);
# applied: the torque the actuator gave, ctrl times gear after its ctrlrange, N m;
# saturated: the command was clipped by the ctrlrange. One entry per joint.
builtin_interfaces/Time timestamp
float64[] tau
float64[] tau_pd
float64[] tau_nn
float64[] applied
bool[] saturated
";

/// The 3-D scene's messages at most this often, Hz (as the Delta log's).
pub const SCENE_RATE_HZ: f64 = 50.0;

/// How a joints log is written, besides its path and its record.
#[derive(Debug, Clone)]
pub struct JointsLogOptions {
    /// The joints' names, in the record's column order (the log's `joints`
    /// metadata, joined by commas).
    pub joints: Vec<String>,
    /// The run's own metadata (the controller, the model, the settings),
    /// stored in the log's `run` metadata record beside `joints`.
    pub metadata: BTreeMap<String, String>,
    /// How the chunks are compressed. Default none.
    pub compression: LogCompression,
}

impl JointsLogOptions {
    /// A log of the `joints`, uncompressed, without other metadata.
    pub fn new(joints: Vec<String>) -> Self {
        Self {
            joints,
            metadata: BTreeMap::new(),
            compression: LogCompression::default(),
        }
    }
}

/// A run's record: one row per control period, one column per joint, each
/// array row-major (`steps × joints` values).
#[derive(Debug, Clone, Copy)]
pub struct JointsRecord<'a> {
    /// The control periods' times, s.
    pub t_s: &'a [f64],
    /// The measured angles, rad.
    pub q: &'a [f64],
    /// The reference's angles, rad.
    pub q_ref: &'a [f64],
    /// The measured rates, rad/s.
    pub qd: &'a [f64],
    /// The reference's rates, rad/s.
    pub qd_ref: &'a [f64],
    /// The controller's torque, N·m.
    pub tau: &'a [f64],
    /// Its PD part, N·m.
    pub tau_pd: &'a [f64],
    /// Its learned part (subtracted), N·m.
    pub tau_nn: &'a [f64],
    /// The actuators' controls after their ctrlrange (torque / gear).
    pub ctrl: &'a [f64],
    /// Each joint's actuator gear, N·m per unit of control (one a joint).
    pub gear: &'a [f64],
    /// Whether each command was clipped.
    pub saturated: &'a [bool],
}

/// A shape of the 3-D scene: a MuJoCo geom as Foxglove draws it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    /// A box (a MuJoCo box, plane or mesh's bounding box).
    Cube,
    /// An ellipsoid (a MuJoCo sphere or ellipsoid).
    Sphere,
    /// A cylinder along its z axis (a MuJoCo cylinder or capsule).
    Cylinder,
}

/// One shape of the scene: its kind, full extents along its own axes (m)
/// and colour (red, green, blue, alpha in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// How it is drawn.
    pub kind: ShapeKind,
    /// Its extents along its x, y and z axes, m.
    pub size_m: [f64; 3],
    /// Its colour.
    pub rgba: [f64; 4],
}

/// Shapes that never move (a model's world and what is welded to it),
/// with one pose each: drawn once, in the first scene message, as the
/// entity `world`.
#[derive(Debug, Clone, Copy)]
pub struct FixedShapes<'a> {
    /// The shapes.
    pub shapes: &'a [Shape],
    /// Their positions: `shapes × 3`, m.
    pub position_m: &'a [f64],
    /// Their orientations: `shapes × 4` (x, y, z, w).
    pub orientation: &'a [f64],
}

/// Where the scene's shapes are at some of the run's times: per frame,
/// per shape, a position (x, y, z, m) and an orientation (a unit
/// quaternion x, y, z, w), row-major; the shapes that never move beside.
#[derive(Debug, Clone, Copy)]
pub struct SceneFrames<'a> {
    /// The shapes that never move, if any.
    pub fixed: Option<FixedShapes<'a>>,
    /// The moving shapes, in the order of the poses.
    pub shapes: &'a [Shape],
    /// The frames' times, s.
    pub t_s: &'a [f64],
    /// The shapes' positions: `frames × shapes × 3`.
    pub position_m: &'a [f64],
    /// The shapes' orientations: `frames × shapes × 4`.
    pub orientation: &'a [f64],
    /// The same for the robot at the reference (drawn translucent), if
    /// given: positions and orientations.
    pub reference: Option<(&'a [f64], &'a [f64])>,
}

/// An event of the run: a joint's takeover, a warning, an interruption.
#[derive(Debug, Clone, PartialEq)]
pub struct LogEvent {
    /// When, s.
    pub t_s: f64,
    /// Its kind (`takeover`, `warning`, `interrupted`, ...).
    pub kind: String,
    /// What happened, in a line.
    pub description: String,
}

/// A joints log opened at its path, to be written once from the run's
/// record ([`write`](Self::write)); dropped unwritten, it leaves nothing.
pub struct JointsLog {
    file: AtomicFile,
    path: PathBuf,
    options: JointsLogOptions,
}

impl JointsLog {
    /// Opens the log at `path` (a temporary file beside it, created
    /// exclusively): a folder that does not exist, a folder at `path`, a
    /// file that cannot be made are errors here, naming the path.
    pub fn create(path: &Path, options: JointsLogOptions) -> Result<Self, delta_dyn::Error> {
        let at = |e: delta_dyn::Error| e.at_output(path);
        delta_files::check_file_output(path).map_err(at)?;
        if options.joints.is_empty() {
            return Err(at(delta_dyn::Error::Sink(
                "a joints log needs at least one joint".into(),
            )));
        }
        let file = AtomicFile::create_seekable(path).map_err(at)?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
            options,
        })
    }

    /// Writes the record's messages (every period), the scene's (its
    /// frames), the events, and the metadata; then renames the file over
    /// the path. Returns the messages written per topic. An error (a
    /// record whose arrays do not match, a write that failed) leaves
    /// nothing at the path and names it.
    pub fn write(
        self,
        record: &JointsRecord<'_>,
        scene: Option<&SceneFrames<'_>>,
        events: &[LogEvent],
    ) -> Result<BTreeMap<&'static str, u64>, delta_dyn::Error> {
        let Self {
            mut file,
            path,
            options,
        } = self;
        let written = (|| {
            check_record(record, options.joints.len())?;
            if let Some(s) = scene {
                check_scene(s)?;
            }
            let out = SeekBuf::new(file.handle()?).map_err(mcap_err)?;
            let mut w = Messages::new(mcap_writer(out, options.compression)?, &options)?;
            w.record(record, options.joints.len())?;
            if let Some(s) = scene {
                w.scene(s)?;
            }
            for e in events {
                w.event(e)?;
            }
            let counts = w.counts();
            let mut out = w.finish()?;
            fill_data_section_crc(&mut out).map_err(mcap_err)?;
            std::io::Write::flush(&mut out).map_err(mcap_err)?;
            file.commit()?;
            Ok(counts)
        })();
        written.map_err(|e: delta_dyn::Error| e.at_output(&path))
    }
}

/// The error of a record or scene whose arrays do not fit together (the
/// caller's mistake, not the user's).
fn mismatch(what: &str, len: usize, expected: usize) -> delta_dyn::Error {
    delta_dyn::Error::Sink(format!(
        "the log's `{what}` has {len} values where {expected} were expected"
    ))
}

fn check_record(r: &JointsRecord<'_>, n: usize) -> Result<(), delta_dyn::Error> {
    let rows = r.t_s.len() * n;
    for (what, a) in [
        ("q", r.q),
        ("q_ref", r.q_ref),
        ("qd", r.qd),
        ("qd_ref", r.qd_ref),
        ("tau", r.tau),
        ("tau_pd", r.tau_pd),
        ("tau_nn", r.tau_nn),
        ("ctrl", r.ctrl),
    ] {
        if a.len() != rows {
            return Err(mismatch(what, a.len(), rows));
        }
    }
    if r.saturated.len() != rows {
        return Err(mismatch("saturated", r.saturated.len(), rows));
    }
    if r.gear.len() != n {
        return Err(mismatch("gear", r.gear.len(), n));
    }
    Ok(())
}

fn check_scene(s: &SceneFrames<'_>) -> Result<(), delta_dyn::Error> {
    let poses = s.t_s.len() * s.shapes.len();
    let mut all = vec![
        ("position_m", s.position_m, 3),
        ("orientation", s.orientation, 4),
    ];
    if let Some((p, o)) = s.reference {
        all.extend([
            ("reference position", p, 3),
            ("reference orientation", o, 4),
        ]);
    }
    for (what, a, k) in all {
        if a.len() != poses * k {
            return Err(mismatch(what, a.len(), poses * k));
        }
    }
    if let Some(f) = &s.fixed {
        let m = f.shapes.len();
        for (what, a, k) in [
            ("fixed.position_m", f.position_m, 3),
            ("fixed.orientation", f.orientation, 4),
        ] {
            if a.len() != m * k {
                return Err(mismatch(what, a.len(), m * k));
            }
        }
    }
    Ok(())
}

/// A CDR message with sequences: the 4-byte little-endian encapsulation,
/// the time, then the fields, each aligned to its size from the end of the
/// encapsulation as CDR requires (a sequence's length is a `uint32`; its
/// `float64` elements start at a multiple of 8).
struct Cdr(Vec<u8>);

impl Cdr {
    fn start(t: f64) -> Self {
        let mut b = Vec::with_capacity(256);
        b.extend_from_slice(&[0, 1, 0, 0]);
        let st = stamp(t);
        b.extend_from_slice(&(st.sec.min(i32::MAX as u64) as i32).to_le_bytes());
        b.extend_from_slice(&(st.nsec as u32).to_le_bytes());
        Self(b)
    }

    fn align(&mut self, n: usize) {
        while (self.0.len() - 4) % n != 0 {
            self.0.push(0);
        }
    }

    fn len(&mut self, n: usize) {
        self.align(4);
        self.0.extend_from_slice(&(n as u32).to_le_bytes());
    }

    fn f64s(&mut self, v: impl ExactSizeIterator<Item = f64>) -> &mut Self {
        self.len(v.len());
        self.align(8);
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
        self
    }

    fn bools(&mut self, v: &[bool]) -> &mut Self {
        self.len(v.len());
        self.0.extend(v.iter().map(|&b| u8::from(b)));
        self
    }
}

/// Index of each topic in [`JOINTS_TOPICS`].
#[derive(Clone, Copy)]
enum Topic {
    JointState,
    Torque,
    Events,
    Robot,
}

/// The file's writer with its channels, message by message.
struct Messages {
    writer: Mcap,
    channels: Channels<{ JOINTS_TOPICS.len() }>,
}

/// The ROS 2 definition of a joints log's numeric `topic`, if it is one.
fn definition(topic: &str) -> Option<String> {
    let d = match topic {
        "/joint_state" => JOINT_STATE_DEFINITION,
        "/torque" => TORQUE_DEFINITION,
        _ => return None,
    };
    Some(format!("{d}{}", crate::cdr::TIME))
}

impl Messages {
    fn new(mut writer: Mcap, options: &JointsLogOptions) -> Result<Self, delta_dyn::Error> {
        let channels = Channels::add(&mut writer, &JOINTS_TOPICS, definition, |_| true)?;
        let mut metadata = options.metadata.clone();
        metadata.insert("joints".into(), options.joints.join(","));
        metadata.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata,
            })
            .map_err(mcap_err)?;
        Ok(Self { writer, channels })
    }

    fn put(&mut self, topic: Topic, t: f64, data: &[u8]) -> Result<(), delta_dyn::Error> {
        self.channels
            .write(&mut self.writer, topic as usize, t, data)
    }

    fn record(&mut self, r: &JointsRecord<'_>, n: usize) -> Result<(), delta_dyn::Error> {
        for (k, &t) in r.t_s.iter().enumerate() {
            let row = |a| chunk(a, k, n);
            let (q, q_ref) = (row(r.q), row(r.q_ref));
            let mut js = Cdr::start(t);
            js.f64s(q.iter().copied())
                .f64s(q_ref.iter().copied())
                .f64s(row(r.qd).iter().copied())
                .f64s(row(r.qd_ref).iter().copied())
                .f64s(q_ref.iter().zip(q).map(|(a, b)| a - b));
            self.put(Topic::JointState, t, &js.0)?;
            let mut tq = Cdr::start(t);
            tq.f64s(row(r.tau).iter().copied())
                .f64s(row(r.tau_pd).iter().copied())
                .f64s(row(r.tau_nn).iter().copied())
                .f64s(row(r.ctrl).iter().zip(r.gear).map(|(c, g)| c * g))
                .bools(chunk(r.saturated, k, n));
            self.put(Topic::Torque, t, &tq.0)?;
        }
        Ok(())
    }

    fn scene(&mut self, s: &SceneFrames<'_>) -> Result<(), delta_dyn::Error> {
        let m = s.shapes.len();
        for (f, &t) in s.t_s.iter().enumerate() {
            let mut entities = Vec::with_capacity(3);
            if let (0, Some(w)) = (f, &s.fixed) {
                entities.push(entity(
                    t,
                    "world",
                    w.shapes,
                    (w.position_m, w.orientation),
                    1.0,
                ));
            }
            let model = (
                chunk(s.position_m, f, m * 3),
                chunk(s.orientation, f, m * 4),
            );
            entities.push(entity(t, "model", s.shapes, model, 1.0));
            if let Some((p, o)) = s.reference {
                entities.push(entity(
                    t,
                    "reference",
                    s.shapes,
                    (chunk(p, f, m * 3), chunk(o, f, m * 4)),
                    0.3,
                ));
            }
            let update = Update {
                deletions: [],
                entities,
            };
            let data = serde_json::to_vec(&update).map_err(mcap_err)?;
            self.put(Topic::Robot, t, &data)?;
        }
        Ok(())
    }

    fn event(&mut self, e: &LogEvent) -> Result<(), delta_dyn::Error> {
        let message = Event::new(e.t_s, &e.kind, e.description.clone());
        let data = serde_json::to_vec(&message).map_err(mcap_err)?;
        self.put(Topic::Events, e.t_s, &data)
    }

    fn counts(&self) -> BTreeMap<&'static str, u64> {
        self.channels.counts(&JOINTS_TOPICS)
    }

    /// Writes the summary section and gives the file's buffer back.
    fn finish(mut self) -> Result<SeekBuf<std::fs::File>, delta_dyn::Error> {
        self.writer.finish().map_err(mcap_err)?;
        Ok(self.writer.into_inner())
    }
}

/// Row `i` of `a`, rows of `len` values (a period's joints, a frame's
/// poses).
fn chunk<T>(a: &[T], i: usize, len: usize) -> &[T] {
    &a[i * len..(i + 1) * len]
}

/// Foxglove's cylinder: a primitive with the scales of its two ends (1:
/// a straight cylinder).
#[derive(Serialize)]
struct Cylinder {
    pose: Pose,
    size: Point,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

/// A scene entity of any number of shapes (the Delta's has one of each).
#[derive(Serialize)]
struct Entity {
    timestamp: Stamp,
    frame_id: &'static str,
    id: &'static str,
    lifetime: Stamp,
    frame_locked: bool,
    metadata: [(); 0],
    arrows: [(); 0],
    cubes: Vec<Primitive>,
    spheres: Vec<Primitive>,
    cylinders: Vec<Cylinder>,
    lines: [(); 0],
    triangles: [(); 0],
    texts: [(); 0],
    models: [(); 0],
}

#[derive(Serialize)]
struct Update {
    deletions: [(); 0],
    entities: Vec<Entity>,
}

/// The entity `id` at `t`: each shape at its pose (`positions`: 3 a
/// shape, `orientations`: 4 a shape, x y z w), its alpha times `alpha`.
/// Its lifetime is 0, "until replaced": `world`, sent once, stays;
/// `model` and `reference` are replaced frame by frame.
fn entity(
    t: f64,
    id: &'static str,
    shapes: &[Shape],
    (positions, orientations): (&[f64], &[f64]),
    alpha: f64,
) -> Entity {
    let mut e = Entity {
        timestamp: stamp(t),
        frame_id: "world",
        id,
        lifetime: stamp(0.0),
        frame_locked: false,
        metadata: [],
        arrows: [],
        cubes: Vec::new(),
        spheres: Vec::new(),
        cylinders: Vec::new(),
        lines: [],
        triangles: [],
        texts: [],
        models: [],
    };
    let poses = positions.chunks_exact(3).zip(orientations.chunks_exact(4));
    for (s, (p, o)) in shapes.iter().zip(poses) {
        let [r, g, b, a] = s.rgba;
        let pose = Pose {
            position: Point {
                x: p[0],
                y: p[1],
                z: p[2],
            },
            orientation: Quaternion {
                x: o[0],
                y: o[1],
                z: o[2],
                w: o[3],
            },
        };
        let size = Point {
            x: s.size_m[0],
            y: s.size_m[1],
            z: s.size_m[2],
        };
        let color = Color {
            r,
            g,
            b,
            a: a * alpha,
        };
        match s.kind {
            ShapeKind::Cube => e.cubes.push(Primitive { pose, size, color }),
            ShapeKind::Sphere => e.spheres.push(Primitive { pose, size, color }),
            ShapeKind::Cylinder => e.cylinders.push(Cylinder {
                pose,
                size,
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            }),
        }
    }
    e
}
