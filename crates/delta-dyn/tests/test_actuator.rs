//! The actuator and the drive: a quantized encoder reports only counts and
//! rates from their differences; the delay shifts the applied torque by
//! exactly its periods; saturation and slew bound the applied torque; a
//! drive running the paper's PD beside SLIT2FNN is the paper's controller
//! bit for bit; the drive runs at its own rate; the drive's saturation
//! status keeps learning from winding up; bad values name their field.

use delta_dyn::control::{
    ControlInput, ControlOutput, Controller, ControllerKind, ControllerSpec, Pd, PdGains,
};
use delta_dyn::sim::{
    Actuator, Cancel, Drive, Noise, NullSink, Preset, Recorder, Report, RunSpec, Sample,
};
use delta_dyn::{Error, Vector3};

/// A controller that records what it saw and what it commanded.
struct Spy<C> {
    inner: C,
    seen: Vec<(Vector3<f64>, Vector3<f64>)>,
    commands: Vec<Vector3<f64>>,
}

impl<C: Controller> Spy<C> {
    fn new(inner: C) -> Self {
        Self {
            inner,
            seen: Vec::new(),
            commands: Vec::new(),
        }
    }
}

impl<C: Controller> Controller for Spy<C> {
    fn name(&self) -> &str {
        "spy"
    }
    fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
        self.seen.push((i.q, i.qd));
        let out = self.inner.control(i)?;
        self.commands.push(out.tau);
        Ok(out)
    }
    fn reset(&mut self) {}
}

fn run(spec: RunSpec) -> (Report, Vec<Sample>) {
    let mut rec = Recorder::new();
    let r = spec
        .validate()
        .unwrap()
        .run(&mut rec, &Cancel::new())
        .unwrap();
    (r, rec.samples)
}

/// `spec` run by the paper's PD behind a [`Spy`]: what it saw and
/// commanded, and the run's samples.
fn run_spied(spec: RunSpec) -> (Spy<Pd>, Recorder) {
    let mut spy = Spy::new(Pd::new(PdGains::default()).unwrap());
    let mut rec = Recorder::new();
    spec.validate()
        .unwrap()
        .run_with(&mut spy, None, &mut rec, &Cancel::new())
        .unwrap();
    (spy, rec)
}

fn with_actuator(a: Actuator, preset: Preset) -> RunSpec {
    RunSpec {
        actuator: Some(a),
        ..RunSpec::preset(preset)
    }
}

fn largest_f(s: &Sample) -> f64 {
    s.learning
        .unwrap()
        .iter()
        .map(|j| j.f[0].abs().max(j.f[1].abs()))
        .fold(0.0, f64::max)
}

#[test]
fn a_quantized_encoder_reports_only_counts_and_their_differences() {
    for counts in [1 << 10, 1 << 14, 5000] {
        let spec = RunSpec {
            // Sensor noise is added before the encoder: still on the grid.
            noise: Some(Noise::from_q_std(1e-4)),
            ..with_actuator(
                Actuator {
                    encoder_counts: Some(counts),
                    ..Actuator::default()
                },
                Preset::Sim1,
            )
        };
        let res = 2.0 * std::f64::consts::PI / f64::from(counts);
        let dt = spec.dt_s;
        let mut spy = Spy::new(Pd::new(PdGains::default()).unwrap());
        let r = spec
            .validate()
            .unwrap()
            .run_with(&mut spy, None, &mut NullSink, &Cancel::new())
            .unwrap();
        assert_eq!(spy.seen.len(), 8000);
        for (k, (q, qd)) in spy.seen.iter().enumerate() {
            for j in 0..3 {
                let n = q[j] / res;
                assert!(
                    (n - n.round()).abs() < 1e-6,
                    "{counts} counts, step {k}, joint {j}: {} is off the grid",
                    q[j]
                );
                let want = if k == 0 {
                    0.0
                } else {
                    (q[j] - spy.seen[k - 1].0[j]) / dt
                };
                assert_eq!(qd[j], want, "the rate is the difference of two counts");
                // A rate from counts is a multiple of res/dt.
                let m = qd[j] * dt / res;
                assert!((m - m.round()).abs() < 1e-6);
            }
        }
        // The loop still tracks about as PD does with exact angles (the
        // error is mostly PD's own, the count 2π/1024 ≈ 6.1 mrad at most).
        let ideal = run(RunSpec {
            controller: ControllerKind::Pd.default_spec(),
            ..RunSpec::preset(Preset::Sim1)
        })
        .0;
        for j in 0..3 {
            let (got, want) = (r.metrics.rmse.joint_rad[j], ideal.metrics.rmse.joint_rad[j]);
            assert!((got - want).abs() < 0.1 * want, "{counts}: {got} vs {want}");
        }
    }
}

