//! Turning samples into the log's messages, on the run's thread.

use crate::cdr;
use crate::errors::mcap_err;
use crate::json_template::JsonTemplate;
use crate::messages::{self, Event, Stamp, stamp};
use crate::scene::{Templates, moving_points, scene_numbers};
use delta_dyn::model::Delta;
use delta_dyn::sim::Sample;
use std::collections::VecDeque;

/// Poses kept in the path messages.
pub(crate) const PATH_POSES: usize = 500;

/// Room for one pose's JSON in a path (106–141 bytes in sim 3's log).
pub(crate) const POSE_JSON_BYTES: usize = 160;

/// Turns samples into the log's messages, on the run's thread, so that
/// the writer thread only writes: the two threads then share the work
/// (`docs/PERFORMANCE.md` gives each one's share).
///
/// The numeric channels are written in CDR ([`crate::cdr`]) and copied
/// into the batch; the others are serialized straight from typed structs
/// ([`crate::messages`]) into the batch: no JSON value trees. The scene, frame and pose
/// messages are written from templates ([`Templates`]), formatting only
/// the numbers that change. The tool paths keep each pose's JSON once and
/// join the last 500 for each path message.
pub(crate) struct Encoder {
    pub(crate) robot: Delta,
    pub(crate) templates: Templates,
    pub(crate) every: usize,
    /// Whether `/measured` and `/actuator` are written.
    pub(crate) drive: bool,
    pub(crate) scene_every: usize,
    pub(crate) path_every: usize,
    pub(crate) seen: usize,
    pub(crate) last_payload: Option<f64>,
    pub(crate) last_controller: Option<usize>,
    pub(crate) path_ref: VecDeque<Vec<u8>>,
    pub(crate) path_act: VecDeque<Vec<u8>>,
}

/// The messages of a batch of samples, serialized: their bytes end to
/// end, and each one's topic, log time (s) and end in `bytes`.
#[derive(Default)]
pub(crate) struct Encoded {
    pub(crate) bytes: Vec<u8>,
    pub(crate) messages: Vec<(Topic, f64, usize)>,
    pub(crate) samples: usize,
}

impl Encoded {
    pub(crate) fn push(&mut self, topic: Topic, t: f64, data: &[u8]) {
        self.bytes.extend_from_slice(data);
        self.messages.push((topic, t, self.bytes.len()));
    }

    /// [`push`](Self::push) of the message `write` appends to the bytes,
    /// written in place; on an error the bytes are as they were.
    pub(crate) fn push_written<E>(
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

    pub(crate) fn clear(&mut self) {
        self.bytes.clear();
        self.messages.clear();
        self.samples = 0;
    }
}

/// Index of each topic in [`TOPICS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Topic {
    JointState = 0,
    Torque,
    Tcp,
    Learning,
    Events,
    Robot,
    Tf,
    PathReference,
    PathActual,
    Measured,
    Actuator,
}

impl Encoder {
    /// Serializes `msg` into `out` on `topic` at `t`.
    pub(crate) fn send(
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
    pub(crate) fn send_template<const N: usize>(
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
    pub(crate) fn send_path(
        &self,
        out: &mut Encoded,
        topic: Topic,
        t: f64,
    ) -> Result<(), delta_dyn::Error> {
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
    pub(crate) fn record(&mut self, s: &Sample, out: &mut Encoded) -> Result<(), delta_dyn::Error> {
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
            if self.drive {
                out.push(Topic::Measured, s.t, &cdr::measured_bytes(s));
                out.push(Topic::Actuator, s.t, &cdr::actuator_bytes(s));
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
