//! The board's side, independent of the board: the three joint
//! controllers its control interrupt steps ([`Controllers`], the same code
//! the host runs to check the board bit for bit), and the run's order of
//! messages ([`Session`]).

use crate::error::LinkError;
use crate::message::{
    Fault, Hello, JOINTS, JointState, KIND_END, KIND_HELLO, KIND_MEASURE, MFS, Measure, Torque,
};
use crate::wire::Frame;
use it2fnn::{Feedback, Slit2fnn};

/// One joint's controller on the board.
pub type Joint = Slit2fnn<f32, MFS, MFS>;

/// The three joint controllers, in `f32` (the Cortex-M4F's FPU): what the
/// control interrupt runs each period.
#[derive(Debug, Clone)]
pub struct Controllers {
    joints: [Joint; JOINTS],
    dt: f32,
}

impl Controllers {
    /// The controllers [`Hello`] describes.
    pub fn new(hello: &Hello) -> Result<Self, it2fnn::Error> {
        it2fnn::check_dt(hello.dt)?;
        let c = if hello.type1 {
            Joint::new_type1(hello.config)?
        } else {
            Joint::new(hello.config)?
        };
        Ok(Self {
            joints: [c.clone(), c.clone(), c],
            dt: hello.dt,
        })
    }

    /// One period: each joint's SLIT2FNN with its own PD (Eq. 30), or,
    /// beside a drive, learning from the drive's command and giving only
    /// the network's torque; learning frozen on a joint whose actuator
    /// saturated.
    #[inline(never)]
    pub fn step(&mut self, m: &Measure) -> Result<Torque, it2fnn::Error> {
        let mut out = Torque::default();
        for (j, c) in self.joints.iter_mut().enumerate() {
            let (e, de, saturated) = (m.e[j], m.de[j], m.saturated[j]);
            match m.tau_fb {
                Some(fb) => {
                    let nn = c.step_feedback(
                        Feedback {
                            e,
                            de,
                            tau_fb: fb[j],
                            saturated,
                        },
                        self.dt,
                    )?;
                    out.tau[j] = -nn;
                    out.tau_nn[j] = nn;
                }
                None => {
                    let o = c.step_with_saturation(e, de, self.dt, saturated)?;
                    out.tau[j] = o.tau;
                    out.tau_pd[j] = o.tau_pd;
                    out.tau_nn[j] = o.tau_nn;
                }
            }
        }
        Ok(out)
    }

    /// The joint controllers.
    pub fn joints(&self) -> &[Joint; JOINTS] {
        &self.joints
    }

    /// Joint `j`'s learned state, as sent at the end.
    pub fn joint_state(&self, j: usize) -> JointState {
        let c = &self.joints[j % JOINTS];
        JointState {
            joint: (j % JOINTS) as u8,
            params: *c.params(),
            stats: *c.stats(),
        }
    }
}

/// What a board does with a frame it received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Build the controllers and answer [`Ready`](crate::message::Ready).
    Start(Hello),
    /// Run the control interrupt on this measurement, answer its
    /// [`Torque`] with the same sequence number.
    Step(Measure),
    /// The run is over: send each joint's [`JointState`] and the
    /// [`Stats`](crate::message::Stats), numbered on from the end's
    /// number, and stop.
    Finish,
    /// Send this fault and stop.
    Stop(Fault),
}

/// The order of a run's messages on the board: [`Hello`] numbered 0, one
/// [`Measure`] a period numbered from 1, then the end. Anything else, a
/// frame out of sequence or one that failed a checksum, stops the run
/// with a [`Fault`]: a frame lost or corrupted is never used.
#[derive(Debug, Clone, Copy, Default)]
pub struct Session {
    next: u32,
    started: bool,
}

impl Session {
    /// A session waiting for [`Hello`].
    pub fn new() -> Self {
        Self::default()
    }

    /// The sequence number expected next.
    pub fn expected(&self) -> u32 {
        self.next
    }

    /// What to do with what the decoder gave.
    pub fn on_frame(&mut self, frame: Result<Frame<'_>, LinkError>) -> Action {
        match self.accept(frame) {
            Ok(a) => a,
            Err(error) => Action::Stop(Fault {
                expected_seq: self.next,
                error,
            }),
        }
    }

    fn accept(&mut self, frame: Result<Frame<'_>, LinkError>) -> Result<Action, LinkError> {
        let f = frame?;
        if f.seq != self.next {
            return Err(LinkError::Sequence {
                expected: self.next,
                got: f.seq,
            });
        }
        let action = match (self.started, f.kind) {
            (false, KIND_HELLO) => {
                let h = Hello::decode(f.payload)?;
                self.started = true;
                Action::Start(h)
            }
            (true, KIND_MEASURE) => Action::Step(Measure::decode(f.payload)?),
            (true, KIND_END) if f.payload.is_empty() => Action::Finish,
            (true, KIND_END) => {
                return Err(LinkError::Payload {
                    kind: KIND_END,
                    len: f.payload.len() as u32,
                });
            }
            (_, kind) => return Err(LinkError::Unexpected { kind }),
        };
        self.next += 1;
        Ok(action)
    }
}
