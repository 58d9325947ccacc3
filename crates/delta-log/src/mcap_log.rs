//! The MCAP log of a run: the numeric channels in CDR ([`crate::cdr`]),
//! events and a 3-D view through Foxglove's well-known schemas in JSON,
//! written to a temporary file that is renamed over the requested path only
//! when it is complete.

use crate::atomic::AtomicFile;
use crate::cdr;
use crate::json_template::{JsonTemplate, placeholder};
use crate::messages::{self, Event, FrameTransform, Pose, SceneUpdate, Stamp, stamp};
use crate::seek_buf::SeekBuf;
use delta_dyn::{Delta, Sample, Sink, Vector3};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::collections::VecDeque;
use std::io::{Seek, Write};

/// How the chunks of a log are compressed.
///
/// Measured on sim 3 fully logged at 1 kHz (`docs/PERFORMANCE.md`): none
/// 10.5 MB, 1.70 × the unlogged run's wall time, lz4 5.4 MB 3.17 ×, zstd
/// (level 1) 4.4 MB 3.41 × (medians of 7 rounds in turns of `delta-cli
/// run --preset sim3`, process start included, each log a new file, at
/// `80b1338`). The compressors are fed the
/// records a few bytes at a time by the `mcap` crate, so their cost is
/// per write as much as per byte. Foxglove, Python's `mcap` and
/// `delta-cli inspect` read all three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogCompression {
    /// Uncompressed chunks (default: the fastest, the largest).
    #[default]
    None,
    /// LZ4 frames.
    Lz4,
    /// Zstandard, level 1.
    Zstd,
}

impl LogCompression {
    /// Every variant with its name.
    pub const ALL: [(Self, &'static str); 3] = [
        (Self::None, "none"),
        (Self::Lz4, "lz4"),
        (Self::Zstd, "zstd"),
    ];

    /// The name (`none`, `lz4`, `zstd`).
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(c, _)| *c == self)
            .map_or("none", |(_, n)| n)
    }
}

impl core::str::FromStr for LogCompression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(c, _)| *c)
            .ok_or_else(|| format!("`{s}` is not a log compression: none, lz4 or zstd"))
    }
}

/// Poses kept in the path messages.
const PATH_POSES: usize = 500;

/// Room for one pose's JSON in a path (106–141 bytes in sim 3's log).
const POSE_JSON_BYTES: usize = 160;

/// Topics and the schema each uses: the numeric ones `ros2msg` / `cdr`
/// ([`crate::cdr::SCHEMAS`]), the others `jsonschema` / `json`.
pub const TOPICS: [(&str, &str); 9] = [
    ("/joint_state", "slit2fnn/msg/JointState"),
    ("/torque", "slit2fnn/msg/Torque"),
    ("/tcp", "slit2fnn/msg/ToolCentrePoint"),
    ("/learning", "slit2fnn/msg/Learning"),
    ("/events", "slit2fnn.Event"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/tf", "foxglove.FrameTransform"),
    ("/path/reference", "foxglove.PosesInFrame"),
    ("/path/actual", "foxglove.PosesInFrame"),
];

fn time_schema() -> Value {
    json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}})
}

fn point_schema() -> Value {
    json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}})
}

fn pose_schema() -> Value {
    json!({"type": "object", "properties": {
        "position": point_schema(),
        "orientation": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}}
    }})
}

/// The JSON schema of each schema name.
pub fn schema(name: &str) -> Value {
    let color = json!({"type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}});
    let obj =
        |title: &str, props: Value| json!({"title": title, "type": "object", "properties": props});
    match name {
        "slit2fnn.Event" => obj(
            name,
            json!({"timestamp": time_schema(), "kind": {"type": "string"}, "description": {"type": "string"}}),
        ),
        "foxglove.FrameTransform" => obj(
            name,
            json!({"timestamp": time_schema(), "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
            "translation": point_schema(), "rotation": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}}}),
        ),
        "foxglove.PosesInFrame" => obj(
            name,
            json!({"timestamp": time_schema(), "frame_id": {"type": "string"}, "poses": {"type": "array", "items": pose_schema()}}),
        ),
        _ => obj(
            "foxglove.SceneUpdate",
            json!({
                "deletions": {"type": "array"},
                "entities": {"type": "array", "items": {"type": "object", "properties": {
                    "timestamp": time_schema(), "frame_id": {"type": "string"}, "id": {"type": "string"},
                    "lifetime": time_schema(), "frame_locked": {"type": "boolean"}, "metadata": {"type": "array"},
                    "arrows": {"type": "array"}, "cubes": {"type": "array", "items": {"type": "object", "properties": {"pose": pose_schema(), "size": point_schema(), "color": color}}},
                    "spheres": {"type": "array", "items": {"type": "object", "properties": {"pose": pose_schema(), "size": point_schema(), "color": color}}},
                    "cylinders": {"type": "array"}, "lines": {"type": "array", "items": {"type": "object", "properties": {
                        "type": {"type": "integer"}, "pose": pose_schema(), "thickness": {"type": "number"}, "scale_invariant": {"type": "boolean"},
                        "points": {"type": "array", "items": point_schema()}, "color": color, "colors": {"type": "array"}, "indices": {"type": "array"}}}},
                    "triangles": {"type": "array"}, "texts": {"type": "array"}, "models": {"type": "array"}}}}
            }),
        ),
    }
}

