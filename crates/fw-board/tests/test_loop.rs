//! The board-independent loop: counts become angles and filtered rates as
//! stated, the torques are the controllers' on them within the limit, the
//! limit freezes learning, the loop closed on three simulated pendulums
//! through quantized encoders tracks better than the same PD alone, and
//! every board error stops the period before anything is written.
use fw_board::board::{Encoders, PeriodicTimer, Setpoints, TorqueOutputs};
use fw_board::{BoardConfig, ConfigError, ControlLoop, LoopError};
use fw_workload::{DT, Plant, Workload, reference};
use pil_link::device::Controllers;
use pil_link::message::{Hello, JOINTS, Measure};

fn hello() -> Hello {
    Hello {
        config: it2fnn::Config::default(),
        type1: false,
        dt: DT,
    }
}

/// Three pendulums read through encoders of `counts` a revolution.
struct Pendulums {
    plants: [Plant; JOINTS],
    counts: u32,
}

impl Encoders for Pendulums {
    type Error = ();
    fn counts(&mut self) -> Result<[i32; JOINTS], ()> {
        let per = self.counts as f32 / core::f32::consts::TAU;
        Ok(self.plants.map(|p| (p.theta * per).floor() as i32))
    }
}

/// Outputs that keep the last torques written, and count the writes.
#[derive(Default)]
struct Written {
    tau: [f32; JOINTS],
    writes: u32,
}

impl TorqueOutputs for Written {
    type Error = ();
    fn set_torques(&mut self, tau: &[f32; JOINTS]) -> Result<(), ()> {
        self.tau = *tau;
        self.writes += 1;
        Ok(())
    }
}

struct Sines;
impl Setpoints for Sines {
    fn setpoints(&mut self, k: u32) -> [(f32, f32); JOINTS] {
        core::array::from_fn(|j| reference(j, k as f32 * DT))
    }
}

fn pendulums(counts: u32) -> Pendulums {
    Pendulums {
        plants: Workload::new().unwrap().plants,
        counts,
    }
}

#[test]
fn the_torques_are_the_controllers_on_the_measured_state_within_the_limit() {
    let cfg = BoardConfig {
        counts_per_rev: 4096,
        zero_rad: [0.1, -0.2, 0.0],
        velocity_filter_s: 2e-3,
        torque_limit_nm: 2.5,
    };
    let mut l = ControlLoop::new(&hello(), cfg).unwrap();
    // The independent computation: the same controllers fed by hand.
    let mut ctl = Controllers::new(&hello()).unwrap();
    let (mut rate, mut last, mut saturated) = ([0f32; JOINTS], None::<[i32; JOINTS]>, [false; 3]);
    let mut enc = pendulums(4096);
    let mut out = Written::default();
    let res = core::f32::consts::TAU / 4096.0;
    let mut limited = 0;
    for k in 0..3000u32 {
        let sp = Sines.setpoints(k);
        let c = enc.counts().unwrap();
        let q: [f32; JOINTS] = core::array::from_fn(|j| c[j] as f32 * res + cfg.zero_rad[j]);
        if let Some(p) = last {
            for j in 0..JOINTS {
                let raw = (c[j] - p[j]) as f32 * res / DT;
                rate[j] += (raw - rate[j]) * (DT / (2e-3 + DT));
            }
        }
        last = Some(c);
        let m = Measure {
            e: core::array::from_fn(|j| sp[j].0 - q[j]),
            de: core::array::from_fn(|j| sp[j].1 - rate[j]),
            saturated,
            tau_fb: None,
        };
        let want = ctl.step(&m).unwrap();
        let t = l.step(&mut enc, &mut out, sp).unwrap();
        for j in 0..JOINTS {
            let clamped = want.tau[j].clamp(-2.5, 2.5);
            assert_eq!(t.tau[j], clamped, "period {k} joint {j}");
            assert_eq!(out.tau[j], clamped);
            saturated[j] = clamped != want.tau[j];
            limited += usize::from(saturated[j]);
        }
        for (p, &tau) in enc.plants.iter_mut().zip(&out.tau) {
            p.step(tau, DT);
        }
    }
    assert!(limited > 0, "the limit binds in this run");
    // The limit's status froze learning on the joints it held.
    let frozen: u64 = l
        .controllers()
        .joints()
        .iter()
        .map(|c| c.stats().saturation_frozen)
        .sum();
    assert_eq!(
        frozen,
        limited as u64 - saturated.iter().filter(|&&s| s).count() as u64
    );
    assert_eq!(l.k, 3000);
}

