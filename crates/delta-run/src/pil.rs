//! Processor-in-the-loop: a run whose joint controllers run on an emulated
//! Cortex-M4F (QEMU's `mps2-an386`, `examples/firmware-qemu`'s `pil`
//! program) in its 1 kHz interrupt, the robot here, one checksummed frame
//! each way a period over the board's UART (`pil-link`). The same run is
//! made on the host with the very controller code the board runs
//! ([`HostBoard`]); the two must agree bit for bit. `delta-cli pil` prints
//! it.
//!
//! QEMU runs with `-icount shift=0,sleep=off`: its clock counts
//! instructions, so the board's measurements (instructions per interrupt,
//! start latency) do not depend on this machine's load.

use delta_dyn::Error;
use delta_dyn::control::{
    ControlInput, ControlOutput, Controller, ControllerSpec, JointLearning, NetworkConfig,
};
use delta_dyn::sim::{Cancel, Report, RunSpec, Sample, Sink, ValidRun};
use it2fnn::{Config, GuardStats, Params, TrapezoidIt2};
use pil_link::LinkError;
use pil_link::device::Controllers;
use pil_link::message::{
    Fault, Hello, JOINTS, JointState, KIND_END, KIND_FAULT, KIND_HELLO, KIND_JOINT, KIND_MEASURE,
    KIND_READY, KIND_STATS, KIND_TORQUE, MFS, Measure, Ready, Stats, Torque, config_of,
    config_values,
};
use pil_link::wire::{Decoder, MAX_FRAME, encode};
use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Where `examples/firmware-qemu`'s build puts the `pil` program, from the
/// repository's root.
pub const DEFAULT_FIRMWARE: &str =
    "examples/firmware-qemu/target/thumbv7em-none-eabihf/release/pil";
/// The default of [`PilOptions::timeout`]: how long a frame may take to
/// answer, s (QEMU answers in well under a millisecond; the margin covers
/// its start and a loaded machine).
pub const DEFAULT_TIMEOUT_S: f64 = 20.0;

/// What a processor-in-the-loop run is refused with.
fn pil_error(message: impl Into<String>) -> Error {
    Error::External {
        what: "processor-in-the-loop",
        message: message.into(),
    }
}

/// A fault put on the wire on purpose, to see the board detect it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WireFault {
    /// One bit of the measurement frame numbered `frame` (from 1) flipped
    /// as it is sent.
    Corrupt {
        /// The frame's number.
        frame: u32,
    },
    /// The measurement frame numbered `frame` lost: the next period's is
    /// sent in its place.
    Drop {
        /// The frame's number.
        frame: u32,
    },
}

/// How to run the board.
#[derive(Debug, Clone, PartialEq)]
pub struct PilOptions {
    /// The firmware ELF (default [`DEFAULT_FIRMWARE`]).
    pub firmware: PathBuf,
    /// The QEMU to run (default `qemu-system-arm` on the `PATH`).
    pub qemu: PathBuf,
    /// How long the board may take to answer a frame.
    pub timeout: Duration,
    /// A fault to put on the wire.
    pub fault: Option<WireFault>,
}

impl Default for PilOptions {
    fn default() -> Self {
        Self {
            firmware: PathBuf::from(DEFAULT_FIRMWARE),
            qemu: PathBuf::from("qemu-system-arm"),
            timeout: Duration::from_secs_f64(DEFAULT_TIMEOUT_S),
            fault: None,
        }
    }
}

/// The board's controllers' settings, `f32`, from the run's controller:
/// SLIT2FNN or T1FNN with 2 × 2 MFs (the board's build).
pub fn hello(spec: &RunSpec) -> Result<Hello, Error> {
    let (net, type1): (&NetworkConfig, bool) = match &spec.controller {
        ControllerSpec::Slit2fnn(n) => (n, false),
        ControllerSpec::T1fnn(n) => (n, true),
        other => {
            return Err(pil_error(format!(
                "the board runs slit2fnn or t1fnn; the run's controller is `{}`",
                other.kind().name()
            )));
        }
    };
    if (net.mfs_e, net.mfs_de) != (MFS, MFS) {
        return Err(pil_error(format!(
            "the board runs {MFS} × {MFS} MFs; the run has {} × {}",
            net.mfs_e, net.mfs_de
        )));
    }
    let hello = Hello {
        config: config_f32(&net.it2fnn),
        type1,
        dt: spec.dt_s as f32,
    };
    // The f32 values the board gets, checked here with the crate's own
    // ranges (a value can round out of its range, or overflow f32).
    Controllers::new(&hello).map_err(|e| pil_error(format!("in f32 on the board: {e}")))?;
    Ok(hello)
}

