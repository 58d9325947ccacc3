//! Running a valid run: its controllers (the one before a switch
//! included) through the closed loop of [`Stepper`], to the end or a
//! cancellation, summed up in a [`Report`].

use crate::control::controller::Controller;
use crate::control::feedback::{NoTorque, Pd};
use crate::error::Error;
use crate::sim::cancel::Cancel;
use crate::sim::report::Report;
use crate::sim::sink::Sink;
use crate::sim::stepper::Stepper;
use crate::sim::valid::ValidRun;

impl ValidRun {
    /// Runs the description's controller (after PD alone until the switch,
    /// if there is one), streaming every control step to `sink`; stops with
    /// [`Error::Interrupted`] once `cancel` is cancelled.
    pub fn run(&self, sink: &mut dyn Sink, cancel: &Cancel) -> Result<Report, Error> {
        let (mut first, mut second) = self.controllers()?;
        self.run_with(
            first.as_mut(),
            second.as_mut().map(|c| c.as_mut() as &mut dyn Controller),
            sink,
            cancel,
        )
    }

    /// The description's controllers, as [`run`](Self::run) uses them:
    /// the controller alone, or, with a switch, the one that runs before
    /// it ([`before_switch`](Self::before_switch)) and the controller
    /// second.
    #[allow(clippy::type_complexity)]
    pub fn controllers(&self) -> Result<(Box<dyn Controller>, Option<Box<dyn Controller>>), Error> {
        let ctl = self.spec().controller.build(&self.spec().robot)?;
        Ok(match self.before_switch()? {
            Some(first) => (first, Some(ctl)),
            None => (ctl, None),
        })
    }

    /// What runs before the description's switch, if it has one: PD with
    /// the controller's gains (the default gains for a controller without
    /// a PD part, or the caller's own), or, beside a [`Drive`], no torque
    /// of its own (the drive alone; the run's controller joins it at the
    /// switch, a retrofit).
    ///
    /// [`Drive`]: crate::sim::Drive
    pub fn before_switch(&self) -> Result<Option<Box<dyn Controller>>, Error> {
        Ok(match self.spec().switch_at_s {
            None => None,
            Some(_) if self.spec().drive.is_some() => Some(Box::new(NoTorque)),
            Some(_) => Some(Box::new(Pd::new(
                self.spec().controller.pd_gains().unwrap_or_default(),
            )?)),
        })
    }

    /// Runs `first` (and `second` from the switch on, when the description
    /// has one) in place of the description's controller: for controllers
    /// of your own on the [`Controller`] trait.
    pub fn run_with(
        &self,
        first: &mut dyn Controller,
        mut second: Option<&mut dyn Controller>,
        sink: &mut dyn Sink,
        cancel: &Cancel,
    ) -> Result<Report, Error> {
        let mut step = Stepper::new(std::borrow::Cow::Borrowed(self))?;
        let reads_learning = sink.reads_learning();
        let switch_at = if second.is_some() {
            self.spec().switch_at_s
        } else {
            None
        };
        while !step.done() {
            if cancel.is_cancelled() {
                return Err(Error::Interrupted { time: step.t() });
            }
            let switched = switch_at.is_some_and(|ts| step.t() >= ts);
            let ctl: &mut dyn Controller = match (switched, second.as_deref_mut()) {
                (true, Some(c)) => c,
                _ => &mut *first,
            };
            let out = ctl.control(&step.input())?;
            let learning = if reads_learning {
                ctl.learning()
            } else {
                ctl.learns()
                    .then(|| [crate::control::controller::JointLearning::default(); 3])
            };
            step.apply(&out, usize::from(switched), learning, sink)?;
        }
        let last: &dyn Controller = match (switch_at, second.as_deref()) {
            (Some(_), Some(c)) => c,
            _ => first,
        };
        let controller = match (switch_at, second.as_deref()) {
            // Beside a drive, the first is no torque (the drive alone).
            (Some(_), Some(c)) if self.spec().drive.is_some() => c.name().to_string(),
            (Some(_), Some(c)) => format!("{}+{}", first.name(), c.name()),
            _ => first.name().to_string(),
        };
        Ok(step.report(controller, last.learning()))
    }
}
