//! The log's topics and the JSON schemas of its JSON channels.

use serde_json::{Value, json};

/// Topics and the schema each uses: the numeric ones `ros2msg` / `cdr`
/// ([`crate::cdr::SCHEMAS`]), the others `jsonschema` / `json`.
pub const TOPICS: [(&str, &str); 11] = [
    ("/joint_state", "slit2fnn/msg/JointState"),
    ("/torque", "slit2fnn/msg/Torque"),
    ("/tcp", "slit2fnn/msg/ToolCentrePoint"),
    ("/learning", "slit2fnn/msg/Learning"),
    ("/events", "slit2fnn.Event"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/tf", "foxglove.FrameTransform"),
    ("/path/reference", "foxglove.PosesInFrame"),
    ("/path/actual", "foxglove.PosesInFrame"),
    ("/measured", "slit2fnn/msg/Measured"),
    ("/actuator", "slit2fnn/msg/Actuator"),
];

/// The topics only a run with sensors or an actuator between the plant
/// and the controllers has ([`LogOptions::drive`](crate::LogOptions::drive)).
pub const DRIVE_TOPICS: [&str; 2] = ["/measured", "/actuator"];

pub(crate) fn time_schema() -> Value {
    json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}})
}

pub(crate) fn point_schema() -> Value {
    json!({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}})
}

pub(crate) fn pose_schema() -> Value {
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
                    "cylinders": {"type": "array", "items": {"type": "object", "properties": {"pose": pose_schema(), "size": point_schema(), "bottom_scale": {"type": "number"}, "top_scale": {"type": "number"}, "color": color}}}, "lines": {"type": "array", "items": {"type": "object", "properties": {
                        "type": {"type": "integer"}, "pose": pose_schema(), "thickness": {"type": "number"}, "scale_invariant": {"type": "boolean"},
                        "points": {"type": "array", "items": point_schema()}, "color": color, "colors": {"type": "array"}, "indices": {"type": "array"}}}},
                    "triangles": {"type": "array"}, "texts": {"type": "array"}, "models": {"type": "array"}}}}
            }),
        ),
    }
}