/// The configuration rounded to `f32`, field by field.
fn config_f32(c: &Config<f64>) -> Config<f32> {
    config_of(config_values(c).map(|x| x as f32))
}

/// What the board sees of one control step: the host's `f64` values
/// rounded to `f32`.
fn measure(i: &ControlInput<'_>) -> Measure {
    let (e, de) = (i.e(), i.de());
    Measure {
        e: core::array::from_fn(|j| e[j] as f32),
        de: core::array::from_fn(|j| de[j] as f32),
        saturated: i.saturated,
        tau_fb: i.tau_fb.map(|fb| core::array::from_fn(|j| fb[j] as f32)),
    }
}

/// The board's torques as the run applies them.
fn output(t: &Torque) -> ControlOutput {
    let v = |x: &[f32; JOINTS]| nalgebra::Vector3::from_fn(|j, _| f64::from(x[j]));
    ControlOutput {
        tau: v(&t.tau),
        tau_pd: v(&t.tau_pd),
        tau_nn: v(&t.tau_nn),
    }
}

/// A joint's learning state from its `f32` parameters.
fn joint_learning(s: &JointState) -> JointLearning {
    let mf = |m: &TrapezoidIt2<f32>| TrapezoidIt2 {
        c_lower: f64::from(m.c_lower),
        c_upper: f64::from(m.c_upper),
        alpha_lower: f64::from(m.alpha_lower),
        alpha_upper: f64::from(m.alpha_upper),
    };
    let p = &s.params;
    let p64: Params<f64, MFS, MFS> = Params {
        mf_e: p.mf_e.each_ref().map(mf),
        mf_de: p.mf_de.each_ref().map(mf),
        f: p.f.map(|row| row.map(f64::from)),
        q: f64::from(p.q),
    };
    JointLearning::of(&p64, s.stats)
}

/// The board's controllers run on the host: the same code, compiled for
/// this machine, fed the same `f32` values.
#[derive(Debug, Clone)]
pub struct HostBoard {
    ctl: Controllers,
    initial: Controllers,
    name: &'static str,
}

impl HostBoard {
    /// The controllers [`hello`] gives.
    pub fn new(hello: &Hello) -> Result<Self, Error> {
        let ctl = Controllers::new(hello)?;
        Ok(Self {
            initial: ctl.clone(),
            ctl,
            name: if hello.type1 { "t1fnn" } else { "slit2fnn" },
        })
    }
}

impl Controller for HostBoard {
    fn name(&self) -> &str {
        self.name
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        Ok(output(&self.ctl.step(&measure(i))?))
    }
    fn reset(&mut self) {
        self.ctl = self.initial.clone();
    }
    fn learns(&self) -> bool {
        true
    }
    fn learning(&self) -> Option<[JointLearning; 3]> {
        Some(core::array::from_fn(|j| {
            joint_learning(&self.ctl.joint_state(j))
        }))
    }
}

/// A private folder for the board's socket: made new (never an existing
/// one, so no planted link is followed), readable by this user alone, and
/// removed with everything in it when dropped.
struct PrivateDir(PathBuf);

impl PrivateDir {
    fn new() -> Result<Self, Error> {
        use std::os::unix::fs::DirBuilderExt;
        let base = std::env::temp_dir();
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        for attempt in 0..100u32 {
            let dir = base.join(format!(
                "slit2fnn-pil-{}-{nanos:x}-{attempt}",
                std::process::id()
            ));
            match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
                Ok(()) => return Ok(Self(dir)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(pil_error(format!(
                        "cannot make a folder for the board's socket in {}: {e}",
                        base.display()
                    )));
                }
            }
        }
        Err(pil_error(format!(
            "cannot make a new folder for the board's socket in {}",
            base.display()
        )))
    }
}