/// Writes the messages of a run into an MCAP file, on the thread of
/// [`McapSink`]'s writer: the file, its channels and the message counts.
struct McapWriter {
    /// `None` once the log is finished.
    writer: Option<mcap::Writer<SeekBuf<std::fs::File>>>,
    file: AtomicFile,
    /// Channel id per topic, in the order of [`TOPICS`].
    channels: [u16; TOPICS.len()],
    seq: u32,
    /// Messages written per topic, in the order of [`TOPICS`].
    counts: [u64; TOPICS.len()],
}

/// Turns samples into the log's messages, on the run's thread, so that
/// the writer thread only writes. Measured on sim 3 logged at 1 kHz
/// (`docs/PERFORMANCE.md`): about 105 M instructions on the run's thread
/// (77.5 M of them the simulation) and 81 M on the writer's, where the
/// writer alone took 121 M when it also serialized.
///
/// The numeric channels are written in CDR ([`crate::cdr`]) and copied
/// into the batch; the others are serialized straight from typed structs
/// ([`crate::messages`]) into the batch: no JSON value trees. The scene, frame and pose
/// messages are written from templates ([`Templates`]), formatting only
/// the numbers that change. The tool paths keep each pose's JSON once and
/// join the last 500 for each path message.
struct Encoder {
    robot: Delta,
    templates: Templates,
    every: usize,
    scene_every: usize,
    path_every: usize,
    seen: usize,
    last_payload: Option<f64>,
    last_controller: Option<usize>,
    path_ref: VecDeque<Vec<u8>>,
    path_act: VecDeque<Vec<u8>>,
}

/// The messages of a batch of samples, serialized: their bytes end to
/// end, and each one's topic, log time (s) and end in `bytes`.
#[derive(Default)]
struct Encoded {
    bytes: Vec<u8>,
    messages: Vec<(Topic, f64, usize)>,
    samples: usize,
}

impl Encoded {
    fn push(&mut self, topic: Topic, t: f64, data: &[u8]) {
        self.bytes.extend_from_slice(data);
        self.messages.push((topic, t, self.bytes.len()));
    }

    /// [`push`](Self::push) of the message `write` appends to the bytes,
    /// written in place; on an error the bytes are as they were.
    fn push_written<E>(
        &mut self,
        topic: Topic,
        t: f64,
        write: impl FnOnce(&mut Vec<u8>) -> Result<(), E>,
    ) -> Result<(), E> {
        let start = self.bytes.len();
        if let Err(e) = write(&mut self.bytes) {
            self.bytes.truncate(start);
            return Err(e);
        }
        self.messages.push((topic, t, self.bytes.len()));
        Ok(())
    }

    fn clear(&mut self) {
        self.bytes.clear();
        self.messages.clear();
        self.samples = 0;
    }
}

/// Index of each topic in [`TOPICS`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Topic {
    JointState = 0,
    Torque,
    Tcp,
    Learning,
    Events,
    Robot,
    Tf,
    PathReference,
    PathActual,
}

/// Key of the exact run description (JSON) in the `run` metadata record.
pub const SPEC_KEY: &str = "spec";

/// The `run` metadata record of a log: the exact run description as JSON
/// (`spec`, which [`spec_from_log`](crate::spec_from_log) reads back to
/// replay the run bit for bit), the same as TOML for people (`spec_toml`),
/// the controller's name, `source` (who wrote it) and the version. Callers
/// add their own keys (the CLI its command line).
pub fn run_metadata(spec: &delta_dyn::RunSpec, source: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::from([
        (SPEC_KEY.to_string(), spec.to_json()),
        (
            "controller".to_string(),
            spec.controller.kind().name().to_string(),
        ),
        ("source".to_string(), source.to_string()),
        ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ]);
    if let Ok(t) = spec.to_toml() {
        m.insert("spec_toml".to_string(), t);
    }
    m
}