#[test]
fn the_delay_shifts_the_applied_torque_by_exactly_its_periods() {
    for k in [1usize, 3, 10] {
        let spec = with_actuator(
            Actuator {
                delay_periods: k as u32,
                ..Actuator::default()
            },
            Preset::Sim1,
        );
        let (spy, rec) = run_spied(spec);
        for (n, s) in rec.samples.iter().enumerate() {
            let want = if n < k {
                Vector3::zeros()
            } else {
                spy.commands[n - k]
            };
            assert_eq!(s.tau, want, "delay {k}, step {n}");
        }
    }
    // And it is a delay, not a no-op: the delayed loop tracks worse.
    let ideal = run(RunSpec::preset(Preset::Sim1)).0;
    let late = run(with_actuator(
        Actuator {
            delay_periods: 3,
            ..Actuator::default()
        },
        Preset::Sim1,
    ))
    .0;
    assert!(late.metrics.rmse.joint_rad[0] > ideal.metrics.rmse.joint_rad[0]);
}

/// The measurement latency: the controller sees the plant's state of
/// exactly that many periods before (the first state until then); the
/// command latency: the applied torque is the command of that many
/// periods before (zero until then).
#[test]
fn the_latencies_shift_the_measurement_and_the_command_by_their_periods() {
    for m in [1usize, 3] {
        let spec = with_actuator(
            Actuator {
                measurement_delay_periods: m as u32,
                ..Actuator::default()
            },
            Preset::Sim1,
        );
        let (spy, rec) = run_spied(spec);
        for (n, (q, qd)) in spy.seen.iter().enumerate() {
            let s = &rec.samples[n.saturating_sub(m)];
            assert_eq!((*q, *qd), (s.q, s.qd), "measurement latency {m}, step {n}");
        }
        // The applied torque is the command of the step (no command latency).
        for (n, s) in rec.samples.iter().enumerate() {
            assert_eq!(s.tau, spy.commands[n]);
        }
    }
    for c in [1usize, 2] {
        let spec = with_actuator(
            Actuator {
                command_delay_periods: c as u32,
                ..Actuator::default()
            },
            Preset::Sim1,
        );
        let (spy, rec) = run_spied(spec);
        for (n, s) in rec.samples.iter().enumerate() {
            let want = if n < c {
                Vector3::zeros()
            } else {
                spy.commands[n - c]
            };
            assert_eq!(s.tau, want, "command latency {c}, step {n}");
            // The measurement is the plant's own state.
            assert_eq!(spy.seen[n], (s.q, s.qd));
        }
    }
}