impl Drop for PrivateDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The firmware to run, which must be a file.
fn checked_firmware(options: &PilOptions) -> Result<&Path, Error> {
    let fw = options.firmware.as_path();
    if fw.is_file() {
        Ok(fw)
    } else {
        Err(pil_error(format!(
            "firmware `{}` not found: build it with `cargo build --release --bin pil` in examples/firmware-qemu",
            fw.display()
        )))
    }
}

/// The board under QEMU and its UART, a socket here.
struct Board {
    child: Child,
    stream: UnixStream,
    _dir: PrivateDir,
    rx: Decoder,
    /// Bytes read from the socket: the first `len`, decoded up to `at`.
    buf: Vec<u8>,
    len: usize,
    at: usize,
    /// The next sequence number to send.
    seq: u32,
    fault: Option<WireFault>,
    timeout: Duration,
    /// Bytes sent and received, frames whole.
    sent: u64,
    received: u64,
    ready: Ready,
}

impl Board {
    /// Starts QEMU with the firmware, its UART0 connected to a socket
    /// here, and says hello.
    fn start(options: &PilOptions, hello: &Hello) -> Result<Self, Error> {
        let fw = checked_firmware(options)?;
        let dir = PrivateDir::new()?;
        let sock = dir.0.join("uart");
        let listener = UnixListener::bind(&sock)
            .map_err(|e| pil_error(format!("cannot listen on {}: {e}", sock.display())))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| pil_error(format!("{}: {e}", sock.display())))?;
        let mut child = Command::new(&options.qemu)
            .args(["-machine", "mps2-an386", "-cpu", "cortex-m4"])
            .args(["-display", "none", "-monitor", "none"])
            .arg("-chardev")
            .arg(format!("socket,id=uart,path={}", sock.display()))
            .args(["-serial", "chardev:uart"])
            .args(["-semihosting-config", "enable=on,target=native"])
            .args(["-icount", "shift=0,sleep=off"])
            .arg("-kernel")
            .arg(fw)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                pil_error(format!(
                    "cannot run `{}`: {e} (install QEMU: apt-get install qemu-system-arm)",
                    options.qemu.display()
                ))
            })?;
        let start = Instant::now();
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    if let Ok(Some(status)) = child.try_wait() {
                        return Err(pil_error(format!(
                            "QEMU stopped before connecting ({status}): {}",
                            output_of(&mut child)
                        )));
                    }
                    if start.elapsed() > options.timeout {
                        let _ = child.kill();
                        let _ = child.wait();
                        return Err(pil_error(format!(
                            "QEMU did not connect to the board's UART within {:.0} s",
                            options.timeout.as_secs_f64()
                        )));
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                Err(e) => return Err(pil_error(format!("{}: {e}", sock.display()))),
            }
        };
        let setup = |e: std::io::Error| pil_error(format!("the board's UART: {e}"));
        stream.set_nonblocking(false).map_err(setup)?;
        stream
            .set_read_timeout(Some(options.timeout))
            .map_err(setup)?;
        let mut b = Self {
            child,
            stream,
            _dir: dir,
            rx: Decoder::new(),
            buf: vec![0; 4096],
            len: 0,
            at: 0,
            seq: 0,
            fault: options.fault,
            timeout: options.timeout,
            sent: 0,
            received: 0,
            ready: Ready::default(),
        };
        b.send(KIND_HELLO, hello.encode().as_slice())?;
        let (seq, p) = b.expect(KIND_READY)?;
        b.ready = Ready::decode(&p).map_err(|e| b.refused(seq, e))?;
        Ok(b)
    }

    /// Sends one message numbered with the next sequence number, with the
    /// wire fault applied if it is this frame's.
    fn send(&mut self, kind: u8, payload: &[u8]) -> Result<(), Error> {
        let seq = self.seq;
        self.seq += 1;
        let mut frame = [0u8; MAX_FRAME];
        let n = encode(kind, seq, payload, &mut frame).map_err(|e| pil_error(e.to_string()))?;
        match self.fault {
            Some(WireFault::Drop { frame: f }) if f == seq && kind == KIND_MEASURE => {
                // Lost: this period goes out under the next number.
                self.fault = None;
                return self.send(kind, payload);
            }
            Some(WireFault::Corrupt { frame: f }) if f == seq && kind == KIND_MEASURE => {
                frame[n / 2] ^= 0x04;
                self.fault = None;
            }
            _ => {}
        }
        self.stream
            .write_all(&frame[..n])
            .map_err(|e| self.lost(format!("sending frame {seq}: {e}")))?;
        self.sent += n as u64;
        Ok(())
    }

    /// The next frame from the board: its kind, number and payload.
    fn recv(&mut self) -> Result<(u8, u32, Vec<u8>), Error> {
        loop {
            while self.at < self.len {
                let b = self.buf[self.at];
                self.at += 1;
                self.received += 1;
                if let Some(r) = self.rx.push(b) {
                    return match r {
                        Ok(f) => Ok((f.kind, f.seq, f.payload.to_vec())),
                        Err(e) => Err(pil_error(format!(
                            "a frame from the board after frame {}: {e}",
                            self.seq.saturating_sub(1)
                        ))),
                    };
                }
            }
            let n = match self.stream.read(&mut self.buf) {
                Ok(0) => return Err(self.lost("the board closed its UART".into())),
                Ok(n) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    return Err(self.lost(format!(
                        "no answer to frame {} within {:.0} s",
                        self.seq.saturating_sub(1),
                        self.timeout.as_secs_f64()
                    )));
                }
                Err(e) => return Err(self.lost(format!("reading the board's UART: {e}"))),
            };
            self.len = n;
            self.at = 0;
        }
    }

    /// The next frame, which must be of `kind` and answer the last frame
    /// sent (or follow the board's previous answer); a fault from the
    /// board is said as the board's.
    fn expect(&mut self, kind: u8) -> Result<(u32, Vec<u8>), Error> {
        let (k, seq, p) = self.recv()?;
        if k == KIND_FAULT {
            let f = Fault::decode(&p).map_err(|e| self.refused(seq, e))?;
            return Err(pil_error(format!(
                "the board stopped at frame {}: {}",
                f.expected_seq, f.error
            )));
        }
        if k != kind {
            return Err(self.refused(seq, LinkError::Unexpected { kind: k }));
        }
        Ok((seq, p))
    }

    /// The error for a frame of the board's that this side refuses (the
    /// error names the message's kind).
    fn refused(&self, seq: u32, e: LinkError) -> Error {
        pil_error(format!("the board's frame {seq}: {e}"))
    }

    /// The error for a board that stopped answering, with what QEMU said.
    fn lost(&mut self, what: String) -> Error {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let said = output_of(&mut self.child);
        pil_error(if said.is_empty() {
            what
        } else {
            format!("{what}; QEMU: {said}")
        })
    }
}