/// An I/O or MCAP error as a one-line message (the operating system's
/// reason included: `mcap`'s own text for an I/O error names none, so a
/// full disk said only "I/O error from writing").
pub fn mcap_err(e: impl Into<McapOrIo>) -> delta_dyn::Error {
    let text = match e.into() {
        McapOrIo::Io(io) => io.to_string(),
        McapOrIo::Mcap(mcap::McapError::Io(io)) => io.to_string(),
        McapOrIo::Mcap(other) => other.to_string(),
        McapOrIo::Json(j) => j.to_string(),
    };
    delta_dyn::Error::Sink(format!("writing the MCAP log: {text}"))
}

/// What [`mcap_err`] takes.
#[derive(Debug)]
pub enum McapOrIo {
    /// An error of the `mcap` crate.
    Mcap(mcap::McapError),
    /// An I/O error.
    Io(std::io::Error),
    /// A message that did not serialize.
    Json(serde_json::Error),
}

impl From<serde_json::Error> for McapOrIo {
    fn from(e: serde_json::Error) -> Self {
        Self::Json(e)
    }
}

impl From<mcap::McapError> for McapOrIo {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e)
    }
}

impl From<std::io::Error> for McapOrIo {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// How a run is logged: everything an MCAP log needs besides its path and
/// its samples.
///
/// ```no_run
/// use delta_dyn::{Cancel, Preset, RunSpec};
/// use delta_log::{LogCompression, LogOptions, McapSink};
///
/// let run = RunSpec::preset(Preset::Sim3).validate()?;
/// let options = LogOptions {
///     log_rate_hz: Some(100.0),
///     compression: LogCompression::Zstd,
///     ..LogOptions::for_run(&run)
/// };
/// let mut log = McapSink::create("sim3.mcap".as_ref(), options)?;
/// run.run(&mut log, &Cancel::new())?;
/// log.finish()?;
/// # Ok::<(), delta_dyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LogOptions {
    /// The robot of the run (its geometry draws the 3-D scene).
    pub robot: Delta,
    /// The run's control period, s.
    pub dt_s: f64,
    /// Rate of the numeric channels, Hz; None: every control step (the
    /// 3-D scene is logged at up to 50 Hz whatever this is).
    pub log_rate_hz: Option<f64>,
    /// The run's metadata, stored as the log's `run` metadata record
    /// ([`run_metadata`] gives the description and its source).
    pub metadata: BTreeMap<String, String>,
    /// How the chunks are compressed. Default none.
    pub compression: LogCompression,
}

impl LogOptions {
    /// A log of every step of `run`, uncompressed, without metadata.
    pub fn for_run(run: &delta_dyn::ValidRun) -> Self {
        Self {
            robot: run.robot().clone(),
            dt_s: run.spec().dt_s,
            log_rate_hz: None,
            metadata: BTreeMap::new(),
            compression: LogCompression::default(),
        }
    }
}

impl McapWriter {
    /// The file with its header, schemas, channels and metadata written,
    /// and the encoder of its messages.
    fn create(
        path: &std::path::Path,
        options: LogOptions,
    ) -> Result<(Self, Encoder), delta_dyn::Error> {
        let LogOptions {
            robot,
            dt_s,
            log_rate_hz,
            metadata,
            compression,
        } = options;
        let file = AtomicFile::create_seekable(path)?;
        let out = SeekBuf::new(file.handle()?).map_err(mcap_err)?;
        let mut writer = mcap::WriteOptions::new()
            .compression(match compression {
                LogCompression::None => None,
                LogCompression::Lz4 => Some(mcap::Compression::Lz4),
                LogCompression::Zstd => Some(mcap::Compression::Zstd),
            })
            // Level 1 (zstd) on the writer thread: measured on sim 3
            // against the crate's default (level 3 on a pool of
            // compression threads), as fast on wall time, a smaller file,
            // and no extra threads per log for sweeps that log every run.
            .compression_level(1)
            .compression_threads(0)
            // The CRCs are `SeekBuf`'s: the crate's hash each piece it
            // writes, seven a message record (a logged sim 3 run's writer
            // thread: 81 M instructions with them, 57 M with these,
            // docs/PERFORMANCE.md). The data section's CRC,
            // filled in by `finish`, covers every chunk's bytes (`inspect`
            // checks it: a flipped byte is found); the chunks' own are 0,
            // the MCAP specification's "not computed". (The crate's data
            // section CRC is wrong without its chunk CRCs: 0.26 adds the
            // chunks to it through their hashers.)
            .calculate_chunk_crcs(false)
            .calculate_data_section_crc(false)
            .profile("")
            .create(out)
            .map_err(mcap_err)?;
        let mut schemas = BTreeMap::new();
        let mut channels = [0u16; TOPICS.len()];
        for (k, (topic, name)) in TOPICS.into_iter().enumerate() {
            let (schema_encoding, data, encoding) = match crate::cdr::schema_text(topic) {
                Some(text) => ("ros2msg", text.into_bytes(), "cdr"),
                None => (
                    "jsonschema",
                    serde_json::to_vec(&schema(name)).map_err(mcap_err)?,
                    "json",
                ),
            };
            let id = match schemas.get(name) {
                Some(&id) => id,
                None => {
                    let id = writer
                        .add_schema(name, schema_encoding, &data)
                        .map_err(mcap_err)?;
                    schemas.insert(name, id);
                    id
                }
            };
            channels[k] = writer
                .add_channel(id, topic, encoding, &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata,
            })
            .map_err(mcap_err)?;
        let steps_per = |hz: f64| ((1.0 / (hz * dt_s)).round() as usize).max(1);
        let every = log_rate_hz.map_or(1, steps_per);
        let encoder = Encoder {
            templates: Templates::new(&robot)?,
            robot,
            every,
            scene_every: every.max(steps_per(50.0)),
            path_every: steps_per(5.0).max(every),
            seen: 0,
            last_payload: None,
            last_controller: None,
            path_ref: VecDeque::with_capacity(PATH_POSES + 1),
            path_act: VecDeque::with_capacity(PATH_POSES + 1),
        };
        let writer = Self {
            writer: Some(writer),
            file,
            channels,
            seq: 0,
            counts: [0; TOPICS.len()],
        };
        Ok((writer, encoder))
    }