/// The latencies act on the drive's own loop, not only on the network's
/// torque (as `delay_periods` does): a drive alone tracks differently with
/// either; `delay_periods` leaves it as it was.
#[test]
fn the_latencies_reach_a_drive_alone() {
    let alone = |a: Actuator| {
        run(RunSpec {
            drive: Some(Drive {
                ticks: 4,
                ..Drive::default()
            }),
            controller: ControllerKind::None.default_spec(),
            ..with_actuator(a, Preset::Sim3)
        })
        .0
        .metrics
        .rmse
        .joint_rad
    };
    let base = alone(Actuator::default());
    let network_delay = alone(Actuator {
        delay_periods: 1,
        ..Actuator::default()
    });
    assert_eq!(
        network_delay, base,
        "delay_periods delays only the controller beside the drive"
    );
    for a in [
        Actuator {
            measurement_delay_periods: 1,
            ..Actuator::default()
        },
        Actuator {
            command_delay_periods: 1,
            ..Actuator::default()
        },
    ] {
        let late = alone(a);
        for j in 0..3 {
            // With the paper's PD gains one period moves the RMSE by under
            // 0.1 % (docs/RETROFIT.md): a change, not a large one.
            assert_ne!(late[j], base[j], "{a:?}: joint {j}");
        }
    }
}

#[test]
fn saturation_and_slew_bound_the_applied_torque() {
    let (limit, slew) = (6.0, 500.0);
    let spec = with_actuator(
        Actuator {
            torque_limit_nm: Some(limit),
            slew_nm_per_s: Some(slew),
            ..Actuator::default()
        },
        Preset::Sim3,
    );
    let dt = spec.dt_s;
    let (r, samples) = run(spec);
    let mut prev: Vector3<f64> = Vector3::zeros();
    for s in &samples {
        for j in 0..3 {
            assert!(s.tau[j].abs() <= limit, "t = {}: {}", s.t, s.tau[j]);
            assert!(
                (s.tau[j] - prev[j]).abs() <= slew * dt * (1.0 + 1e-12),
                "t = {}: a step of {}",
                s.t,
                s.tau[j] - prev[j]
            );
        }
        prev = s.tau;
    }
    let a = r.actuator.expect("a run with an actuator reports it");
    assert!(a.limited_periods.iter().all(|&n| n > 0), "{a:?}");
    assert!(a.peak_command_nm[0] > limit);
    // Without limits the same run asks less than the limit of nobody: the
    // statistics come from the limits, not from the bookkeeping.
    let free = run(with_actuator(Actuator::default(), Preset::Sim3)).0;
    assert_eq!(free.actuator.unwrap().limited_periods, [0; 3]);
    assert!(run(RunSpec::preset(Preset::Sim3)).0.actuator.is_none());
}

#[test]
fn a_drive_running_the_papers_pd_is_the_papers_controller_bit_for_bit() {
    for preset in [Preset::Sim1, Preset::Sim2, Preset::Sim3] {
        for kind in [ControllerKind::Slit2fnn, ControllerKind::T1fnn] {
            let plain = RunSpec {
                controller: kind.default_spec(),
                ..RunSpec::preset(preset)
            };
            let retrofit = RunSpec {
                drive: Some(Drive::default()),
                ..plain.clone()
            };
            let (a, sa) = run(plain);
            let (b, sb) = run(retrofit);
            assert_eq!(sa.len(), sb.len());
            for (x, y) in sa.iter().zip(&sb) {
                let same = x.q == y.q
                    && x.qd == y.qd
                    && x.tau == y.tau
                    && x.tau_pd == y.tau_pd
                    && x.tau_nn == y.tau_nn
                    && x.learning == y.learning;
                assert!(same, "{preset:?} {kind:?} at t = {}", x.t);
            }
            assert_eq!(a.metrics, b.metrics, "{preset:?} {kind:?}");
            assert_eq!(a.guard_counts, b.guard_counts);
        }
    }
}