impl Drop for Board {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What QEMU and the firmware printed, on one line.
fn output_of(child: &mut Child) -> String {
    let mut s = String::new();
    if let Some(mut o) = child.stdout.take() {
        let _ = o.read_to_string(&mut s);
    }
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut s);
    }
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The joint controllers on the board, as a [`Controller`] of the run.
/// After the run, [`finish`](Self::finish) takes the board's learned
/// state and measurements.
pub struct BoardController {
    board: Board,
    name: &'static str,
    periods: u32,
}

impl BoardController {
    /// Starts the board with the controllers of `hello`.
    pub fn start(options: &PilOptions, hello: &Hello) -> Result<Self, Error> {
        Ok(Self {
            board: Board::start(options, hello)?,
            name: if hello.type1 { "t1fnn" } else { "slit2fnn" },
            periods: 0,
        })
    }

    /// Ends the run on the board: each joint's learned state and what the
    /// board measured.
    pub fn finish(mut self) -> Result<BoardRun, Error> {
        let b = &mut self.board;
        b.send(KIND_END, &[])?;
        let mut joints = Vec::with_capacity(JOINTS);
        for j in 0..JOINTS {
            let (seq, p) = b.expect(KIND_JOINT)?;
            let s = JointState::decode(&p).map_err(|e| b.refused(seq, e))?;
            if usize::from(s.joint) != j {
                return Err(pil_error(format!(
                    "the board sent joint {}'s state where joint {j}'s was expected",
                    s.joint
                )));
            }
            joints.push(s);
        }
        let (seq, p) = b.expect(KIND_STATS)?;
        let stats = Stats::decode(&p).map_err(|e| b.refused(seq, e))?;
        let status = b
            .child
            .wait()
            .map_err(|e| pil_error(format!("waiting for QEMU: {e}")))?;
        if !status.success() {
            return Err(pil_error(format!(
                "the board exited with {status}: {}",
                output_of(&mut b.child)
            )));
        }
        Ok(BoardRun {
            learning: core::array::from_fn(|j| joint_learning(&joints[j])),
            stats,
            ready: b.ready,
            periods: self.periods,
            sent: b.sent,
            received: b.received,
        })
    }
}

