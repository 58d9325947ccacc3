//! Builds the firmware in `examples/firmware-qemu`, runs it on QEMU's
//! `mps2-an386` (Cortex-M4 with FPU), and compares the record it prints with
//! the record the host computes from the same code: they must be identical.
//!
//! Needs `qemu-system-arm` and the `thumbv7em-none-eabihf` target, which
//! `./scripts/test` installs.
use fw_workload::{JOINTS, Joint, RETROFIT_STEPS, run, run_retrofit};
use pil_link::timing;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const QEMU_TIMEOUT: Duration = Duration::from_secs(120);

/// Builds the firmware workspace `examples/{name}` in release; returns the
/// folder of its ELFs.
fn build_firmware(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "--locked"])
        .current_dir(&dir)
        // The firmware's own .cargo/config.toml sets its target and flags.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("CARGO_TARGET_DIR")
        .status()
        .expect("cargo runs");
    assert!(
        status.success(),
        "the build of examples/{name} failed (is the thumbv7em-none-eabihf target installed? `rustup target add thumbv7em-none-eabihf`)"
    );
    dir.join("target/thumbv7em-none-eabihf/release")
}

/// Runs QEMU with `-icount shift=0,sleep=off` (one virtual ns per
/// instruction, so SysTick counts instructions; a sleeping core jumps to
/// the next timer deadline instead of waiting in real time, so interrupt
/// timing is deterministic) and returns what the firmware printed.
fn run_qemu(elf: &Path) -> String {
    let mut child = Command::new("qemu-system-arm")
        .args(["-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args([
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0,sleep=off",
        ])
        .arg("-kernel")
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect(
            "qemu-system-arm is installed (apt-get install qemu-system-arm, or run ./scripts/test)",
        );
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("waiting on qemu") {
            break s;
        }
        if start.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            panic!("QEMU did not finish within {QEMU_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut out = String::new();
    child
        .stdout
        .take()
        .expect("piped")
        .read_to_string(&mut out)
        .expect("utf-8 output");
    let mut err = String::new();
    child
        .stderr
        .take()
        .expect("piped")
        .read_to_string(&mut err)
        .expect("utf-8 output");
    assert!(
        status.success(),
        "the firmware exited with {status}\nstdout:\n{out}\nstderr:\n{err}"
    );
    out
}

fn is_record(line: &str) -> bool {
    ["sample ", "outputs ", "params ", "theta "]
        .iter()
        .any(|p| line.starts_with(p))
}

fn is_retrofit_record(line: &str) -> bool {
    [
        "rsample ",
        "routputs ",
        "rparams ",
        "rsaturated ",
        "rtheta ",
    ]
    .iter()
    .any(|p| line.starts_with(p))
}

/// The QEMU firmware programs are built once for all tests.
fn firmware() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| build_firmware("firmware-qemu"))
}

fn field(out: &str, key: &str, n: usize) -> u64 {
    out.lines()
        .find_map(|l| l.strip_prefix(key))
        .and_then(|rest| rest.split_whitespace().nth(n))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("the firmware printed no `{key}` line"))
}

/// Sections and symbols of a 32-bit little-endian ELF, read directly.
struct Elf {
    bytes: Vec<u8>,
}

impl Elf {
    fn u32(&self, at: usize) -> u32 {
        u32::from_le_bytes(self.bytes[at..at + 4].try_into().expect("4 bytes"))
    }
    fn u16(&self, at: usize) -> u16 {
        u16::from_le_bytes(self.bytes[at..at + 2].try_into().expect("2 bytes"))
    }
    fn cstr(&self, at: usize) -> &str {
        let end = self.bytes[at..]
            .iter()
            .position(|&b| b == 0)
            .expect("terminated")
            + at;
        std::str::from_utf8(&self.bytes[at..end]).expect("utf-8 name")
    }
    /// (name, offset, size) of every section.
    fn sections(&self) -> Vec<(String, usize, usize)> {
        let (shoff, shnum, shstrndx) = (
            self.u32(0x20) as usize,
            self.u16(0x30) as usize,
            self.u16(0x32) as usize,
        );
        let hdr = |k: usize| shoff + 40 * k;
        let strtab = self.u32(hdr(shstrndx) + 16) as usize;
        (0..shnum)
            .map(|k| {
                let h = hdr(k);
                let name = self.cstr(strtab + self.u32(h) as usize).to_string();
                (name, self.u32(h + 16) as usize, self.u32(h + 20) as usize)
            })
            .collect()
    }
    fn section(&self, name: &str) -> Option<(usize, usize)> {
        self.sections()
            .into_iter()
            .find(|s| s.0 == name)
            .map(|s| (s.1, s.2))
    }
    /// (mangled name, size) of every symbol.
    fn symbols(&self) -> Vec<(String, usize)> {
        let (Some((symoff, symsize)), Some((stroff, _))) =
            (self.section(".symtab"), self.section(".strtab"))
        else {
            return vec![];
        };
        (0..symsize / 16)
            .map(|k| {
                let e = symoff + 16 * k;
                (
                    self.cstr(stroff + self.u32(e) as usize).to_string(),
                    self.u32(e + 8) as usize,
                )
            })
            .collect()
    }
}

