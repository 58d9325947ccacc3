//! The numeric channels (`/joint_state`, `/torque`, `/tcp`, `/learning`,
//! one message each per control step) in a compact binary encoding: ROS 2
//! message definitions (schema encoding `ros2msg`) and CDR (message
//! encoding `cdr`), which Foxglove decodes natively and Python reads with
//! `mcap-ros2-support`.
//!
//! Every message is the 4-byte CDR little-endian header, a
//! `builtin_interfaces/Time timestamp` (`int32 sec`, `uint32 nanosec`), then
//! fixed-size arrays of `float64` (and the guard counters as `uint64`): no
//! padding is needed (every field after the time is 8 bytes at an 8-byte
//! offset) and no length prefixes (the arrays are fixed). JSON spends about
//! 20 characters per number and a float formatting; this spends 8 bytes and
//! a copy, exact to the bit.

use delta_dyn::Vector3;
use delta_dyn::control::JointLearning;
use delta_dyn::sim::Sample;
use serde_json::{Value, json};

/// The definition of `builtin_interfaces/Time`, appended to every schema.
pub(crate) const TIME: &str =
    "================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
";

/// Schema name, topic and ROS 2 definition of each numeric channel.
pub const SCHEMAS: [(&str, &str, &str); 6] = [
    (
        "/joint_state",
        "slit2fnn/msg/JointState",
        "# Joint angles (rad) and rates (rad/s) with their references; error = q_ref - q.
builtin_interfaces/Time timestamp
float64[3] q
float64[3] q_ref
float64[3] qd
float64[3] qd_ref
float64[3] error
",
    ),
    (
        "/torque",
        "slit2fnn/msg/Torque",
        "# tau: the torque on the plant at the step's start, N m (the actuator's output plus any
# disturbance). tau_pd and tau_nn: the controller's feedback part (beside a drive, the
# drive's command) and learned part as computed this step, N m; tau = tau_pd - tau_nn
# only on the ideal actuator without delay, limits or disturbances (see /actuator).
builtin_interfaces/Time timestamp
float64[3] tau
float64[3] tau_pd
float64[3] tau_nn
",
    ),
    (
        "/tcp",
        "slit2fnn/msg/ToolCentrePoint",
        "# The tool-centre point and its reference (m), error = x_ref - x, the payload (kg).
builtin_interfaces/Time timestamp
float64[3] x
float64[3] x_ref
float64[3] error
float64 payload_kg
",
    ),
    (
        "/learning",
        "slit2fnn/msg/Learning",
        "# Each joint's network: q, the ranges [min, max] of its base points (rad, rad/s),
# blurring ratios and consequents (N m), and how often each guard acted.
builtin_interfaces/Time timestamp
slit2fnn/JointLearning[3] joints
================================================================================
MSG: slit2fnn/JointLearning
float64 q
float64[2] c_e
float64[2] c_de
float64[2] alpha_ratio
float64[2] f
slit2fnn/GuardCounts guards
================================================================================
MSG: slit2fnn/GuardCounts
uint64 q_regularized
uint64 q_clamped
uint64 alpha_projected
uint64 c_bounded
uint64 fou_repaired
uint64 breakpoint
uint64 f_bounded
uint64 saturation_frozen
",
    ),
    (
        "/measured",
        "slit2fnn/msg/Measured",
        "# What the controllers saw this step: the joint angles (rad) and rates (rad/s) after
# the sensor noise, the encoder (its counts, the rate from them, its filter) and the
# measurement latency; error = q_ref - q on /joint_state is the true one.
builtin_interfaces/Time timestamp
float64[3] q
float64[3] qd
",
    ),
    (
        "/actuator",
        "slit2fnn/msg/Actuator",
        "# The actuator's output over this control step's drive ticks, N m (its torque limit and
# slew applied, disturbances not added): the smallest, the largest and the mean; the
# disturbance torque at the step's start, N m; and per joint whether the actuator limited
# the torque in some tick of the step.
builtin_interfaces/Time timestamp
float64[3] tau_min
float64[3] tau_max
float64[3] tau_mean
float64[3] disturbance
bool[3] saturated
",
    ),
];