impl Controller for BoardController {
    fn name(&self) -> &str {
        self.name
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        let b = &mut self.board;
        b.send(KIND_MEASURE, measure(i).encode().as_slice())?;
        let sent = b.seq - 1;
        let (seq, p) = b.expect(KIND_TORQUE)?;
        if seq != sent {
            return Err(pil_error(format!(
                "the board answered frame {sent} with frame {seq} (a frame lost or repeated)"
            )));
        }
        let t = Torque::decode(&p).map_err(|e| b.refused(seq, e))?;
        self.periods += 1;
        Ok(output(&t))
    }
    /// The board's controllers cannot be reset: a run starts a new board.
    fn reset(&mut self) {}
    fn learns(&self) -> bool {
        true
    }
    fn learning(&self) -> Option<[JointLearning; 3]> {
        // The board sends its learned state once, at the end
        // ([`BoardController::finish`]).
        Some([JointLearning::default(); 3])
    }
}

/// What the board did in a run.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardRun {
    /// Each joint's learning state at the end.
    pub learning: [JointLearning; 3],
    /// What the board measured.
    pub stats: Stats,
    /// The board's clock.
    pub ready: Ready,
    /// Control periods the board answered.
    pub periods: u32,
    /// Bytes sent to the board.
    pub sent: u64,
    /// Bytes received from it.
    pub received: u64,
}

impl BoardRun {
    /// Instructions per SysTick tick, from the board's calibration loop.
    pub fn instructions_per_tick(&self) -> f64 {
        f64::from(self.stats.calib_instructions) / f64::from(self.stats.calib_ticks.max(1))
    }
    /// Instructions of the control interrupt, on average.
    pub fn instructions_mean(&self) -> f64 {
        self.stats.isr_ticks_sum as f64 * self.instructions_per_tick()
            / f64::from(self.stats.interrupts.max(1))
    }
    /// Instructions of the control interrupt, at most.
    pub fn instructions_max(&self) -> f64 {
        f64::from(self.stats.isr_ticks_max) * self.instructions_per_tick()
    }
    /// The interrupt's worst start latency, instructions.
    pub fn latency_instructions(&self) -> f64 {
        f64::from(self.stats.latency_ticks_max) * self.instructions_per_tick()
    }
    /// Bytes a period, to the board and from it.
    pub fn bytes_per_period(&self) -> (f64, f64) {
        let n = f64::from(self.periods.max(1));
        (self.sent as f64 / n, self.received as f64 / n)
    }
}

/// Every control step's outputs and state, bits, to compare two runs.
#[derive(Debug, Default)]
struct Trace(Vec<[u64; 13]>);