#[test]
fn firmware_record_equals_the_host_record_bit_for_bit() {
    let elf_path = firmware().join("firmware-qemu");
    let out = run_qemu(&elf_path);
    assert!(
        out.lines().any(|l| l == "end"),
        "the firmware did not finish:\n{out}"
    );

    let mut host = Vec::new();
    run(|l| host.push(l.to_string()), || 0, |_, _| 0).expect("the host workload runs");
    let fw: Vec<&str> = out.lines().filter(|l| is_record(l)).collect();
    assert_eq!(fw.len(), host.len(), "record lengths differ:\n{out}");

    // The largest difference between the sampled torques, in f32 and in
    // units in the last place, reported before the exact comparison.
    let (mut max_abs, mut max_ulp) = (0.0f32, 0u32);
    for (a, b) in fw.iter().zip(&host) {
        if let (Some(a), Some(b)) = (a.strip_prefix("sample "), b.strip_prefix("sample ")) {
            for (x, y) in a.split_whitespace().zip(b.split_whitespace()).skip(1) {
                let (x, y) = (
                    u32::from_str_radix(x, 16).expect("hex"),
                    u32::from_str_radix(y, 16).expect("hex"),
                );
                max_abs = max_abs.max((f32::from_bits(x) - f32::from_bits(y)).abs());
                max_ulp = max_ulp.max((x as i64 - y as i64).unsigned_abs() as u32);
            }
        }
    }
    eprintln!("largest sampled-torque difference: {max_abs:e} N·m ({max_ulp} ulp)");
    for (a, b) in fw.iter().zip(&host) {
        assert_eq!(*a, b.as_str(), "firmware and host records differ");
    }

    // Measurements, for the closing notes (not asserted: they are figures).
    let per_tick = field(&out, "calib_ticks ", 2) as f64 / field(&out, "calib_ticks ", 0) as f64;
    let instr =
        field(&out, "step_ticks ", 0) as f64 * per_tick / field(&out, "step_ticks ", 2) as f64;
    eprintln!("instructions per joint step (QEMU -icount estimate): {instr:.0}");
    eprintln!(
        "stack high-water mark of one 3-joint step: {} bytes",
        field(&out, "stack_bytes ", 0)
    );
    eprintln!(
        "size_of::<Slit2fnn<f32, 2, 2>>(): firmware {} bytes, host {} bytes",
        field(&out, "size_of_joint ", 0),
        std::mem::size_of::<Joint>()
    );
    let elf = Elf {
        bytes: std::fs::read(&elf_path).expect("the ELF is readable"),
    };
    let syms = elf.symbols();
    let controller: usize = syms
        .iter()
        .filter(|(n, _)| n.contains("6it2fnn") || n.contains("11step_joints"))
        .map(|s| s.1)
        .sum();
    eprintln!(
        "controller code (it2fnn functions + step_joints, {JOINTS} joints inlined): {controller} bytes"
    );
    let allocator: Vec<_> = syms
        .iter()
        .filter(|(n, _)| n.contains("__rust_alloc") || n.contains("__rg_alloc"))
        .collect();
    assert!(
        allocator.is_empty(),
        "no allocator may be linked: {allocator:?}"
    );
}

