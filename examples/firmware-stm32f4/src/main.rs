//! The joint controllers' board loop ([`fw_board::ControlLoop`]) on an
//! STM32F407 at 168 MHz, through `stm32f4xx-hal`: the three traits the
//! loop needs, implemented for this board, and nothing else. The wiring
//! is in README.md.
//!
//! - encoders: TIM2 (PA0/PA1, 32 bits), TIM3 (PA6/PA7) and TIM4 (PB6/PB7)
//!   in quadrature-encoder mode, the 16-bit ones extended to 32 bits;
//! - torques: TIM1's PWM at 20 kHz on PA8/PA9/PA10, the duty the torque's
//!   magnitude over the drive's full scale, its sign on PB0/PB1/PB2;
//! - the period: TIM5 as a 1 kHz periodic counter.
#![no_std]
#![no_main]

use core::convert::Infallible;
use cortex_m_rt::entry;
use fw_board::board::{Encoders, PeriodicTimer, Setpoints, TorqueOutputs};
use fw_board::{BoardConfig, ControlLoop};
use panic_halt as _;
use pil_link::message::{Hello, JOINTS};
use stm32f4xx_hal::gpio::{ErasedPin, Output};
use stm32f4xx_hal::pac::{TIM1, TIM2, TIM3, TIM4, TIM5};
use stm32f4xx_hal::qei::Qei;
use stm32f4xx_hal::rcc::Config;
use stm32f4xx_hal::timer::{CounterHz, PwmChannel};
use stm32f4xx_hal::{pac, prelude::*};

/// Encoder counts per joint revolution: a 4,096-line encoder (×4
/// quadrature) on the joint itself. Change it for your encoders and gears.
const COUNTS_PER_REV: u32 = 16_384;
/// The drives' full scale, N·m: the torque at 100 % duty. Change it for
/// your drives.
const FULL_SCALE_NM: f32 = 10.0;

/// The three quadrature counters, extended to 32 bits.
struct Quadrature {
    tim2: Qei<TIM2>,
    tim3: Qei<TIM3>,
    tim4: Qei<TIM4>,
    /// The 16-bit counters' last readings and their 32-bit extensions.
    last16: [u16; 2],
    ext: [i32; 2],
}

impl Encoders for Quadrature {
    type Error = Infallible;
    fn counts(&mut self) -> Result<[i32; JOINTS], Infallible> {
        let now16 = [self.tim3.count(), self.tim4.count()];
        for ((now, last), ext) in now16.iter().zip(&mut self.last16).zip(&mut self.ext) {
            // Read every period (1 ms), far more often than the half wrap
            // (32,768 counts) a joint could turn in between.
            let d = now.wrapping_sub(*last) as i16;
            *ext = ext.wrapping_add(i32::from(d));
            *last = *now;
        }
        Ok([self.tim2.count() as i32, self.ext[0], self.ext[1]])
    }
}

/// TIM1's three PWM channels and the direction pins.
struct Drives {
    ch1: PwmChannel<TIM1, 0>,
    ch2: PwmChannel<TIM1, 1>,
    ch3: PwmChannel<TIM1, 2>,
    dir: [ErasedPin<Output>; JOINTS],
}

impl TorqueOutputs for Drives {
    type Error = Infallible;
    fn set_torques(&mut self, tau: &[f32; JOINTS]) -> Result<(), Infallible> {
        let max = self.ch1.get_max_duty();
        let duty = |t: f32| ((t.abs() / FULL_SCALE_NM).min(1.0) * f32::from(max)) as u16;
        self.ch1.set_duty(duty(tau[0]));
        self.ch2.set_duty(duty(tau[1]));
        self.ch3.set_duty(duty(tau[2]));
        for (pin, &t) in self.dir.iter_mut().zip(tau) {
            if t >= 0.0 {
                pin.set_high();
            } else {
                pin.set_low();
            }
        }
        Ok(())
    }
}

/// TIM5 at 1 kHz.
struct Period(CounterHz<TIM5>);

impl PeriodicTimer for Period {
    type Error = stm32f4xx_hal::timer::Error;
    fn wait(&mut self) -> nb::Result<(), Self::Error> {
        self.0.wait()
    }
}

/// Hold the angle where the loop started: replace with your motion
/// controller's setpoints (a trajectory in flash, a fieldbus).
struct Hold;

impl Setpoints for Hold {
    fn setpoints(&mut self, _k: u32) -> [(f32, f32); JOINTS] {
        [(0.0, 0.0); JOINTS]
    }
}

#[entry]
fn main() -> ! {
    // Without the peripherals, or once the loop stops on an error, the
    // outputs are left as they are and the core sleeps: a real drive's
    // enable line (not driven here) is what makes that safe.
    if let Some(dp) = pac::Peripherals::take() {
        let _ = run(dp);
    }
    loop {
        cortex_m::asm::wfi();
    }
}

fn run(dp: pac::Peripherals) -> Result<(), ()> {
    let mut rcc = dp.RCC.freeze(Config::hse(8.MHz()).sysclk(168.MHz()));
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);

    let mut encoders = Quadrature {
        tim2: Qei::new(dp.TIM2, (gpioa.pa0, gpioa.pa1), &mut rcc),
        tim3: Qei::new(dp.TIM3, (gpioa.pa6, gpioa.pa7), &mut rcc),
        tim4: Qei::new(dp.TIM4, (gpiob.pb6, gpiob.pb7), &mut rcc),
        last16: [0; 2],
        ext: [0; 2],
    };
    let (_pwm, (ch1, ch2, ch3, ..)) = dp.TIM1.pwm_hz(20.kHz(), &mut rcc);
    let mut drives = Drives {
        ch1: ch1.with(gpioa.pa8),
        ch2: ch2.with(gpioa.pa9),
        ch3: ch3.with(gpioa.pa10),
        dir: [
            gpiob.pb0.into_push_pull_output().erase(),
            gpiob.pb1.into_push_pull_output().erase(),
            gpiob.pb2.into_push_pull_output().erase(),
        ],
    };
    drives.set_torques(&[0.0; JOINTS]).map_err(|_| ())?;
    drives.ch1.enable();
    drives.ch2.enable();
    drives.ch3.enable();

    let mut counter = dp.TIM5.counter_hz(&mut rcc);
    counter.start(1.kHz()).map_err(|_| ())?;
    let mut period = Period(counter);

    let hello = Hello {
        config: it2fnn::Config::default(),
        type1: false,
        dt: 1e-3,
    };
    let board = BoardConfig {
        counts_per_rev: COUNTS_PER_REV,
        torque_limit_nm: FULL_SCALE_NM,
        ..BoardConfig::default()
    };
    let mut l = ControlLoop::new(&hello, board).map_err(|_| ())?;
    let stopped = l.run(&mut encoders, &mut drives, &mut period, &mut Hold, None);
    // A stop (a controller refusing a step): no torque.
    let _ = drives.set_torques(&[0.0; JOINTS]);
    stopped.map_err(|_| ())
}