    /// Messages written per topic.
    fn counts(&self) -> BTreeMap<&'static str, u64> {
        TOPICS.iter().map(|t| t.0).zip(self.counts).collect()
    }

    /// Writes the messages of `batch`.
    fn write_all(&mut self, batch: &Encoded) -> Result<(), delta_dyn::Error> {
        let mut start = 0;
        for &(topic, t, end) in &batch.messages {
            self.write(topic, t, &batch.bytes[start..end])?;
            start = end;
        }
        Ok(())
    }

    /// Writes `data` as a message on `topic` at log time `t`.
    fn write(&mut self, topic: Topic, t: f64, data: &[u8]) -> Result<(), delta_dyn::Error> {
        let ns = messages::nanos(t);
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic as usize],
            sequence: self.seq,
            log_time: ns,
            publish_time: ns,
        };
        self.seq = self.seq.wrapping_add(1);
        self.writer
            .as_mut()
            .ok_or_else(already_finished)?
            .write_to_known_channel(&header, data)
            .map_err(mcap_err)?;
        self.counts[topic as usize] += 1;
        Ok(())
    }

    /// Writes the summary section, flushes (so that an error of the last
    /// write is reported, not lost in a drop) and renames the file over the
    /// requested path. A second call does nothing.
    fn finish(&mut self) -> Result<(), delta_dyn::Error> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        w.finish().map_err(mcap_err)?;
        let mut out = w.into_inner();
        fill_data_section_crc(&mut out).map_err(mcap_err)?;
        out.flush().map_err(mcap_err)?;
        self.file.commit()
    }

    /// Removes the partial file (the requested path is left untouched).
    fn abandon(self) {
        drop(self.writer);
        self.file.discard();
    }
}

/// Writes the CRC-32 of the data section into its data end record, from
/// the finished log still held in `out` ([`crate::mcap_tail`]: the footer
/// says where the summary starts, and the data end record ends there).
/// The summary's CRC, which starts after it, does not change. Left 0
/// ("not computed") if any of it is no longer held or the stream's CRC is
/// not known, which the `mcap` writer's appends and seeks within a chunk
/// never cause (the integrity tests of `inspect` fail if they did).
fn fill_data_section_crc<W: Write + Seek>(out: &mut SeekBuf<W>) -> std::io::Result<()> {
    use crate::mcap_tail::{DATA_END_HEAD, DATA_END_LEN, FOOTER_LEN, data_end, footer_at};
    let len = out.stream_position()?;
    let Some(at) = footer_at(len) else {
        return Ok(());
    };
    let Some(footer) = out.held(at, FOOTER_LEN) else {
        return Ok(());
    };
    let end = data_end(at, crate::mcap_tail::summary_start(footer));
    let Some(data_end_at) = end.checked_sub(DATA_END_LEN as u64) else {
        return Ok(());
    };
    if out.held(data_end_at, DATA_END_HEAD.len()) != Some(&DATA_END_HEAD[..]) {
        return Ok(());
    }
    if let Some(crc) = out.crc_of_prefix(data_end_at) {
        out.patch_held(data_end_at + DATA_END_HEAD.len() as u64, &crc.to_le_bytes())?;
    }
    Ok(())
}

