//! Processor-in-the-loop: the paper's sim 1 and sim 3 with the joint
//! controllers on the emulated Cortex-M4F, in its 1 kHz interrupt, equal
//! bit for bit to the host's run of the same controller code; a frame
//! corrupted or lost on the wire is detected and said; the interrupt fits
//! its timing budget on the stated board.
//!
//! Needs `qemu-system-arm` and the `thumbv7em-none-eabihf` target, which
//! `./scripts/test` installs.
use delta_dyn::sim::{Cancel, Preset, RunSpec};
use delta_run::pil::{PilOptions, WireFault, run_pil};
use pil_link::timing;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the firmware's `pil` program once; returns its ELF.
fn firmware() -> &'static Path {
    static ELF: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ELF.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/firmware-qemu");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .args(["build", "--release", "--locked", "--bin", "pil"])
            .current_dir(&dir)
            // The firmware's own .cargo/config.toml sets its target and flags.
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_BUILD_TARGET")
            .env_remove("CARGO_TARGET_DIR")
            .status()
            .expect("cargo runs");
        assert!(status.success(), "the firmware build failed");
        dir.join("target/thumbv7em-none-eabihf/release/pil")
    })
}

fn options() -> PilOptions {
    PilOptions {
        firmware: firmware().to_path_buf(),
        ..PilOptions::default()
    }
}

/// Mean joint RMSE, mrad.
fn mrad(r: &delta_dyn::sim::Report) -> f64 {
    r.metrics.rmse.joint_rad.iter().sum::<f64>() / 3.0 * 1e3
}

fn check_preset(p: Preset) {
    let r = run_pil(RunSpec::preset(p), &options(), &Cancel::new()).unwrap();
    let b = &r.board_run;
    let (to, from) = b.bytes_per_period();
    eprintln!(
        "{}: {} periods; mean joint RMSE board {:.3} host {:.3} native f64 {:.3} mrad; interrupt {:.0} instructions on average, {:.0} at most; start latency {:.0} instructions; stack {} bytes; {to:.1} bytes a period to the board, {from:.1} from it",
        r.scenario,
        b.periods,
        mrad(&r.board),
        mrad(&r.host),
        mrad(&r.native),
        b.instructions_mean(),
        b.instructions_max(),
        b.latency_instructions(),
        b.stats.stack_bytes,
    );
    assert_eq!(
        r.first_difference, None,
        "the board's run differs from the host's"
    );
    assert_eq!(r.board.metrics, r.host.metrics);
    assert_eq!(r.board.guard_counts, r.host.guard_counts);
    assert_eq!(r.board.takeover_per_joint_s, r.host.takeover_per_joint_s);
    // Every period crossed the wire once each way, and the interrupt ran
    // once a period.
    assert_eq!(b.periods as usize, r.steps);
    assert_eq!(b.stats.interrupts, b.periods);
    // f32 on the board against the host's f64: the same tracking to 1 %.
    let (f32_rmse, f64_rmse) = (mrad(&r.board), mrad(&r.native));
    assert!(
        (f32_rmse - f64_rmse).abs() <= 0.01 * f64_rmse,
        "{f32_rmse} against {f64_rmse}"
    );
    // The timing margin on the stated board.
    let share = timing::check_margin(b.instructions_max(), r.board.dt_s).unwrap_or_else(|s| {
        panic!(
            "the interrupt's {:.0} instructions take {:.1} % of the period at {} MHz and {} cycles an instruction, over the {:.0} % budget",
            b.instructions_max(),
            100.0 * s,
            timing::TARGET_CPU_HZ / 1e6,
            timing::CPI_BOUND,
            100.0 * timing::BUDGET
        )
    });
    eprintln!(
        "worst case on the stated board: {:.2} % of the period",
        100.0 * share
    );
}

#[test]
fn sim1_on_the_board_equals_the_host_bit_for_bit() {
    check_preset(Preset::Sim1);
}

#[test]
fn sim3_on_the_board_equals_the_host_bit_for_bit() {
    check_preset(Preset::Sim3);
}

/// A short run (sim 1 for 0.2 s) with a fault on the wire.
fn with_fault(fault: WireFault) -> String {
    let spec = RunSpec {
        duration_s: 0.2,
        ..RunSpec::preset(Preset::Sim1)
    };
    let o = PilOptions {
        fault: Some(fault),
        ..options()
    };
    run_pil(spec, &o, &Cancel::new()).unwrap_err().to_string()
}

#[test]
fn a_corrupted_frame_is_detected_and_said() {
    let e = with_fault(WireFault::Corrupt { frame: 57 });
    assert_eq!(
        e,
        "processor-in-the-loop: the board stopped at frame 57: the checksum of the frame numbered 57 does not match (corrupted on the wire)"
    );
}

#[test]
fn a_lost_frame_is_detected_and_said() {
    let e = with_fault(WireFault::Drop { frame: 100 });
    assert_eq!(
        e,
        "processor-in-the-loop: the board stopped at frame 100: frame 101 arrived where frame 100 was expected (a frame lost or repeated)"
    );
}

#[test]
fn what_the_board_cannot_run_is_refused_by_name() {
    use delta_dyn::control::{ControllerKind, ControllerSpec, NetworkConfig};
    let pd = RunSpec {
        controller: ControllerKind::Pd.default_spec(),
        ..RunSpec::preset(Preset::Sim1)
    };
    assert_eq!(
        delta_run::pil::hello(&pd).unwrap_err().to_string(),
        "processor-in-the-loop: the board runs slit2fnn or t1fnn; the run's controller is `pd`"
    );
    let three = RunSpec {
        controller: ControllerSpec::Slit2fnn(NetworkConfig {
            mfs_e: 3,
            ..NetworkConfig::default()
        }),
        ..RunSpec::preset(Preset::Sim1)
    };
    assert_eq!(
        delta_run::pil::hello(&three).unwrap_err().to_string(),
        "processor-in-the-loop: the board runs 2 × 2 MFs; the run has 3 × 2"
    );
    // A value that leaves f32's range on the board.
    let mut huge = NetworkConfig::default();
    huge.it2fnn.guards.f_max = 1e300;
    let huge = RunSpec {
        controller: ControllerSpec::Slit2fnn(huge),
        ..RunSpec::preset(Preset::Sim1)
    };
    let e = delta_run::pil::hello(&huge).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "processor-in-the-loop: in f32 on the board: invalid configuration: `guards.f_max` = inf"
        ),
        "{e}"
    );
    let missing = PilOptions {
        firmware: "/nonexistent/pil".into(),
        ..PilOptions::default()
    };
    assert_eq!(
        run_pil(RunSpec::preset(Preset::Sim1), &missing, &Cancel::new())
            .unwrap_err()
            .to_string(),
        "processor-in-the-loop: firmware `/nonexistent/pil` not found: build it with `cargo build --release --bin pil` in examples/firmware-qemu"
    );
}