#[test]
fn closed_on_quantized_encoders_the_network_beats_the_same_pd_alone() {
    // RMSE over the last 2 of 5 s, per joint: the loop, and the PD part
    // alone on the same encoders, filter and limit.
    let cfg = BoardConfig::default();
    let rmse = |network: bool| -> [f32; JOINTS] {
        let mut l = ControlLoop::new(&hello(), cfg).unwrap();
        let mut enc = pendulums(cfg.counts_per_rev);
        let mut out = Written::default();
        let (mut rate, mut last) = ([0f32; JOINTS], None::<[i32; JOINTS]>);
        let res = core::f32::consts::TAU / cfg.counts_per_rev as f32;
        let mut sum = [0f32; JOINTS];
        for k in 0..5000u32 {
            let sp = Sines.setpoints(k);
            if network {
                l.step(&mut enc, &mut out, sp).unwrap();
            } else {
                let c = enc.counts().unwrap();
                for j in 0..JOINTS {
                    let q = c[j] as f32 * res;
                    if let Some(p) = last {
                        let raw = (c[j] - p[j]) as f32 * res / DT;
                        rate[j] += (raw - rate[j]) * (DT / (cfg.velocity_filter_s + DT));
                    }
                    out.tau[j] = (80.0 * (sp[j].0 - q) + 5.0 * (sp[j].1 - rate[j]))
                        .clamp(-cfg.torque_limit_nm, cfg.torque_limit_nm);
                }
                last = Some(c);
            }
            for (p, &tau) in enc.plants.iter_mut().zip(&out.tau) {
                p.step(tau, DT);
            }
            if k >= 3000 {
                for j in 0..JOINTS {
                    let e = reference(j, (k + 1) as f32 * DT).0 - enc.plants[j].theta;
                    sum[j] += e * e;
                }
            }
        }
        sum.map(|s| (s / 2000.0).sqrt())
    };
    let (with, alone) = (rmse(true), rmse(false));
    for j in 0..JOINTS {
        assert!(
            with[j] < 0.5 * alone[j],
            "joint {j}: {with:?} against {alone:?}"
        );
    }
}

#[test]
fn the_rate_is_the_count_difference_through_the_filter_across_a_wrap() {
    /// Counts that move by `step` a period from `start`, wrapping.
    struct Ramp(i32, i32);
    impl Encoders for Ramp {
        type Error = ();
        fn counts(&mut self) -> Result<[i32; JOINTS], ()> {
            self.0 = self.0.wrapping_add(self.1);
            Ok([self.0; JOINTS])
        }
    }
    // K_P = 0: the PD part is K_D (q̇_d − q̇), the rate's error alone.
    let h = Hello {
        config: it2fnn::Config {
            kp: 0.0,
            ..it2fnn::Config::default()
        },
        ..hello()
    };
    let speed = 7.0 * core::f32::consts::TAU / (1 << 14) as f32 / DT;
    for filter in [0.0f32, 1e-3] {
        let cfg = BoardConfig {
            velocity_filter_s: filter,
            torque_limit_nm: 1e6,
            ..BoardConfig::default()
        };
        let mut l = ControlLoop::new(&h, cfg).unwrap();
        // The count wraps from i32::MAX to i32::MIN at period 71.
        let mut enc = Ramp(i32::MAX - 500, 7);
        let mut out = Written::default();
        // The filtered rate's error decays by τ/(τ + h) a period from the
        // first period's full error (no difference yet: rate 0).
        let decay = filter / (filter + DT);
        for k in 0..200 {
            let t = l.step(&mut enc, &mut out, [(0.0, speed); JOINTS]).unwrap();
            let rate_error = t.tau_pd[0] / 5.0;
            let want = speed * decay.powi(k);
            assert!(
                (rate_error - want).abs() <= 1e-4 * speed,
                "filter {filter}, period {k}: {rate_error} against {want}"
            );
        }
    }
}