/// The JSON messages written from templates ([`crate::json_template`]),
/// made once per log from the robot's geometry.
struct Templates {
    /// `/robot`: the numbers of [`scene_numbers`].
    scene: JsonTemplate<24>,
    /// `/tf`: the platform's position.
    tf: JsonTemplate<3>,
    /// A path's pose: the tool's position.
    pose: JsonTemplate<3>,
}

impl Templates {
    fn new(robot: &Delta) -> Result<Self, delta_dyn::Error> {
        let v = |k: usize| Vector3::new(placeholder(k), placeholder(k + 1), placeholder(k + 2));
        let (elbows, joints) = ([v(6), v(9), v(12)], [v(15), v(18), v(21)]);
        let scene = scene_at(robot, Stamp::PLACEHOLDER, &v(0), &v(3), &elbows, &joints);
        let tf = FrameTransform::platform(Stamp::PLACEHOLDER, &v(0));
        // The placeholders are negative and of the order of 1e-300: no
        // valid robot has such a length, so the templates are always made.
        fn made<const N: usize>(
            t: Option<JsonTemplate<N>>,
            what: &str,
        ) -> Result<JsonTemplate<N>, delta_dyn::Error> {
            t.ok_or_else(|| {
                delta_dyn::Error::Sink(format!("the MCAP log's {what} template could not be made"))
            })
        }
        Ok(Self {
            scene: made(JsonTemplate::new(&scene, true), "scene")?,
            tf: made(JsonTemplate::new(&tf, true), "frame")?,
            pose: made(JsonTemplate::new(&Pose::at(&v(0)), false), "pose")?,
        })
    }
}

/// The elbows at joint angles `q`, and the forearms' platform ends with the
/// platform at `x` (m).
fn moving_points(
    robot: &Delta,
    q: &Vector3<f64>,
    x: &Vector3<f64>,
) -> ([Vector3<f64>; 3], [Vector3<f64>; 3]) {
    let r = robot.params().platform_radius_m;
    (
        core::array::from_fn(|i| robot.elbow(i, q[i])),
        core::array::from_fn(|i| x + robot.arm_direction(i) * r),
    )
}

/// The numbers of a scene message that change, in the order of its
/// template: the platform, the target, the elbows, the forearms' ends.
fn scene_numbers(
    x: &Vector3<f64>,
    x_ref: &Vector3<f64>,
    elbows: &[Vector3<f64>; 3],
    joints: &[Vector3<f64>; 3],
) -> [f64; 24] {
    let mut n = [0.0; 24];
    let points = [x, x_ref].into_iter().chain(elbows).chain(joints);
    for (chunk, p) in n.chunks_exact_mut(3).zip(points) {
        chunk.copy_from_slice(p.as_slice());
    }
    n
}

/// The scene message: the base and the shoulders from the robot, the rest
/// from the moving points.
fn scene_at(
    robot: &Delta,
    timestamp: Stamp,
    x: &Vector3<f64>,
    x_ref: &Vector3<f64>,
    elbows: &[Vector3<f64>; 3],
    joints: &[Vector3<f64>; 3],
) -> SceneUpdate {
    let p = robot.params();
    let mut base = Vec::with_capacity(4);
    let mut arms = Vec::with_capacity(6);
    let mut forearms = Vec::with_capacity(6);
    for i in 0..3 {
        let shoulder = robot.arm_direction(i) * p.base_radius_m;
        base.push(messages::Point::from(&shoulder));
        arms.extend([messages::Point::from(&shoulder), (&elbows[i]).into()]);
        forearms.extend([messages::Point::from(&elbows[i]), (&joints[i]).into()]);
    }
    base.push(base[0]);
    SceneUpdate::delta(
        timestamp,
        x,
        x_ref,
        2.0 * p.platform_radius_m,
        [base, arms, forearms],
    )
}

impl Encoder {
    /// Serializes `msg` into `out` on `topic` at `t`.
    fn send(
        out: &mut Encoded,
        topic: Topic,
        t: f64,
        msg: &impl serde::Serialize,
    ) -> Result<(), delta_dyn::Error> {
        out.push_written(topic, t, |bytes| serde_json::to_writer(bytes, msg))
            .map_err(mcap_err)
    }

    /// Writes the message of `template` with `numbers` and the stamp of `t`
    /// into `out` on `topic` at `t`: [`send`](Self::send) for a template.
    fn send_template<const N: usize>(
        out: &mut Encoded,
        topic: Topic,
        t: f64,
        template: &JsonTemplate<N>,
        numbers: &[f64; N],
    ) -> Result<(), delta_dyn::Error> {
        out.push_written(topic, t, |bytes| template.write(bytes, stamp(t), numbers))
            .map_err(mcap_err)
    }