#[test]
fn every_firmware_image_has_its_sizes_printed_and_no_allocator() {
    // Flash is what the board stores (vector table, code, constants and
    // the initial values of .data); RAM what it reserves (.data, .bss,
    // the stack above them). The STM32F407 build is compile-only: no
    // board is attached here.
    let stm32 = build_firmware("firmware-stm32f4").join("firmware-stm32f4");
    let images = ["firmware-qemu", "retrofit", "pil"].map(|i| (i, firmware().join(i)));
    for (image, path) in images.into_iter().chain([("firmware-stm32f4", stm32)]) {
        let elf = Elf {
            bytes: std::fs::read(&path).expect("the ELF is readable"),
        };
        let size = |s: &str| elf.section(s).map_or(0, |x| x.1);
        let (text, rodata, data, bss) = (
            size(".vector_table") + size(".text"),
            size(".rodata"),
            size(".data"),
            size(".bss"),
        );
        assert!(text > 0, "{image}: no code");
        eprintln!(
            "{image}: flash {} bytes (code {text}, constants {rodata}, data {data}); RAM {} bytes (data {data}, bss {bss}) + stack",
            text + rodata + data,
            data + bss
        );
        let allocator = elf
            .symbols()
            .into_iter()
            .filter(|(n, _)| n.contains("__rust_alloc") || n.contains("__rg_alloc"))
            .count();
        assert_eq!(allocator, 0, "{image}: no allocator may be linked");
    }
}

#[test]
fn retrofit_interrupt_firmware_equals_the_host_bit_for_bit() {
    let out = run_qemu(&firmware().join("retrofit"));
    assert!(
        out.lines().any(|l| l == "end"),
        "the firmware did not finish:\n{out}"
    );
    let mut host = Vec::new();
    run_retrofit(|l| host.push(l.to_string())).expect("the host retrofit runs");
    let fw: Vec<&str> = out.lines().filter(|l| is_retrofit_record(l)).collect();
    assert_eq!(fw.len(), host.len(), "record lengths differ:\n{out}");
    for (a, b) in fw.iter().zip(&host) {
        assert_eq!(*a, b.as_str(), "firmware and host records differ");
    }
    // Every period's interrupt ran, none found its predecessor unconsumed.
    assert_eq!(field(&out, "isr_ticks_sum ", 4), u64::from(RETROFIT_STEPS));
    assert_eq!(field(&out, "isr_ticks_sum ", 8), 0, "overruns:\n{out}");

    // Measurements, for the notes and docs/RETROFIT.md (figures, not
    // asserted).
    let per_tick = field(&out, "calib_ticks ", 2) as f64 / field(&out, "calib_ticks ", 0) as f64;
    let n = f64::from(RETROFIT_STEPS);
    let isr = field(&out, "isr_ticks_sum ", 0) as f64 * per_tick / n;
    let isr_max = field(&out, "isr_ticks_sum ", 2) as f64 * per_tick;
    let thread = field(&out, "thread_ticks_sum ", 0) as f64 * per_tick / n;
    eprintln!(
        "retrofit interrupt (3 joints: encoders, rate filter, drive PD, SLIT2FNN f32, limits): {isr:.0} instructions on average, {isr_max:.0} at most (resolution {per_tick:.0}); the same step from thread mode {thread:.0}"
    );
    eprintln!(
        "interrupt stack high-water mark (exception frame with FPU context + handler): {} bytes",
        field(&out, "isr_stack_bytes ", 0)
    );
    // The margin on a real board (pil_link::timing states the clock, the
    // cycles-per-instruction bound and the budget).
    let share = timing::check_margin(isr_max, f64::from(fw_workload::DT)).unwrap_or_else(|s| {
        panic!(
            "the retrofit interrupt's {isr_max:.0} instructions take {:.1} % of the period at worst, over the {:.0} % budget",
            100.0 * s,
            100.0 * timing::BUDGET
        )
    });
    eprintln!(
        "at {:.0} MHz with at most {} cycles per instruction and {} of entry: {:.0} cycles, {:.2} % of the 1 kHz period (budget {:.0} %)",
        timing::TARGET_CPU_HZ / 1e6,
        timing::CPI_BOUND,
        timing::ENTRY_CYCLES,
        timing::worst_cycles(isr_max),
        100.0 * share,
        100.0 * timing::BUDGET
    );
}