/// The full `ros2msg` schema text of `topic`'s channel, if it is numeric.
pub fn schema_text(topic: &str) -> Option<String> {
    SCHEMAS
        .iter()
        .find(|s| s.0 == topic)
        .map(|s| format!("{}{TIME}", s.2))
}

/// Offset of the first field after the header and the time.
const BODY: usize = 12;

/// Bytes of each numeric message: the header and time, then its fields.
pub const JOINT_STATE_BYTES: usize = BODY + 15 * 8;
/// See [`JOINT_STATE_BYTES`].
pub const TORQUE_BYTES: usize = BODY + 9 * 8;
/// See [`JOINT_STATE_BYTES`].
pub const TCP_BYTES: usize = BODY + 10 * 8;
/// See [`JOINT_STATE_BYTES`]: per joint 9 `float64` and 8 `uint64`.
pub const LEARNING_BYTES: usize = BODY + 3 * 17 * 8;
/// See [`JOINT_STATE_BYTES`].
pub const MEASURED_BYTES: usize = BODY + 6 * 8;
/// See [`JOINT_STATE_BYTES`]: 12 `float64` and 3 `bool`.
pub const ACTUATOR_BYTES: usize = BODY + 12 * 8 + 3;

/// A CDR message of `N` bytes, written field by field at known offsets
/// (the messages have a fixed size): the compiler stores each field
/// straight into place, where growing a `Vec` checks its capacity at
/// every field.
struct Cdr<const N: usize> {
    bytes: [u8; N],
    at: usize,
}

impl<const N: usize> Cdr<N> {
    #[inline(always)]
    fn start(t: f64) -> Self {
        let mut w = Self {
            bytes: [0; N],
            at: 0,
        };
        w.put(&[0, 1, 0, 0]); // CDR, little-endian
        // builtin_interfaces/Time: the log's stamp, its seconds as int32.
        let st = crate::messages::stamp(t);
        w.put(&(st.sec.min(i32::MAX as u64) as i32).to_le_bytes());
        w.put(&(st.nsec as u32).to_le_bytes());
        w
    }

