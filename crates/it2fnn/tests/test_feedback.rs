//! Feedback-error learning beside an existing controller: `step` (and
//! `step_with_saturation`) is `step_feedback` with the controller's own
//! PD, bit for bit; learning freezes while the actuator saturates
//! (anti-windup), and `f_max` bounds the consequents. A pendulum whose torque limit binds for seconds shows
//! both with and without.
use it2fnn::{Config, Error, Feedback, Guards, Slit2fnn};

/// Inputs of a wandering error: e, ė, dt.
fn inputs(n: usize) -> impl Iterator<Item = (f64, f64)> {
    (0..n).map(|k| {
        let t = k as f64 * 1e-3;
        (
            0.03 * (1.7 * t).sin() + 0.01 * (13.0 * t).cos(),
            0.05 * (1.7 * t).cos() - 0.13 * (13.0 * t).sin(),
        )
    })
}

#[test]
fn step_is_step_feedback_with_its_own_pd_to_the_bit() {
    let cfg = Config::default();
    for type1 in [false, true] {
        let make = || {
            if type1 {
                Slit2fnn::<f64, 3, 2>::new_type1(cfg).unwrap()
            } else {
                Slit2fnn::<f64, 3, 2>::new(cfg).unwrap()
            }
        };
        let (mut a, mut b) = (make(), make());
        for (e, de) in inputs(5000) {
            let o = a.step(e, de, 1e-3).unwrap();
            let tau_fb = cfg.kp * e + cfg.kd * de;
            let nn = b
                .step_feedback(
                    Feedback {
                        e,
                        de,
                        tau_fb,
                        saturated: false,
                    },
                    1e-3,
                )
                .unwrap();
            assert_eq!(o.tau_nn.to_bits(), nn.to_bits());
            assert_eq!(o.tau_pd.to_bits(), tau_fb.to_bits());
        }
        assert_eq!(a.snapshot(), b.snapshot());
    }
    // f32, the firmware's type, the same.
    let (mut a, mut b) = (
        Slit2fnn::<f32>::new(Config::default()).unwrap(),
        Slit2fnn::<f32>::new(Config::default()).unwrap(),
    );
    for (e, de) in inputs(3000) {
        let (e, de) = (e as f32, de as f32);
        let o = a.step(e, de, 1e-3).unwrap();
        let nn = b
            .step_feedback(
                Feedback {
                    e,
                    de,
                    tau_fb: 80.0 * e + 5.0 * de,
                    saturated: false,
                },
                1e-3,
            )
            .unwrap();
        assert_eq!(o.tau_nn.to_bits(), nn.to_bits());
    }
}

#[test]
fn step_with_saturation_is_step_feedback_with_its_own_pd_and_the_flag() {
    let cfg = Config::default();
    let mut a = Slit2fnn::<f64, 2, 3>::new(cfg).unwrap();
    let mut b = a.clone();
    let mut frozen = 0;
    for (k, (e, de)) in inputs(5000).enumerate() {
        // Saturated in bursts, as an actuator at its limit is.
        let saturated = (k / 50) % 3 == 1;
        frozen += u64::from(saturated);
        let o = a.step_with_saturation(e, de, 1e-3, saturated).unwrap();
        let tau_fb = cfg.kp * e + cfg.kd * de;
        let nn = b
            .step_feedback(
                Feedback {
                    e,
                    de,
                    tau_fb,
                    saturated,
                },
                1e-3,
            )
            .unwrap();
        assert_eq!(o.tau_nn.to_bits(), nn.to_bits());
        assert_eq!(o.tau_pd.to_bits(), tau_fb.to_bits());
        assert_eq!(o.tau.to_bits(), (tau_fb - nn).to_bits());
    }
    assert_eq!(a.snapshot(), b.snapshot());
    assert_eq!(a.stats().saturation_frozen, frozen);
}

