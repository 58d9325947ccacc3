//! Any input sequence: every accepted step returns finite outputs, every
//! refused one leaves the controller exactly as it was (its `Debug` text,
//! which prints every float exactly, compared).
use it2fnn::{Config, Feedback, MAX_DT_S, Slit2fnn};
use proptest::prelude::*;

fn extreme() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1.0f64..1.0,
        -1e3f64..1e3,
        Just(0.0),
        Just(1e-300),
        Just(1e306),
        Just(-2e306),
        Just(1e308),
        Just(f64::MAX),
        Just(f64::INFINITY),
        Just(f64::NAN),
        Just(f64::MIN_POSITIVE),
        any::<f64>(),
    ]
}

fn step_dt() -> impl Strategy<Value = f64> {
    prop_oneof![
        1e-4f64..2e-3,
        Just(1.0),
        Just(1.0000001),
        Just(1e307),
        Just(0.0),
        Just(-1e-3),
        extreme()
    ]
}

#[test]
fn the_issues_examples_are_refused_or_bounded() {
    let mut c = Slit2fnn::<f64>::new(Config::default()).unwrap();
    let before = format!("{c:?}");
    assert!(c.step(0.01, 0.0, 1e307).is_err(), "dt of 1e307 s");
    assert!(c.step(0.01, 0.0, 1000.0).is_err(), "dt of 1000 s");
    assert_eq!(format!("{c:?}"), before, "refused steps change nothing");
    // K_P e = 1.6e308 is finite, the network's torque beside it is not
    // allowed to overflow what is applied.
    match c.step(2e306, 0.0, 1e-3) {
        Ok(o) => assert!(o.tau.is_finite() && o.tau_nn.is_finite()),
        Err(_) => assert_eq!(format!("{c:?}"), before),
    }
    assert!(
        c.step(0.01, 0.0, MAX_DT_S).is_ok(),
        "1 s is the longest step"
    );
    let o = c.step(0.01, 0.0, 1e-3).unwrap();
    assert!(o.tau.abs() < 1e3, "{o:?}");
}

proptest! {
    // A fixed seed: the test command sees the same sequences every run
    // (the `controller` fuzz target explores; PROPTEST_CASES=5000 passed).
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(1),
        ..ProptestConfig::default()
    })]
    #[test]
    fn accepted_steps_are_finite_and_refused_ones_change_nothing(
        steps in prop::collection::vec((extreme(), extreme(), step_dt(), extreme(), any::<bool>(), any::<bool>()), 1..60),
        beta in prop_oneof![Just(2.0), 0.01f64..50.0],
    ) {
        let cfg = Config { beta, ..Config::default() };
        let mut c = Slit2fnn::<f64>::new(cfg).unwrap();
        for (e, de, dt, tau_fb, feedback, saturated) in steps {
            let before = format!("{c:?}");
            if feedback {
                match c.step_feedback(Feedback { e, de, tau_fb, saturated }, dt) {
                    Ok(nn) => prop_assert!(nn.is_finite() && (tau_fb - nn).is_finite()),
                    Err(_) => prop_assert_eq!(format!("{c:?}"), before),
                }
            } else {
                match c.step(e, de, dt) {
                    Ok(o) => prop_assert!(o.tau.is_finite() && o.tau_pd.is_finite() && o.tau_nn.is_finite(), "{:?}", o),
                    Err(_) => prop_assert_eq!(format!("{c:?}"), before),
                }
            }
            // The learned consequents stay within their bound.
            let fmax = c.config().guards.f_max;
            prop_assert!(c.params().f.iter().flatten().all(|f| f.is_finite() && f.abs() <= fmax));
        }
    }
}