impl Sink for Trace {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        let mut row = [0u64; 13];
        row[0] = s.t.to_bits();
        for j in 0..3 {
            row[1 + j] = s.q[j].to_bits();
            row[4 + j] = s.qd[j].to_bits();
            row[7 + j] = s.tau[j].to_bits();
            row[10 + j] = s.tau_nn[j].to_bits();
        }
        self.0.push(row);
        Ok(())
    }
    fn reads_learning(&self) -> bool {
        false
    }
}

/// A processor-in-the-loop run beside the same run on the host.
#[derive(Debug, Clone)]
pub struct PilRun {
    /// The run's name.
    pub scenario: String,
    /// The run with the board's controllers (guard counters from the
    /// board's state at the end).
    pub board: Report,
    /// The run with the same controller code on the host.
    pub host: Report,
    /// The run with the host's own `f64` controllers (`delta-cli run`'s).
    pub native: Report,
    /// Control steps.
    pub steps: usize,
    /// The first step at which the board's run and the host's differ in a
    /// bit of the state or torques, and its time, s; `None` when they are
    /// identical throughout, the learned state at the end included.
    pub first_difference: Option<(usize, f64)>,
    /// What the board did.
    pub board_run: BoardRun,
}

impl PilRun {
    /// Whether the board's run equals the host's bit for bit.
    pub fn identical(&self) -> bool {
        self.first_difference.is_none()
    }
}

/// Runs `ctl` as the run's controller (after the host's PD until the
/// run's switch, if it has one).
fn run_beside(
    valid: &ValidRun,
    ctl: &mut dyn Controller,
    sink: &mut dyn Sink,
    cancel: &Cancel,
) -> Result<Report, Error> {
    match valid.before_switch()? {
        Some(mut first) => valid.run_with(first.as_mut(), Some(ctl), sink, cancel),
        None => valid.run_with(ctl, None, sink, cancel),
    }
}

/// Runs `spec` with its controllers on the board and, for comparison, the
/// same controller code on the host and the host's own `f64` controllers.
pub fn run_pil(spec: RunSpec, options: &PilOptions, cancel: &Cancel) -> Result<PilRun, Error> {
    let hello = hello(&spec)?;
    checked_firmware(options)?;
    let valid = ValidRun::new(spec)?;
    let scenario = valid.spec().display_name().to_string();

    let native = valid.run(&mut delta_dyn::sim::NullSink, cancel)?;

    let mut host_ctl = HostBoard::new(&hello)?;
    let mut host_trace = Trace::default();
    let host = run_beside(&valid, &mut host_ctl, &mut host_trace, cancel)?;

    let mut board_ctl = BoardController::start(options, &hello)?;
    let mut board_trace = Trace::default();
    let mut board = run_beside(&valid, &mut board_ctl, &mut board_trace, cancel)?;
    let board_run = board_ctl.finish()?;
    board.guard_counts = Some(board_run.learning.iter().fold(
        GuardStats::default(),
        |mut sum, j| {
            sum += j.guards;
            sum
        },
    ));

    let steps = host_trace.0.len();
    let first_difference = host_trace
        .0
        .iter()
        .zip(&board_trace.0)
        .position(|(a, b)| a != b)
        .or((board_trace.0.len() != steps).then_some(steps.min(board_trace.0.len())))
        .or((host_ctl.learning() != Some(board_run.learning)).then_some(steps))
        .map(|k| (k, k as f64 * valid.spec().dt_s));
    Ok(PilRun {
        scenario,
        board,
        host,
        native,
        steps,
        first_difference,
        board_run,
    })
}

/// The default firmware's path under the repository root `root`.
pub fn default_firmware(root: &Path) -> PathBuf {
    root.join(DEFAULT_FIRMWARE)
}

