//! Runs the `fw-workload` record on an emulated Cortex-M4F and prints it
//! over semihosting, with the measurements of the controller: its size in
//! memory, instructions per step (from SysTick under `-icount`, calibrated
//! on a loop of known length) and the stack one step uses (by painting).
#![no_std]
#![no_main]

use cortex_m::peripheral::{SYST, syst::SystClkSource};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use firmware_qemu::{Error, RELOAD, known_loop, paint, ticks_between};
use fw_workload::{JOINTS, Joint, STEPS, Workload, run, step_joints};
use panic_halt as _;

#[entry]
fn main() -> ! {
    let code = match body() {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(e) => {
            hprintln!("error {}", e);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    // Reached only without a debugger or QEMU to end the run.
    loop {
        cortex_m::asm::wfi();
    }
}

fn body() -> Result<(), Error> {
    let mut cp = cortex_m::Peripherals::take().ok_or(Error::Peripherals)?;
    let syst: &mut SYST = &mut cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(RELOAD);
    syst.clear_current();
    syst.enable_counter();
    let now = || SYST::get_current();

    hprintln!("fwrec v1 steps={} joints={}", STEPS, JOINTS);
    hprintln!("size_of_joint {}", core::mem::size_of::<Joint>());

    // Calibration: ticks per instruction of the known loop (2 per iteration,
    // plus a few for the call).
    let n = 1_000_000u32;
    let t0 = now();
    known_loop(n);
    let t1 = now();
    hprintln!(
        "calib_ticks {} calib_instructions {}",
        ticks_between(t0, t1),
        2 * n
    );

    // The record, timing every step of the three joints.
    let ticks = run(|line| hprintln!("{}", line), now, ticks_between)?;
    hprintln!(
        "step_ticks {} joint_steps {}",
        ticks,
        u64::from(STEPS) * JOINTS as u64
    );

    // Stack use of one step of the three joints, over a whole run.
    let mut w = Workload::new()?;
    let mut worst = 0usize;
    while w.k < STEPS {
        let x = w.errors();
        let top = cortex_m::register::msp::read() as usize;
        let bottom = paint();
        let out = step_joints(&mut w.joints, &x)?;
        worst = worst.max(bottom.used_below(top));
        w.advance(&out);
    }
    hprintln!("stack_bytes {}", worst);
    hprintln!("end");
    Ok(())
}