    /// A path message into `out`: its head, then the kept poses joined.
    fn send_path(&self, out: &mut Encoded, topic: Topic, t: f64) -> Result<(), delta_dyn::Error> {
        let poses = match topic {
            Topic::PathReference => &self.path_ref,
            _ => &self.path_act,
        };
        out.push_written(topic, t, |bytes| {
            bytes.extend_from_slice(b"{\"timestamp\":");
            serde_json::to_writer(&mut *bytes, &messages::stamp(t))?;
            bytes.extend_from_slice(b",\"frame_id\":\"world\",\"poses\":[");
            for (k, p) in poses.iter().enumerate() {
                if k > 0 {
                    bytes.push(b',');
                }
                bytes.extend_from_slice(p);
            }
            bytes.extend_from_slice(b"]}");
            Ok::<(), serde_json::Error>(())
        })
        .map_err(mcap_err)
    }

    /// The messages of sample `s`, into `out`.
    fn record(&mut self, s: &Sample, out: &mut Encoded) -> Result<(), delta_dyn::Error> {
        let k = self.seen;
        self.seen += 1;
        if self.last_payload != Some(s.payload_kg) {
            if self.last_payload.is_some() {
                let e = Event::new(s.t, "payload", format!("payload {} kg", s.payload_kg));
                Self::send(out, Topic::Events, s.t, &e)?;
            }
            self.last_payload = Some(s.payload_kg);
        }
        if self.last_controller != Some(s.controller) {
            if self.last_controller.is_some() {
                let description = format!("controller {} takes over", s.controller);
                let e = Event::new(s.t, "controller-switch", description);
                Self::send(out, Topic::Events, s.t, &e)?;
            }
            self.last_controller = Some(s.controller);
        }
        if k % self.every == 0 {
            out.push(Topic::JointState, s.t, &cdr::joint_state_bytes(s));
            out.push(Topic::Torque, s.t, &cdr::torque_bytes(s));
            out.push(Topic::Tcp, s.t, &cdr::tcp_bytes(s));
            if let Some(l) = &s.learning {
                out.push(Topic::Learning, s.t, &cdr::learning_bytes(s.t, l));
            }
        }
        if k % self.scene_every == 0 {
            let (elbows, joints) = moving_points(&self.robot, &s.q, &s.x);
            let numbers = scene_numbers(&s.x, &s.x_ref, &elbows, &joints);
            let scene = &self.templates.scene;
            Self::send_template(out, Topic::Robot, s.t, scene, &numbers)?;
            // The platform as a frame, so a 3D panel can follow it.
            let x = [s.x.x, s.x.y, s.x.z];
            Self::send_template(out, Topic::Tf, s.t, &self.templates.tf, &x)?;
        }
        if k % self.every.max(20) == 0 {
            // The paths show the last PATH_POSES poses: bounded messages
            // however long the run.
            for (path, x) in [(&mut self.path_ref, &s.x_ref), (&mut self.path_act, &s.x)] {
                let mut pose = if path.len() == PATH_POSES {
                    path.pop_front().unwrap_or_default()
                } else {
                    // One allocation, not five doublings.
                    Vec::with_capacity(POSE_JSON_BYTES)
                };
                pose.clear();
                let x = [x.x, x.y, x.z];
                // A pose has no stamp: the one passed fills no hole.
                self.templates
                    .pose
                    .write(&mut pose, Stamp::PLACEHOLDER, &x)
                    .map_err(mcap_err)?;
                path.push_back(pose);
            }
        }
        if k % self.path_every == 0 {
            self.send_path(out, Topic::PathReference, s.t)?;
            self.send_path(out, Topic::PathActual, s.t)?;
        }
        out.samples += 1;
        Ok(())
    }
}

/// The error of a sample or message after the log was finished.
fn already_finished() -> delta_dyn::Error {
    delta_dyn::Error::Sink("the MCAP log is already finished".into())
}

/// The error of a log whose writer thread is gone without one of its own.
fn writer_stopped() -> delta_dyn::Error {
    delta_dyn::Error::Sink("the MCAP log writer stopped".into())
}

/// Samples whose messages are handed to the writer thread at a time.
const BATCH: usize = 256;

/// Batches in flight at most (the simulation waits beyond: bounded memory,
/// about 2.6 MB at sim 3's 1.1 KB of messages a sample).
const IN_FLIGHT: usize = 8;

/// What the writer thread gives back: the writer and its first error.
type Written = (McapWriter, Result<(), delta_dyn::Error>);