    #[inline(always)]
    fn put(&mut self, b: &[u8]) -> &mut Self {
        self.bytes[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
        self
    }

    #[inline(always)]
    fn f64(&mut self, v: f64) -> &mut Self {
        self.put(&v.to_le_bytes())
    }

    #[inline(always)]
    fn v3(&mut self, v: &Vector3<f64>) -> &mut Self {
        self.f64(v.x).f64(v.y).f64(v.z)
    }

    #[inline(always)]
    fn pair(&mut self, v: [f64; 2]) -> &mut Self {
        self.f64(v[0]).f64(v[1])
    }

    #[inline(always)]
    fn u64(&mut self, v: u64) -> &mut Self {
        self.put(&v.to_le_bytes())
    }

    /// The message, every byte written.
    #[inline(always)]
    fn done(&self) -> [u8; N] {
        debug_assert_eq!(self.at, N, "a message's fields fill it");
        self.bytes
    }
}

/// `/joint_state` of `s`.
#[inline]
pub fn joint_state_bytes(s: &Sample) -> [u8; JOINT_STATE_BYTES] {
    Cdr::start(s.t)
        .v3(&s.q)
        .v3(&s.q_ref)
        .v3(&s.qd)
        .v3(&s.qd_ref)
        .v3(&(s.q_ref - s.q))
        .done()
}

/// `/torque` of `s`.
#[inline]
pub fn torque_bytes(s: &Sample) -> [u8; TORQUE_BYTES] {
    Cdr::start(s.t)
        .v3(&s.tau)
        .v3(&s.tau_pd)
        .v3(&s.tau_nn)
        .done()
}

/// `/measured` of `s`.
#[inline]
pub fn measured_bytes(s: &Sample) -> [u8; MEASURED_BYTES] {
    Cdr::start(s.t)
        .v3(&s.actuator.q_measured)
        .v3(&s.actuator.qd_measured)
        .done()
}

/// `/actuator` of `s`.
#[inline]
pub fn actuator_bytes(s: &Sample) -> [u8; ACTUATOR_BYTES] {
    let a = &s.actuator;
    Cdr::start(s.t)
        .v3(&a.tau_min)
        .v3(&a.tau_max)
        .v3(&a.tau_mean)
        .v3(&a.disturbance)
        .put(&a.saturated.map(u8::from))
        .done()
}

/// `/tcp` of `s`.
#[inline]
pub fn tcp_bytes(s: &Sample) -> [u8; TCP_BYTES] {
    Cdr::start(s.t)
        .v3(&s.x)
        .v3(&s.x_ref)
        .v3(&(s.x_ref - s.x))
        .f64(s.payload_kg)
        .done()
}

/// `/learning` at `t` of the three joints.
#[inline]
pub fn learning_bytes(t: f64, joints: &[JointLearning; 3]) -> [u8; LEARNING_BYTES] {
    let mut w = Cdr::start(t);
    for j in joints {
        let g = &j.guards;
        w.f64(j.q)
            .pair(j.c_e)
            .pair(j.c_de)
            .pair(j.alpha_ratio)
            .pair(j.f)
            .u64(g.q_regularized)
            .u64(g.q_clamped)
            .u64(g.alpha_projected)
            .u64(g.c_bounded)
            .u64(g.fou_repaired)
            .u64(g.breakpoint)
            .u64(g.f_bounded)
            .u64(g.saturation_frozen);
    }
    w.done()
}

/// Reads the messages back.
struct Reader<'a> {
    data: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn bytes<const N: usize>(&mut self) -> Option<[u8; N]> {
        let b = self.data.get(self.at..self.at + N)?.try_into().ok()?;
        self.at += N;
        Some(b)
    }
    fn f64(&mut self) -> Option<f64> {
        self.bytes().map(f64::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.bytes().map(u64::from_le_bytes)
    }
    fn f64s(&mut self, n: usize) -> Option<Vec<f64>> {
        (0..n).map(|_| self.f64()).collect()
    }
}

/// The three numbers at `field` (0-based, in units of 3 × f64) of a numeric
/// message: `q` is field 0 and `q_ref` field 1 of `/joint_state`, `x` and
/// `x_ref` the same of `/tcp`.
pub fn vec3(data: &[u8], field: usize) -> Option<[f64; 3]> {
    let mut r = Reader {
        data,
        at: BODY + 24 * field,
    };
    Some([r.f64()?, r.f64()?, r.f64()?])
}

/// A numeric message decoded to the JSON the channel had before it was
/// binary (time as `{sec, nsec}`), for tests and tools; None for another
/// topic or a message too short.
pub fn to_json(topic: &str, data: &[u8]) -> Option<Value> {
    if data.get(..4)? != [0, 1, 0, 0] {
        return None;
    }
    let mut r = Reader { data, at: 4 };
    let sec = i32::from_le_bytes(r.bytes()?);
    let nsec = u32::from_le_bytes(r.bytes()?);
    let ts = json!({"sec": sec, "nsec": nsec});
    let names: &[&str] = match topic {
        "/joint_state" => &["q", "q_ref", "qd", "qd_ref", "error"],
        "/torque" => &["tau", "tau_pd", "tau_nn"],
        "/tcp" => &["x", "x_ref", "error"],
        "/learning" => {
            let mut joints = Vec::new();
            for _ in 0..3 {
                let q = r.f64()?;
                let mut j = json!({"q": q});
                for k in ["c_e", "c_de", "alpha_ratio", "f"] {
                    j[k] = json!(r.f64s(2)?);
                }
                let mut g = serde_json::Map::new();
                for k in [
                    "q_regularized",
                    "q_clamped",
                    "alpha_projected",
                    "c_bounded",
                    "fou_repaired",
                    "breakpoint",
                    "f_bounded",
                    "saturation_frozen",
                ] {
                    g.insert(k.into(), json!(r.u64()?));
                }
                j["guards"] = Value::Object(g);
                joints.push(j);
            }
            return Some(json!({"timestamp": ts, "joints": joints}));
        }
        _ => return None,
    };
    let mut m = json!({"timestamp": ts});
    for n in names {
        m[*n] = json!(r.f64s(3)?);
    }
    if topic == "/tcp" {
        m["payload_kg"] = json!(r.f64()?);
    }
    Some(m)
}
