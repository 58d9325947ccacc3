//! Runs the `fw-workload` record on an emulated Cortex-M4F and prints it
//! over semihosting, with the measurements of the controller: its size in
//! memory, instructions per step (from SysTick under `-icount`, calibrated
//! on a loop of known length) and the stack one step uses (by painting).
#![no_std]
#![no_main]

use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use firmware_qemu::{Error, calibrate, exit_with, paint, ticks_between};
use fw_workload::{JOINTS, Joint, STEPS, Workload, run, step_joints};
use panic_halt as _;

#[entry]
fn main() -> ! {
    exit_with(body())
}

fn body() -> Result<(), Error> {
    let mut cp = cortex_m::Peripherals::take().ok_or(Error::Peripherals)?;
    let syst: &mut SYST = &mut cp.SYST;
    let now = || SYST::get_current();

    hprintln!("fwrec v1 steps={} joints={}", STEPS, JOINTS);
    hprintln!("size_of_joint {}", core::mem::size_of::<Joint>());
    calibrate(syst);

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
