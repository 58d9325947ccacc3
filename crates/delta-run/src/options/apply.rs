//! The description and outputs an option's value is applied to, and what
//! several options share in applying (the actuator and drive sections,
//! gains, the checks that a moment asked for falls inside the run).

use crate::outputs::Outputs;
use crate::overrides::{Base, controller_for};
use delta_dyn::Error;
use delta_dyn::control::{ControllerConfig, ControllerKind, Gain};
use delta_dyn::sim::{Actuator, Drive, RunSpec};

/// What the options are applied to: the description being made (from its
/// base), the outputs, and what applying them learns on the way.
#[derive(Debug, Clone, Default)]
pub struct Applying {
    /// Where the description starts (the base options set it).
    pub base: Base,
    /// The description.
    pub spec: RunSpec,
    /// The run's outputs.
    pub outputs: Outputs,
    /// Every controller's settings, when given: the controller option
    /// takes its kind's settings from them.
    pub config: Option<ControllerConfig>,
    /// The gains given that the run's controller does not have.
    pub unused_gains: Vec<&'static str>,
}

impl Applying {
    /// The actuator section, made from the default (the ideal actuator)
    /// when the description has none.
    pub fn actuator(&mut self) -> &mut Actuator {
        self.spec.actuator.get_or_insert_with(Actuator::default)
    }

    /// The drive section, made from the default (a PD drive at the
    /// control rate) when the description has none.
    pub fn drive(&mut self) -> &mut Drive {
        self.spec.drive.get_or_insert_with(Drive::default)
    }

    /// The run's controller becomes `kind`, with its settings from the
    /// given settings, or the base's own for its kind, or the defaults
    /// ([`controller_for`]).
    pub fn controller(&mut self, kind: ControllerKind) {
        self.spec.controller = controller_for(kind, &self.spec.controller, self.config.as_ref());
    }

    /// Sets the gain `g` of the run's controller, or notes that it has
    /// none.
    pub fn gain(&mut self, g: Gain, value: f64) {
        if !self.spec.controller.set_gain(g, value) {
            self.unused_gains.push(g.name());
        }
    }

    /// Sets the gain `g` of the drive's controller: an error naming the
    /// gain and the drive where it has none.
    pub fn drive_gain(&mut self, g: Gain, value: f64) -> Result<(), Error> {
        let c = &mut self.drive().controller;
        if c.set_gain(g, value) {
            return Ok(());
        }
        Err(Error::UnknownName {
            what: "gain for the drive",
            name: format!("{} (drive {})", g.name(), c.kind()),
            allowed: Gain::OF_DRIVES,
        })
    }
}

/// That the moment `t` asked for falls inside the run of `spec`: the
/// field named `field` otherwise. (A description's own events past its end
/// are left alone: a replay of a log's first second keeps the log's later
/// payload step.)
pub(crate) fn inside(spec: &RunSpec, field: &'static str, t: f64) -> Result<(), Error> {
    if t < spec.duration_s {
        Ok(())
    } else {
        Err(Error::InvalidParam {
            field,
            value: t,
            allowed: "[0, duration_s) s: inside the run",
        })
    }
}
