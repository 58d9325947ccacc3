//! The crate's error type.

/// Everything that can go wrong with the robot, its trajectories and
/// scenarios. Each variant names the input and the allowed range.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The simulated robot left its valid configurations during a run
    /// (the closed loop went unstable): when, how large the torques had
    /// grown, and what failed.
    #[error("the simulation failed at t = {} s with torques up to {} N·m: {cause}; the closed loop is unstable here (a smaller payload, less sensor noise, lower gains or a shorter dt keep it stable)", Short(*time), Short(*torque_nm))]
    PlantFailed {
        /// When, s.
        time: f64,
        /// The largest |τ| applied at that step, N·m.
        torque_nm: f64,
        /// The kinematic or dynamic error of the plant.
        cause: Box<Error>,
    },
    /// A robot or scenario parameter is outside its allowed range.
    #[error("invalid parameter: `{field}` = {} is outside {allowed}", Short(*value))]
    InvalidParam {
        /// The parameter's name (its TOML key).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// No arm configuration reaches this tool-centre point.
    #[error("unreachable point ({}, {}, {}) m: arm {arm} cannot reach it", Short(point[0]), Short(point[1]), Short(point[2]))]
    Unreachable {
        /// The point, m.
        point: [f64; 3],
        /// The arm (1-based) that cannot reach it.
        arm: usize,
    },
    /// A joint angle lies outside the configured limits.
    #[error("joint {joint} at {} rad is outside its limits [{}, {}] rad", Short(*position), Short(*min), Short(*max))]
    OutOfLimit {
        /// The joint (1-based).
        joint: usize,
        /// Its angle, rad.
        position: f64,
        /// Lower limit, rad.
        min: f64,
        /// Upper limit, rad.
        max: f64,
    },
    /// The configuration is at or near a singularity.
    #[error("near-singular configuration: condition number {condition:.3e} exceeds {limit:.3e}")]
    Singular {
        /// The Frobenius condition number of the Jacobian (∞ if singular).
        condition: f64,
        /// The configured bound (`max_condition`).
        limit: f64,
    },
    /// The three forearm spheres do not meet: these joint angles have no
    /// platform position.
    #[error("forward kinematics has no solution at q = ({}, {}, {}) rad", Short(q[0]), Short(q[1]), Short(q[2]))]
    NoAssembly {
        /// The joint angles, rad.
        q: [f64; 3],
    },
    /// A trajectory leaves the reachable, well-conditioned workspace.
    #[error("trajectory leaves the workspace at t = {} s, at ({}, {}, {}) m: {reason}", Short(*time), Short(point[0]), Short(point[1]), Short(point[2]))]
    LeavesWorkspace {
        /// When, s.
        time: f64,
        /// Where, m.
        point: [f64; 3],
        /// Why (the kinematic error there).
        reason: Box<Error>,
    },
    /// The geometry does not reach the home (0, 0, −0.6769) m inside the
    /// joint limits and away from singularities.
    #[error("invalid geometry: the home (0, 0, -0.6769) m is not a valid configuration: {reason}")]
    HomeUnreachable {
        /// The kinematic error at the home.
        reason: Box<Error>,
    },
    /// A row of a waypoint CSV is invalid.
    #[error("waypoints {path}: line {line}: {message}")]
    Csv {
        /// The file.
        path: String,
        /// 1-based line number (0 when the file as a whole is at fault).
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A name (of a controller, trajectory, preset) is not known.
    #[error("unknown {what} `{name}`: allowed are {allowed}")]
    UnknownName {
        /// What was named.
        what: &'static str,
        /// The name given.
        name: String,
        /// The names allowed.
        allowed: &'static str,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A TOML or JSON text is not a valid description (robot, controller
    /// settings, run).
    #[error("{path}: {message}")]
    Parse {
        /// The file (or `<string>`).
        path: String,
        /// The parser's message, with the line.
        message: String,
    },
    /// A controller rejected its input.
    #[error("controller: {0}")]
    Controller(#[from] it2fnn::Error),
    /// One joint's controller refused a step (a bank of any number of
    /// joints, [`JointBank`](crate::control::JointBank)).
    #[error("joint {joint}: {source}")]
    InJoint {
        /// The joint (0-based, as the caller's arrays index it).
        joint: usize,
        /// What its controller said.
        source: it2fnn::Error,
    },
    /// A joint's command is not a number a simulator takes (non-finite, or
    /// beyond 1e10: MuJoCo's bound on a valid value).
    #[error("the command of joint {joint} is {} at t = {} s: the closed loop is unstable here (lower gains or a shorter control period keep it stable)", Short(*value), Short(*time))]
    BadCommand {
        /// The joint (0-based).
        joint: usize,
        /// The command.
        value: f64,
        /// When, s.
        time: f64,
    },
    /// An array given for every joint has the wrong length.
    #[error("`{input}` has {len} values, one per joint expected ({joints})")]
    PerJoint {
        /// The input's name.
        input: &'static str,
        /// Its length.
        len: usize,
        /// The number of joints.
        joints: usize,
    },
    /// The simulation produced a non-finite state (it diverged).
    #[error("simulation diverged at t = {} s: {what} is not finite", Short(*time))]
    Diverged {
        /// When, s.
        time: f64,
        /// Which quantity.
        what: &'static str,
    },
    /// A controller or trajectory supplied by the caller (Python code, a
    /// policy) failed, or a description names one without supplying it.
    #[error("{what}: {message}")]
    External {
        /// What failed (`controller`, `trajectory`).
        what: &'static str,
        /// Why.
        message: String,
    },
    /// The run was cancelled (Ctrl-C) before it ended.
    #[error("interrupted at t = {time:.3} s")]
    Interrupted {
        /// Simulation time of the first step not run, s.
        time: f64,
    },
    /// A sink failed to record a sample.
    #[error("{0}")]
    Sink(String),
    /// A section of a settings file (`[pid]` of the controller settings)
    /// holds a bad value.
    #[error("[{section}] {source}")]
    InSection {
        /// The section's name.
        section: &'static str,
        /// What is wrong in it.
        source: Box<Error>,
    },
    /// A sweep's axis is a range but the sweep has no number of Monte
    /// Carlo draws: a grid takes lists of values.
    #[error("sweep axis `{axis}` is a range ({} to {}), which needs a number of Monte Carlo draws (a grid takes a list of values)", Short(*lo), Short(*hi))]
    RangeWithoutDraws {
        /// The axis (its column, `delta_run::options::SweepAxis::column`).
        axis: &'static str,
        /// The range's ends.
        lo: f64,
        /// The range's ends.
        hi: f64,
    },
    /// A value of a sweep's axis makes its runs' descriptions invalid: the
    /// sweep is refused before any run.
    #[error("sweep axis `{axis}` = {}: {source}", Short(*value))]
    InAxis {
        /// The axis (its column, `delta_run::options::SweepAxis::column`: `payload_kg`,
        /// `noise_std_rad`, …).
        axis: &'static str,
        /// The value, as given.
        value: f64,
        /// What its runs would be refused for.
        source: Box<Error>,
    },
}

impl Error {
    /// This error of a sink writing the output at `path`, naming it as the
    /// user gave it: a [`Sink`](Error::Sink) message says what failed (a
    /// write, the summary, a figure), not which output, so the path goes
    /// in front; the others, which name their file already
    /// ([`Io`](Error::Io)) or have none to name, are unchanged.
    ///
    /// ```
    /// use delta_dyn::Error;
    /// let e = Error::Sink("writing the MCAP log: disk full".into());
    /// assert_eq!(
    ///     e.at_output(std::path::Path::new("runs/a.mcap")).to_string(),
    ///     "runs/a.mcap: writing the MCAP log: disk full"
    /// );
    /// ```
    pub fn at_output(self, path: &std::path::Path) -> Self {
        match self {
            Error::Sink(m) => Error::Sink(format!("{}: {m}", path.display())),
            other => other,
        }
    }
}

/// Checks a parameter: finite and `ok`.
pub(crate) fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), Error> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::InvalidParam {
            field,
            value,
            allowed,
        })
    }
}

/// A number as messages print it: as typed when short (`0.5`, `2000`,
/// `1e-300` prints `1e-300`), otherwise in short scientific notation
/// (`3.0000e-1`, `1.0000e308`), never hundreds of digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let plain = format!("{v}");
        if plain.len() <= 10 {
            return f.write_str(&plain);
        }
        let sci = format!("{v:e}");
        if sci.len() <= 10 {
            f.write_str(&sci)
        } else {
            write!(f, "{v:.4e}")
        }
    }
}

impl Error {
    /// Each `(input, len)` one value per joint of `joints`, or the first
    /// that is not as [`Error::PerJoint`].
    pub fn check_per_joint(joints: usize, inputs: &[(&'static str, usize)]) -> Result<(), Error> {
        match inputs.iter().find(|(_, len)| *len != joints) {
            Some(&(input, len)) => Err(Error::PerJoint { input, len, joints }),
            None => Ok(()),
        }
    }
}