/// Streams a run into an MCAP file on a writer thread of its own: the
/// run's thread serializes each sample's messages and hands them over in
/// batches, the writer thread writes (and compresses) them, so a logged
/// run takes about the longer of the two, not their sum
/// (`docs/PERFORMANCE.md`).
///
/// The file is written to a temporary file beside the requested path and
/// renamed over it by [`finish`](Sink::finish); dropped without it (or
/// [`abandon`](Self::abandon)ed), nothing appears at the path. A write
/// error on the writer thread stops the run at its next sample.
pub struct McapSink {
    encoder: Encoder,
    batch: Encoded,
    to_writer: Option<std::sync::mpsc::SyncSender<Encoded>>,
    /// Batches the writer has written, emptied, for reuse (their buffers
    /// keep their capacity: no allocation per batch).
    recycled: std::sync::mpsc::Receiver<Encoded>,
    worker: Option<std::thread::JoinHandle<Written>>,
    failed: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The writer, back from its thread.
    done: Option<McapWriter>,
    counts: BTreeMap<&'static str, u64>,
    /// The path the user gave (for messages).
    path: std::path::PathBuf,
}

impl McapSink {
    /// A log at `path` (written to a temporary file beside it) of a run as
    /// `options` describe it. The file and its first records are written
    /// before this returns, so a path that cannot be written is an error
    /// here.
    pub fn create(path: &std::path::Path, options: LogOptions) -> Result<Self, delta_dyn::Error> {
        Self::start(path, options).map_err(|e| e.at_output(path))
    }

    /// [`create`](Self::create) before its error names the log.
    fn start(path: &std::path::Path, options: LogOptions) -> Result<Self, delta_dyn::Error> {
        use std::sync::atomic::{AtomicBool, Ordering};
        let (mut writer, encoder) = McapWriter::create(path, options)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Encoded>(IN_FLIGHT);
        let (give_back, recycled) = std::sync::mpsc::channel::<Encoded>();
        let failed = std::sync::Arc::new(AtomicBool::new(false));
        let flag = failed.clone();
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                for mut batch in rx {
                    if let Err(e) = writer.write_all(&batch) {
                        flag.store(true, Ordering::Release);
                        return (writer, Err(e));
                    }
                    batch.clear();
                    // The run may be over and the receiver gone: then the
                    // buffer is simply dropped.
                    let _ = give_back.send(batch);
                }
                (writer, Ok(()))
            })
            .map_err(|e| delta_dyn::Error::Sink(format!("cannot start the log writer: {e}")))?;
        Ok(Self {
            encoder,
            batch: Encoded::default(),
            to_writer: Some(tx),
            recycled,
            worker: Some(worker),
            failed,
            done: None,
            counts: BTreeMap::new(),
            path: path.to_path_buf(),
        })
    }

    /// Sends what is batched, stops the writer thread and takes the writer
    /// back with its error, if any.
    fn join(&mut self) -> Result<(), delta_dyn::Error> {
        if let Some(tx) = self.to_writer.take() {
            if !self.batch.messages.is_empty() {
                // A closed channel means the writer stopped: its error is
                // returned below.
                let _ = tx.send(std::mem::take(&mut self.batch));
            }
        }
        let Some(worker) = self.worker.take() else {
            return match self.done {
                Some(_) => Ok(()),
                None => Err(writer_stopped()),
            };
        };
        match worker.join() {
            Ok((w, result)) => {
                self.counts = w.counts();
                self.done = Some(w);
                result
            }
            Err(_) => Err(writer_stopped()),
        }
    }

    /// The writer's error once it has stopped (joined for it).
    fn stopped_error(&mut self) -> delta_dyn::Error {
        self.join().err().unwrap_or_else(writer_stopped)
    }

    /// Messages written per topic, once the log is finished (empty
    /// before).
    pub fn counts(&self) -> BTreeMap<&'static str, u64> {
        self.counts.clone()
    }

    /// Completes the file and renames it over the requested path (the
    /// same as [`Sink::finish`], for an owned log).
    pub fn finish(mut self) -> Result<(), delta_dyn::Error> {
        Sink::finish(&mut self)
    }

    /// Removes the partial file (the requested path is left untouched).
    pub fn abandon(mut self) {
        let _ = self.join();
        if let Some(w) = self.done.take() {
            w.abandon();
        }
    }

    /// [`Sink::record`] before its error names the log.
    fn push_sample(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
        if self.failed.load(std::sync::atomic::Ordering::Acquire) {
            return Err(self.stopped_error());
        }
        let Some(tx) = &self.to_writer else {
            return Err(already_finished());
        };
        self.encoder.record(s, &mut self.batch)?;
        if self.batch.samples == BATCH {
            // A batch the writer is done with, or one as large as this one
            // (allocated once, not grown by doubling).
            let next = self.recycled.try_recv().unwrap_or_else(|_| Encoded {
                bytes: Vec::with_capacity(self.batch.bytes.len()),
                messages: Vec::with_capacity(self.batch.messages.len()),
                samples: 0,
            });
            let full = std::mem::replace(&mut self.batch, next);
            if tx.send(full).is_err() {
                return Err(self.stopped_error());
            }
        }
        Ok(())
    }

    /// [`Sink::finish`] before its error names the log.
    fn complete(&mut self) -> Result<(), delta_dyn::Error> {
        self.join()?;
        match self.done.as_mut() {
            Some(w) => w.finish(),
            None => Ok(()),
        }
    }
}