#[test]
fn the_drive_runs_at_its_own_rate() {
    // A 4 kHz drive alone under a 1 kHz controller that adds nothing is
    // PD at 4 kHz.
    let drive_alone = RunSpec {
        controller: ControllerSpec::None {},
        drive: Some(Drive {
            ticks: 4,
            ..Drive::default()
        }),
        ..RunSpec::preset(Preset::Sim1)
    };
    let fast_pd = RunSpec {
        controller: ControllerKind::Pd.default_spec(),
        dt_s: 0.25e-3,
        ..RunSpec::preset(Preset::Sim1)
    };
    let slow_pd = RunSpec {
        controller: ControllerKind::Pd.default_spec(),
        ..RunSpec::preset(Preset::Sim1)
    };
    let (_, d) = run(drive_alone);
    let (_, f) = run(fast_pd);
    let (_, s) = run(slow_pd);
    assert_eq!(f.len(), 4 * d.len());
    let mut worst: f64 = 0.0;
    let mut vs_slow: f64 = 0.0;
    for (k, x) in d.iter().enumerate() {
        // Same times up to rounding of t = k·dt.
        worst = worst.max((x.q - f[4 * k].q).amax());
        vs_slow = vs_slow.max((x.q - s[k].q).amax());
    }
    assert!(worst < 1e-9, "drive at 4 kHz vs PD at 4 kHz: {worst}");
    // ... and not PD at 1 kHz (the comparison can tell the rates apart).
    assert!(vs_slow > 1e3 * worst.max(1e-12), "{vs_slow} vs {worst}");
}

#[test]
fn the_drive_alone_is_pd_and_a_switch_adds_the_network_to_it() {
    // `none` beside a PD drive is the PD controller.
    let (a, sa) = run(RunSpec {
        controller: ControllerSpec::None {},
        drive: Some(Drive::default()),
        ..RunSpec::preset(Preset::Sim1)
    });
    let (b, sb) = run(RunSpec {
        controller: ControllerKind::Pd.default_spec(),
        ..RunSpec::preset(Preset::Sim1)
    });
    assert_eq!(a.metrics, b.metrics);
    assert!(sa.iter().zip(&sb).all(|(x, y)| x.tau == y.tau));
    // With a drive, the switch of sim 2 does not add a second PD before it.
    let (_, s) = run(RunSpec {
        drive: Some(Drive::default()),
        ..RunSpec::preset(Preset::Sim2)
    });
    for x in s.iter().filter(|x| x.t < 8.0 - 1e-9) {
        assert_eq!(x.tau, x.tau_pd, "t = {}: the drive alone", x.t);
        assert_eq!(x.tau_nn, Vector3::zeros());
    }
}

#[test]
fn the_saturation_report_keeps_learning_from_winding_up() {
    // A 4 N·m limit binds from the payload step (4 s) to the end: the
    // commands reach 60–80 N·m.
    let at = |report_saturation| {
        with_actuator(
            Actuator {
                torque_limit_nm: Some(4.0),
                report_saturation,
                ..Actuator::default()
            },
            Preset::Sim3,
        )
    };
    let (r_on, on) = run(at(true));
    let (r_off, off) = run(at(false));
    let f = |s: &[Sample], t: f64| largest_f(s.iter().find(|x| x.t >= t).unwrap());
    let a = r_on.actuator.unwrap();
    assert!(
        a.limited_periods.iter().all(|&n| n > 3000),
        "binds for seconds: {a:?}"
    );
    // Measured: with the report |f| stays 4.00 N·m from 6 s to 8 s; without
    // it grows 8.2 → 12.8 N·m.
    assert!((f(&on, 7.99) - f(&on, 6.0)).abs() < 0.05 * f(&on, 6.0));
    assert!(f(&off, 7.99) > 1.3 * f(&off, 6.0));
    assert!(f(&off, 7.99) > 2.0 * f(&on, 7.99));
    let frozen = r_on.guard_counts.unwrap().saturation_frozen;
    assert!(frozen > 3000, "{frozen} frozen steps");
    assert_eq!(r_off.guard_counts.unwrap().saturation_frozen, 0);
}