#[test]
fn a_failing_board_stops_the_period_before_anything_is_written() {
    struct Broken;
    impl Encoders for Broken {
        type Error = &'static str;
        fn counts(&mut self) -> Result<[i32; JOINTS], &'static str> {
            Err("encoder 2: no signal")
        }
    }
    struct Refusing;
    impl TorqueOutputs for Refusing {
        type Error = u8;
        fn set_torques(&mut self, _: &[f32; JOINTS]) -> Result<(), u8> {
            Err(3)
        }
    }
    let mut l = ControlLoop::new(&hello(), BoardConfig::default()).unwrap();
    let mut out = Written::default();
    let e = l.step(&mut Broken, &mut out, [(0.0, 0.0); JOINTS]);
    assert_eq!(e, Err(LoopError::Encoders("encoder 2: no signal")));
    assert_eq!((out.writes, l.k), (0, 0));
    let e = l.step(&mut pendulums(1 << 14), &mut Refusing, [(0.0, 0.0); JOINTS]);
    assert_eq!(e, Err(LoopError::Outputs(3)));
    // A non-finite setpoint: the controllers refuse, nothing is written.
    let e = l.step(&mut pendulums(1 << 14), &mut out, [(f32::NAN, 0.0); JOINTS]);
    assert!(matches!(e, Err(LoopError::Controller(_))), "{e:?}");
    assert_eq!(out.writes, 0);
    // Out-of-range configurations, by field.
    for (cfg, field) in [
        (
            BoardConfig {
                counts_per_rev: 2,
                ..BoardConfig::default()
            },
            "counts_per_rev",
        ),
        (
            BoardConfig {
                velocity_filter_s: -1.0,
                ..BoardConfig::default()
            },
            "velocity_filter_s",
        ),
        (
            BoardConfig {
                torque_limit_nm: f32::INFINITY,
                ..BoardConfig::default()
            },
            "torque_limit_nm",
        ),
    ] {
        let e = ControlLoop::new(&hello(), cfg).unwrap_err();
        assert_eq!(e, ConfigError::Field(field));
    }
}

#[test]
fn run_waits_for_each_period_and_stops_on_a_timer_error() {
    /// A timer that elapses every third poll, and fails after `fail_at`
    /// periods.
    struct Ticks {
        polls: u32,
        periods: u32,
        fail_at: u32,
    }
    impl PeriodicTimer for Ticks {
        type Error = char;
        fn wait(&mut self) -> nb::Result<(), char> {
            self.polls += 1;
            if self.periods == self.fail_at {
                return Err(nb::Error::Other('x'));
            }
            if self.polls % 3 == 0 {
                self.periods += 1;
                Ok(())
            } else {
                Err(nb::Error::WouldBlock)
            }
        }
    }
    let mut l = ControlLoop::new(&hello(), BoardConfig::default()).unwrap();
    let mut t = Ticks {
        polls: 0,
        periods: 0,
        fail_at: u32::MAX,
    };
    let mut out = Written::default();
    l.run(
        &mut pendulums(1 << 14),
        &mut out,
        &mut t,
        &mut Sines,
        Some(10),
    )
    .unwrap();
    assert_eq!((l.k, out.writes, t.polls), (10, 10, 30));
    let mut t = Ticks {
        polls: 0,
        periods: 0,
        fail_at: 4,
    };
    let e = l.run(&mut pendulums(1 << 14), &mut out, &mut t, &mut Sines, None);
    assert_eq!(e, Err(LoopError::Timer('x')));
}