#[test]
fn bad_feedback_is_an_error_and_changes_nothing() {
    let mut c = Slit2fnn::<f64>::new(Config::default()).unwrap();
    for (e, de) in inputs(100) {
        c.step(e, de, 1e-3).unwrap();
    }
    let before = c.snapshot();
    for (fb, dt, name) in [
        (
            Feedback {
                e: 0.01,
                de: 0.0,
                tau_fb: f64::NAN,
                saturated: false,
            },
            1e-3,
            "tau_fb",
        ),
        (
            Feedback {
                e: 0.01,
                de: 0.0,
                tau_fb: f64::INFINITY,
                saturated: true,
            },
            1e-3,
            "tau_fb",
        ),
        (
            Feedback {
                e: f64::NAN,
                de: 0.0,
                tau_fb: 1.0,
                saturated: false,
            },
            1e-3,
            "e",
        ),
        (
            Feedback {
                e: 0.01,
                de: 0.0,
                tau_fb: 1.0,
                saturated: false,
            },
            0.0,
            "dt",
        ),
    ] {
        match c.step_feedback(fb, dt) {
            Err(Error::InvalidInput { input, .. }) => assert_eq!(input, name),
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(c.snapshot(), before, "{name}: state unchanged");
    }
}

/// A 1-DOF arm (m 1 kg, l 0.3 m, viscous 0.1) held by a drive's PD
/// (80/5) at 1.2 rad, where gravity needs 2.8 N·m, through an actuator
/// limited to `limit` N·m, with the network beside the drive. Returns
/// the largest |f| by 2.5 s and by 5 s, and the final guard counters.
fn saturating_pendulum(
    guards: Guards<f64>,
    anti_windup: bool,
    limit: f64,
) -> (f64, f64, it2fnn::GuardStats) {
    let mut net = Slit2fnn::<f64>::new(Config {
        guards,
        ..Config::default()
    })
    .unwrap();
    let (m, l, g, b, dt) = (1.0, 0.3, 9.81, 0.1, 1e-3);
    let (mut th, mut om, mut saturated) = (0.0f64, 0.0f64, false);
    let mut worst = [0.0f64; 2];
    for k in 0..5000 {
        let (e, de) = (1.2 - th, -om);
        let tau_fb = 80.0 * e + 5.0 * de;
        let fb = Feedback {
            e,
            de,
            tau_fb,
            saturated: anti_windup && saturated,
        };
        let tau_nn = net.step_feedback(fb, dt).unwrap();
        let commanded = tau_fb - tau_nn;
        let applied = commanded.clamp(-limit, limit);
        saturated = applied != commanded;
        om += dt * (applied - m * g * l * th.sin() - b * om) / (m * l * l);
        th += dt * om;
        let f = net
            .params()
            .f
            .iter()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        worst[usize::from(k >= 2500)] = worst[usize::from(k >= 2500)].max(f);
    }
    (worst[0], worst[0].max(worst[1]), *net.stats())
}

#[test]
fn anti_windup_keeps_the_consequents_bounded_where_they_wind_up_without() {
    // The limit (1.5 N·m) binds all the time: the arm cannot reach 1.2 rad.
    let (half, wound, stats) = saturating_pendulum(Guards::default(), false, 1.5);
    eprintln!("without anti-windup: max |f| {half:.2} by 2.5 s, {wound:.2} by 5 s");
    assert!(
        wound > 5.0 && wound > 1.8 * half,
        "winds up linearly: {half} then {wound}"
    );
    assert_eq!(stats.saturation_frozen, 0);
    let (_, bounded, stats) = saturating_pendulum(Guards::default(), true, 1.5);
    eprintln!(
        "with anti-windup: max |f| {bounded:.3}, {} steps frozen",
        stats.saturation_frozen
    );
    assert!(bounded < 1.0, "{bounded}");
    assert!(stats.saturation_frozen > 4900, "{stats:?}");
    // Without saturation, anti-windup changes nothing.
    let free = saturating_pendulum(Guards::default(), false, 1e9);
    let guarded = saturating_pendulum(Guards::default(), true, 1e9);
    assert_eq!(free.1, guarded.1);
    assert_eq!(guarded.2.saturation_frozen, 0);
}

#[test]
fn f_max_bounds_the_consequents_and_counts() {
    let guards = Guards {
        f_max: 2.0,
        ..Guards::default()
    };
    let (_, worst, stats) = saturating_pendulum(guards, false, 1.5);
    assert!(worst <= 2.0, "{worst}");
    assert!(stats.f_bounded > 0);
    // The default never binds in the pendulum that needs no more than the
    // actuator gives.
    let (_, _, free) = saturating_pendulum(Guards::default(), false, 1e9);
    assert_eq!(free.f_bounded, 0);
    let bad = Config {
        guards: Guards {
            f_max: 0.0,
            ..Guards::default()
        },
        ..Config::default()
    };
    assert!(matches!(
        Slit2fnn::<f64>::new(bad),
        Err(Error::InvalidConfig {
            field: "guards.f_max",
            ..
        })
    ));
}