#[test]
fn bad_actuator_and_drive_values_name_their_field() {
    let base = RunSpec::preset(Preset::Sim1);
    let cases: Vec<(RunSpec, &str)> = vec![
        (
            with_actuator(
                Actuator {
                    torque_limit_nm: Some(-1.0),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "torque_limit_nm",
        ),
        (
            with_actuator(
                Actuator {
                    torque_limit_nm: Some(f64::NAN),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "torque_limit_nm",
        ),
        (
            with_actuator(
                Actuator {
                    slew_nm_per_s: Some(0.0),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "slew_nm_per_s",
        ),
        (
            with_actuator(
                Actuator {
                    encoder_counts: Some(1),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "encoder_counts",
        ),
        (
            with_actuator(
                Actuator {
                    velocity_filter_s: Some(1e-3),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "velocity_filter_s` = 0.001 is outside (0, 1] s with encoder_counts set",
        ),
        (
            with_actuator(
                Actuator {
                    encoder_counts: Some(1 << 14),
                    velocity_filter_s: Some(0.0),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "velocity_filter_s",
        ),
        (
            with_actuator(
                Actuator {
                    encoder_counts: Some(1 << 14),
                    velocity_filter_s: Some(f64::INFINITY),
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "velocity_filter_s",
        ),
        (
            with_actuator(
                Actuator {
                    measurement_delay_periods: 1001,
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "measurement_delay_periods",
        ),
        (
            with_actuator(
                Actuator {
                    command_delay_periods: 5000,
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "command_delay_periods",
        ),
        (
            with_actuator(
                Actuator {
                    delay_periods: 1001,
                    ..Actuator::default()
                },
                Preset::Sim1,
            ),
            "delay_periods",
        ),
        (
            RunSpec {
                drive: Some(Drive {
                    ticks: 0,
                    ..Drive::default()
                }),
                ..base.clone()
            },
            "drive ticks",
        ),
        (
            RunSpec {
                drive: Some(Drive {
                    controller: ControllerKind::Slit2fnn.default_spec(),
                    ..Drive::default()
                }),
                ..base.clone()
            },
            "drive controller",
        ),
        (
            RunSpec {
                drive: Some(Drive {
                    controller: ControllerSpec::Pd(PdGains { kp: -1.0, kd: 5.0 }),
                    ..Drive::default()
                }),
                ..base.clone()
            },
            "kp",
        ),
    ];
    for (spec, field) in cases {
        let e = spec.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

/// The docs' realistic PID drive (docs/RETROFIT.md: 4 kHz, 14 bits, K_D 5,
/// a 7 N·m limit, a 2000 N·m/s slew): the raw difference of counts makes
/// its command chatter to several times the limit; the velocity filter
/// (1 ms) brings the peak command down and the tracking error with it.
#[test]
fn the_velocity_filter_calms_a_realistic_pid_drive() {
    let spec = |filter: Option<f64>| RunSpec {
        drive: Some(Drive {
            controller: ControllerSpec::Pid(delta_dyn::control::PidGains {
                kp: 80.0,
                kd: 5.0,
                ki: 50.0,
                ..delta_dyn::control::PidGains::default()
            }),
            ticks: 4,
            ..Drive::default()
        }),
        controller: ControllerKind::None.default_spec(),
        ..with_actuator(
            Actuator {
                torque_limit_nm: Some(7.0),
                slew_nm_per_s: Some(2000.0),
                encoder_counts: Some(1 << 14),
                velocity_filter_s: filter,
                delay_periods: 1,
                ..Actuator::default()
            },
            Preset::Sim3,
        )
    };
    let (raw, _) = run(spec(None));
    let (filtered, _) = run(spec(Some(1e-3)));
    let (a, b) = (raw.actuator.unwrap(), filtered.actuator.unwrap());
    for j in 1..3 {
        assert!(
            b.peak_command_nm[j] < 0.7 * a.peak_command_nm[j],
            "joint {j}: peak {} against {}",
            b.peak_command_nm[j],
            a.peak_command_nm[j]
        );
        let (f, r) = (
            filtered.metrics.rmse.joint_rad[j],
            raw.metrics.rmse.joint_rad[j],
        );
        assert!(f < 0.8 * r, "joint {j}: RMSE {f} against {r}");
    }
}

#[test]
fn actuator_and_drive_sections_round_trip_and_old_descriptions_read() {
    let text = "duration_s = 1.0\n\
                [actuator]\ntorque_limit_nm = 12.0\nencoder_counts = 16384\ndelay_periods = 1\n\
                [drive]\nticks = 4\n[drive.controller]\nkind = \"pid\"\nkp = 80.0\nkd = 5.0\nki = 50.0\n";
    let s = RunSpec::from_toml_str(text).unwrap();
    let a = s.actuator.unwrap();
    assert_eq!(a.torque_limit_nm, Some(12.0));
    assert_eq!(a.encoder_counts, Some(16384));
    assert_eq!(a.delay_periods, 1);
    assert!(a.report_saturation, "default");
    assert_eq!(a.slew_nm_per_s, None);
    let d = s.drive.unwrap();
    assert_eq!(d.ticks, 4);
    assert_eq!(d.controller.kind(), ControllerKind::Pid);
    assert_eq!(RunSpec::from_toml_str(&s.to_toml().unwrap()).unwrap(), s);
    assert_eq!(RunSpec::from_json_str(&s.to_json()).unwrap(), s);
    s.validate().unwrap();
    // Unknown keys in the new sections are errors, as everywhere.
    assert!(RunSpec::from_toml_str("[actuator]\ntorque_limit = 3.0\n").is_err());
    // A description without the sections is the ideal actuator, no drive.
    let old = RunSpec::from_toml_str("duration_s = 1.0\n").unwrap();
    assert_eq!((old.actuator, old.drive), (None, None));
}

/// Beside a PID drive with `learn_from_pd`, the controller learns from the
/// drive's proportional and derivative parts alone: what it is given is
/// `K_P e + K_D ė` of the drive's own gains on what it measured, not the
/// command with the integral; the plant still gets the whole command. A
/// PD drive (no integral) is unchanged by it, bit for bit.
#[test]
fn learning_from_the_drives_pd_part_leaves_out_its_integral() {
    /// Records the drive's command the controller is given.
    struct Given(Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>);
    impl Controller for Given {
        fn name(&self) -> &str {
            "given"
        }
        fn control(&mut self, i: &ControlInput<'_>) -> Result<ControlOutput, Error> {
            self.0.push((i.e(), i.de(), i.tau_fb.unwrap()));
            Ok(ControlOutput::default())
        }
        fn reset(&mut self) {}
    }
    let gains = delta_dyn::control::PidGains::default();
    let spec = |learn_from_pd, controller| RunSpec {
        duration_s: 2.0,
        drive: Some(Drive {
            controller,
            learn_from_pd,
            ..Drive::default()
        }),
        ..RunSpec::preset(Preset::Sim3)
    };
    let given = |s: RunSpec| {
        let mut g = Given(Vec::new());
        let v = s.validate().unwrap();
        v.run_with(&mut g, None, &mut Recorder::new(), &Cancel::new())
            .unwrap();
        g.0
    };
    let pid = ControllerSpec::Pid(gains);
    let (pd_part, whole) = (given(spec(true, pid)), given(spec(false, pid)));
    let mut integral_seen = 0;
    for (k, ((e, de, fb), (_, _, all))) in pd_part.iter().zip(&whole).enumerate() {
        let want = e * gains.kp + de * gains.kd;
        assert!((fb - want).amax() < 1e-9, "step {k}: {fb} against {want}");
        integral_seen += usize::from((all - fb).amax() > 1e-6);
    }
    assert!(
        integral_seen > 1000,
        "the PID's integral is in the whole command"
    );
    let pd = ControllerSpec::Pd(delta_dyn::control::PdGains::default());
    assert_eq!(given(spec(true, pd)), given(spec(false, pd)));
}