impl Sink for McapSink {
    /// Encodes a sample; an error (the writer's, the encoder's) names the
    /// log.
    fn record(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
        self.push_sample(s).map_err(|e| e.at_output(&self.path))
    }

    /// Waits for the writer thread, writes the summary section, flushes
    /// (so that an error of the last write is reported, not lost in a
    /// drop) and renames the file over the requested path; an error names
    /// the log. A second call does nothing.
    fn finish(&mut self) -> Result<(), delta_dyn::Error> {
        self.complete().map_err(|e| e.at_output(&self.path))
    }
}

impl Drop for McapSink {
    /// Stops the writer thread; the writer then drops its temporary file.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use delta_dyn::DeltaParams;

    /// A message written in place that fails leaves the batch as it was:
    /// no partial bytes for the next message to start with.
    #[test]
    fn a_failed_write_in_place_leaves_the_batch_as_it_was() {
        let mut batch = Encoded::default();
        batch.push(Topic::Events, 0.5, b"{}");
        let failed = batch.push_written(Topic::Robot, 1.0, |bytes| {
            bytes.extend_from_slice(b"{\"half");
            Err("broken")
        });
        assert_eq!(failed, Err("broken"));
        assert_eq!(batch.bytes, b"{}");
        assert_eq!(batch.messages, [(Topic::Events, 0.5, 2)]);
        batch
            .push_written(Topic::Tf, 2.0, |bytes| {
                bytes.extend_from_slice(b"[1]");
                Ok::<(), ()>(())
            })
            .unwrap();
        assert_eq!(batch.bytes, b"{}[1]");
        assert_eq!(batch.messages[1], (Topic::Tf, 2.0, 5));
    }

    /// The templates write the bytes serde writes for the typed messages,
    /// for two robots and poses all over (and off) the workspace.
    #[test]
    fn templates_write_what_serde_writes() {
        let odd = DeltaParams {
            base_radius_m: 0.1234567,
            platform_radius_m: 0.0371,
            shoulder_angles_deg: [0.0, 115.5, 240.0],
            ..DeltaParams::default()
        };
        for params in [DeltaParams::default(), odd] {
            let robot = Delta::new(params).unwrap();
            let tpl = Templates::new(&robot).unwrap();
            let mut rng = delta_dyn::Gaussian::new(0x2545_f491_4f6c_dd1d);
            let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
            for k in 0..500 {
                let t = k as f64 * 0.0213;
                let mut v =
                    || Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.2, 0.0));
                let (q, x, x_ref) = (v(), v(), v());
                let (elbows, joints) = moving_points(&robot, &q, &x);
                let scene = scene_at(&robot, stamp(t), &x, &x_ref, &elbows, &joints);
                let mut out = Vec::new();
                let numbers = scene_numbers(&x, &x_ref, &elbows, &joints);
                tpl.scene.write(&mut out, stamp(t), &numbers).unwrap();
                assert_eq!(out, serde_json::to_vec(&scene).unwrap(), "scene {k}");
                let xs = [x.x, x.y, x.z];
                out.clear();
                tpl.tf.write(&mut out, stamp(t), &xs).unwrap();
                let tf = FrameTransform::platform(stamp(t), &x);
                assert_eq!(out, serde_json::to_vec(&tf).unwrap(), "tf {k}");
                out.clear();
                tpl.pose.write(&mut out, stamp(t), &xs).unwrap();
                assert_eq!(out, serde_json::to_vec(&Pose::at(&x)).unwrap(), "pose {k}");
            }
        }
    }

    /// The writer's errors reach the user naming the log as given; a
    /// file's own errors, which name it already, pass unchanged. (What a
    /// full disk gives, checked by hand on a 1 MB tmpfs: `error:
    /// /tmp/small/a.mcap: writing the MCAP log: No space left on device`;
    /// `test_hostile.py` runs a write refused part-way.)
    #[test]
    fn a_logs_errors_name_its_path() {
        let p = std::path::Path::new("runs/a.mcap");
        let e = mcap_err(std::io::Error::other("disk full")).at_output(p);
        assert_eq!(
            e.to_string(),
            "runs/a.mcap: writing the MCAP log: disk full"
        );
        let io = delta_dyn::Error::Io {
            path: "runs/a.mcap".into(),
            source: std::io::Error::other("denied"),
        };
        assert_eq!(io.at_output(p).to_string(), "runs/a.mcap: denied");
    }
}
