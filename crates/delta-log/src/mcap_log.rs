//! The MCAP log of a run: the project's own JSON channels and a 3-D view
//! through Foxglove's well-known schemas, written to a temporary file that
//! is renamed over the requested path only when it is complete.

use crate::atomic::AtomicFile;
use delta_dyn::{Delta, Sample, Sink, Vector3};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{BufWriter, Write};

/// Poses kept in the path messages.
const PATH_POSES: usize = 500;

/// Topics and the schema each uses (schema encoding `jsonschema`, message
/// encoding `json`).
pub const TOPICS: [(&str, &str); 9] = [
    ("/joint_state", "slit2fnn.JointState"),
    ("/torque", "slit2fnn.Torque"),
    ("/tcp", "slit2fnn.ToolCentrePoint"),
    ("/learning", "slit2fnn.Learning"),
    ("/events", "slit2fnn.Event"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/tf", "foxglove.FrameTransform"),
    ("/path/reference", "foxglove.PosesInFrame"),
    ("/path/actual", "foxglove.PosesInFrame"),
];

fn vec3_schema() -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3})
}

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
        "slit2fnn.JointState" => obj(
            name,
            json!({"timestamp": time_schema(), "q": vec3_schema(), "q_ref": vec3_schema(), "qd": vec3_schema(), "qd_ref": vec3_schema(), "error": vec3_schema()}),
        ),
        "slit2fnn.Torque" => obj(
            name,
            json!({"timestamp": time_schema(), "tau": vec3_schema(), "tau_pd": vec3_schema(), "tau_nn": vec3_schema()}),
        ),
        "slit2fnn.ToolCentrePoint" => obj(
            name,
            json!({"timestamp": time_schema(), "x": vec3_schema(), "x_ref": vec3_schema(), "error": vec3_schema(), "payload_kg": {"type": "number"}}),
        ),
        "slit2fnn.Learning" => obj(
            name,
            json!({"timestamp": time_schema(), "joints": {"type": "array", "items": {"type": "object", "properties": {
            "q": {"type": "number"}, "c_e": {"type": "array"}, "c_de": {"type": "array"}, "alpha_ratio": {"type": "array"}, "f": {"type": "array"}, "guards": {"type": "object"}}}}}),
        ),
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

fn stamp(t: f64) -> Value {
    let ns = (t * 1e9).round().max(0.0) as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn point(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn identity_pose() -> Value {
    json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}})
}

/// Streams a run into an MCAP file.
pub struct McapSink {
    /// `None` once the log is finished.
    writer: Option<mcap::Writer<BufWriter<std::fs::File>>>,
    file: AtomicFile,
    channels: BTreeMap<&'static str, u16>,
    seq: u32,
    robot: Delta,
    every: usize,
    scene_every: usize,
    path_every: usize,
    seen: usize,
    last_payload: Option<f64>,
    last_controller: Option<usize>,
    path_ref: Vec<Value>,
    path_act: Vec<Value>,
    /// Time of the last sample written, s.
    pub last_t: f64,
    /// Messages written per topic.
    pub counts: BTreeMap<&'static str, u64>,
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

/// An I/O or MCAP error as a one-line message.
pub fn mcap_err(e: impl std::fmt::Display) -> delta_dyn::Error {
    delta_dyn::Error::Sink(format!("MCAP log: {e}"))
}

impl McapSink {
    /// A log at `path` (written to a temporary file beside it) for a run
    /// of `robot` at control period `dt_s`, logging the numeric channels at
    /// `log_rate_hz` (None = every step), the 3-D scene at up to 50 Hz.
    pub fn create(
        path: &std::path::Path,
        robot: Delta,
        dt_s: f64,
        log_rate_hz: Option<f64>,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, delta_dyn::Error> {
        let file = AtomicFile::create(path)?;
        let out = BufWriter::new(file.handle().map_err(mcap_err)?);
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(out)
            .map_err(mcap_err)?;
        let mut schemas = BTreeMap::new();
        let mut channels = BTreeMap::new();
        for (topic, name) in TOPICS {
            let id = match schemas.get(name) {
                Some(&id) => id,
                None => {
                    let data = serde_json::to_vec(&schema(name)).map_err(mcap_err)?;
                    let id = writer
                        .add_schema(name, "jsonschema", &data)
                        .map_err(mcap_err)?;
                    schemas.insert(name, id);
                    id
                }
            };
            channels.insert(
                topic,
                writer
                    .add_channel(id, topic, "json", &BTreeMap::new())
                    .map_err(mcap_err)?,
            );
        }
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "run".into(),
                metadata,
            })
            .map_err(mcap_err)?;
        let steps_per = |hz: f64| ((1.0 / (hz * dt_s)).round() as usize).max(1);
        let every = log_rate_hz.map_or(1, steps_per);
        Ok(Self {
            writer: Some(writer),
            file,
            channels,
            seq: 0,
            robot,
            every,
            scene_every: every.max(steps_per(50.0)),
            path_every: steps_per(5.0).max(every),
            seen: 0,
            last_payload: None,
            last_controller: None,
            path_ref: Vec::new(),
            path_act: Vec::new(),
            last_t: 0.0,
            counts: BTreeMap::new(),
        })
    }