/// One processor-in-the-loop run summed up, as `delta-cli pil` prints it
/// (and `--json` writes it).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PilRow {
    /// The run's name.
    pub scenario: String,
    /// Control periods the board answered.
    pub periods: u32,
    /// Mean joint RMSE with the board's controllers, rad.
    pub rmse_board_rad: f64,
    /// The same with the same code on the host, rad.
    pub rmse_host_rad: f64,
    /// The same with the host's own `f64` controllers, rad.
    pub rmse_native_rad: f64,
    /// Whether the board's run equals the host's bit for bit.
    pub identical: bool,
    /// The first step that differs, if any.
    pub first_difference_step: Option<usize>,
    /// Instructions of the control interrupt, on average.
    pub interrupt_instructions_mean: f64,
    /// Instructions of the control interrupt, at most.
    pub interrupt_instructions_max: f64,
    /// The interrupt's worst start latency, instructions (a multiple of
    /// the timer's resolution, `timer_tick_instructions`).
    pub start_latency_instructions: f64,
    /// Instructions per timer tick: the resolution of the measurements.
    pub timer_tick_instructions: f64,
    /// The interrupt's stack high-water mark, bytes.
    pub interrupt_stack_bytes: u32,
    /// Bytes a period to the board.
    pub bytes_to_board: f64,
    /// Bytes a period from the board.
    pub bytes_from_board: f64,
    /// The worst-case share of the control period the interrupt takes on
    /// the stated board ([`pil_link::timing`]).
    pub period_share: f64,
}

impl PilRow {
    /// The summary of `r`.
    pub fn of(r: &PilRun) -> Self {
        let b = &r.board_run;
        let mean = |rep: &Report| rep.metrics.rmse.joint_rad.iter().sum::<f64>() / 3.0;
        let (to, from) = b.bytes_per_period();
        Self {
            scenario: r.scenario.clone(),
            periods: b.periods,
            rmse_board_rad: mean(&r.board),
            rmse_host_rad: mean(&r.host),
            rmse_native_rad: mean(&r.native),
            identical: r.identical(),
            first_difference_step: r.first_difference.map(|d| d.0),
            interrupt_instructions_mean: b.instructions_mean(),
            interrupt_instructions_max: b.instructions_max(),
            start_latency_instructions: b.latency_instructions(),
            timer_tick_instructions: b.instructions_per_tick(),
            interrupt_stack_bytes: b.stats.stack_bytes,
            bytes_to_board: to,
            bytes_from_board: from,
            period_share: pil_link::timing::period_share(b.instructions_max(), r.board.dt_s),
        }
    }
}

/// The rows as a Markdown table, with the board the margin is stated for.
pub fn pil_markdown(rows: &[PilRow]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from(
        "| scenario | periods | RMSE board / host same code / host f64, mrad | bit for bit | instructions per interrupt, mean / max | start latency, instructions | interrupt stack, bytes | bytes a period to / from the board | worst share of the period |\n|---|---:|---|---|---|---|---:|---|---:|\n",
    );
    for r in rows {
        let same = match r.first_difference_step {
            None => "yes".to_string(),
            Some(k) => format!("no (from step {k})"),
        };
        let latency = if r.start_latency_instructions < r.timer_tick_instructions {
            format!("< {:.0}", r.timer_tick_instructions)
        } else {
            format!("{:.0}", r.start_latency_instructions)
        };
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} / {:.3} / {:.3} | {same} | {:.0} / {:.0} | {latency} | {} | {:.0} / {:.0} | {:.2} % |",
            r.scenario,
            r.periods,
            1e3 * r.rmse_board_rad,
            1e3 * r.rmse_host_rad,
            1e3 * r.rmse_native_rad,
            r.interrupt_instructions_mean,
            r.interrupt_instructions_max,
            r.interrupt_stack_bytes,
            r.bytes_to_board,
            r.bytes_from_board,
            100.0 * r.period_share,
        );
    }
    let _ = write!(
        s,
        "\nWorst share: the most instructions of an interrupt at {} cycles each plus {} of entry, on a {:.0} MHz Cortex-M4F (budget {:.0} %). QEMU counts instructions, not cycles; the timer resolves {:.0} instructions.\n",
        pil_link::timing::CPI_BOUND,
        pil_link::timing::ENTRY_CYCLES,
        pil_link::timing::TARGET_CPU_HZ / 1e6,
        100.0 * pil_link::timing::BUDGET,
        rows.first().map_or(0.0, |r| r.timer_tick_instructions),
    );
    s
}