    fn write(&mut self, topic: &'static str, t: f64, msg: &Value) -> Result<(), delta_dyn::Error> {
        let data = serde_json::to_vec(msg).map_err(mcap_err)?;
        let ns = (t * 1e9).round().max(0.0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.seq,
            log_time: ns,
            publish_time: ns,
        };
        self.seq = self.seq.wrapping_add(1);
        self.writer
            .as_mut()
            .ok_or_else(|| delta_dyn::Error::Sink("the MCAP log is already finished".into()))?
            .write_to_known_channel(&header, &data)
            .map_err(mcap_err)?;
        *self.counts.entry(topic).or_insert(0) += 1;
        Ok(())
    }

    fn scene(&self, s: &Sample) -> Value {
        let r = &self.robot;
        let p = r.params();
        let color = |r: f64, g: f64, b: f64| json!({"r": r, "g": g, "b": b, "a": 1.0});
        let mut arms = Vec::new();
        let mut forearms = Vec::new();
        let mut base = Vec::new();
        for i in 0..3 {
            let u = r.arm_direction(i);
            let shoulder = u * p.base_radius_m;
            let elbow = r.elbow(i, s.q[i]);
            let joint = s.x + u * p.platform_radius_m;
            base.push(point(&shoulder));
            arms.extend([point(&shoulder), point(&elbow)]);
            forearms.extend([point(&elbow), point(&joint)]);
        }
        base.push(base[0].clone());
        let line = |kind: u8, points: Vec<Value>, thickness: f64, c: Value| {
            json!({
                "type": kind, "pose": identity_pose(), "thickness": thickness, "scale_invariant": false,
                "points": points, "color": c, "colors": [], "indices": []
            })
        };
        let platform = json!({
            "pose": {"position": point(&s.x), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "size": {"x": 2.0 * p.platform_radius_m, "y": 2.0 * p.platform_radius_m, "z": 0.01},
            "color": color(0.9, 0.6, 0.1)
        });
        let target = json!({
            "pose": {"position": point(&s.x_ref), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "size": {"x": 0.01, "y": 0.01, "z": 0.01}, "color": color(0.1, 0.8, 0.2)
        });
        json!({"deletions": [], "entities": [{
            "timestamp": stamp(s.t), "frame_id": "world", "id": "delta", "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": false, "metadata": [], "arrows": [], "cylinders": [], "triangles": [], "texts": [], "models": [],
            "cubes": [platform], "spheres": [target],
            "lines": [line(0, base, 0.01, color(0.5, 0.5, 0.5)), line(2, arms, 0.02, color(0.2, 0.4, 0.9)), line(2, forearms, 0.008, color(0.7, 0.7, 0.75))]
        }]})
    }

    /// Completes the file and renames it over the requested path (the
    /// same as [`Sink::finish`], for an owned log).
    pub fn finish(mut self) -> Result<(), delta_dyn::Error> {
        Sink::finish(&mut self)
    }

    /// Removes the partial file (the requested path is left untouched).
    pub fn abandon(self) {
        drop(self.writer);
        self.file.discard();
    }
}

impl Sink for McapSink {
    /// Writes the summary section, flushes (so that an error of the last
    /// write is reported, not lost in a drop) and renames the file over the
    /// requested path. A second call does nothing.
    fn finish(&mut self) -> Result<(), delta_dyn::Error> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        w.finish().map_err(mcap_err)?;
        w.into_inner().flush().map_err(mcap_err)?;
        self.file.commit()
    }

    fn record(&mut self, s: &Sample) -> Result<(), delta_dyn::Error> {
        let k = self.seen;
        self.seen += 1;
        if self.last_payload != Some(s.payload_kg) {
            if self.last_payload.is_some() {
                let msg = json!({"timestamp": stamp(s.t), "kind": "payload", "description": format!("payload {} kg", s.payload_kg)});
                self.write("/events", s.t, &msg)?;
            }
            self.last_payload = Some(s.payload_kg);
        }
        if self.last_controller != Some(s.controller) {
            if self.last_controller.is_some() {
                let msg = json!({"timestamp": stamp(s.t), "kind": "controller-switch", "description": format!("controller {} takes over", s.controller)});
                self.write("/events", s.t, &msg)?;
            }
            self.last_controller = Some(s.controller);
        }
        if k % self.every == 0 {
            let ts = stamp(s.t);
            self.write("/joint_state", s.t, &json!({"timestamp": ts, "q": v3(&s.q), "q_ref": v3(&s.q_ref), "qd": v3(&s.qd), "qd_ref": v3(&s.qd_ref), "error": v3(&(s.q_ref - s.q))}))?;
            self.write("/torque", s.t, &json!({"timestamp": ts, "tau": v3(&s.tau), "tau_pd": v3(&s.tau_pd), "tau_nn": v3(&s.tau_nn)}))?;
            self.write("/tcp", s.t, &json!({"timestamp": ts, "x": v3(&s.x), "x_ref": v3(&s.x_ref), "error": v3(&(s.x_ref - s.x)), "payload_kg": s.payload_kg}))?;
            if let Some(l) = &s.learning {
                let joints: Vec<Value> = l.iter().map(|j| json!({"q": j.q, "c_e": j.c_e, "c_de": j.c_de, "alpha_ratio": j.alpha_ratio, "f": j.f, "guards": j.guards})).collect();
                self.write(
                    "/learning",
                    s.t,
                    &json!({"timestamp": ts, "joints": joints}),
                )?;
            }
        }
        if k % self.scene_every == 0 {
            let scene = self.scene(s);
            self.write("/robot", s.t, &scene)?;
            // The platform as a frame, so a 3D panel can follow it.
            let tf = json!({"timestamp": stamp(s.t), "parent_frame_id": "world", "child_frame_id": "platform",
                "translation": point(&s.x), "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
            self.write("/tf", s.t, &tf)?;
        }
        if k % self.every.max(20) == 0 {
            let pose = |x: &Vector3<f64>| json!({"position": point(x), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
            self.path_ref.push(pose(&s.x_ref));
            self.path_act.push(pose(&s.x));
            // The paths show the last PATH_POSES poses: bounded messages
            // however long the run.
            for path in [&mut self.path_ref, &mut self.path_act] {
                if path.len() > PATH_POSES {
                    path.drain(..path.len() - PATH_POSES);
                }
            }
        }
        if k % self.path_every == 0 {
            let ts = stamp(s.t);
            let r = json!({"timestamp": ts, "frame_id": "world", "poses": self.path_ref});
            let a = json!({"timestamp": ts, "frame_id": "world", "poses": self.path_act});
            self.write("/path/reference", s.t, &r)?;
            self.write("/path/actual", s.t, &a)?;
        }
        self.last_t = s.t;
        Ok(())
    }
}
