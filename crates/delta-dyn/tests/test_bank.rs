//! Banks of any number of joints' controllers against each joint's own
//! controller stepped alone.

use delta_dyn::Error;
use delta_dyn::control::{FeedbackBank, JointBank, PidGains};
use it2fnn::{Config, Feedback, Output, Slit2fnn};

/// A small deterministic generator (xorshift), values in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Joint `k`'s configuration: each joint its own gains and β.
fn config(k: usize) -> Config<f64> {
    Config {
        kp: 50.0 + 10.0 * k as f64,
        kd: 3.0 + k as f64,
        beta: 0.5 + 0.1 * k as f64,
        ..Config::default()
    }
}

#[test]
fn a_bank_of_any_size_steps_as_its_joints_alone_bit_for_bit() {
    for n in [1, 2, 3, 4, 5, 6, 7, 8, 9, 13] {
        let alone: Vec<Slit2fnn<f64>> = (0..n)
            .map(|k| {
                if k % 3 == 2 {
                    Slit2fnn::new_type1(config(k)).unwrap()
                } else {
                    Slit2fnn::new(config(k)).unwrap()
                }
            })
            .collect();
        let mut bank = JointBank::new(alone.clone()).unwrap();
        let mut alone = alone;
        let mut r = Rng(0x9e37_79b9 + n as u64);
        let mut out = vec![Output::default(); n];
        let mut tau_nn = vec![0.0; n];
        for step in 0..400 {
            let e: Vec<f64> = (0..n).map(|_| 0.05 * r.next()).collect();
            let de: Vec<f64> = (0..n).map(|_| 0.5 * r.next()).collect();
            let sat: Vec<bool> = (0..n).map(|_| r.next() > 0.95).collect();
            if step % 2 == 0 {
                bank.step(&e, &de, 1e-3, &sat, &mut out).unwrap();
                for k in 0..n {
                    let o = alone[k]
                        .step_with_saturation(e[k], de[k], 1e-3, sat[k])
                        .unwrap();
                    assert_eq!(o.tau.to_bits(), out[k].tau.to_bits(), "n {n} joint {k}");
                    assert_eq!(o.tau_nn.to_bits(), out[k].tau_nn.to_bits());
                }
            } else {
                let fb: Vec<Feedback<f64>> = (0..n)
                    .map(|k| Feedback {
                        e: e[k],
                        de: de[k],
                        tau_fb: 20.0 * r.next(),
                        saturated: sat[k],
                    })
                    .collect();
                bank.step_feedback(&fb, 1e-3, &mut tau_nn).unwrap();
                for k in 0..n {
                    let t = alone[k].step_feedback(fb[k], 1e-3).unwrap();
                    assert_eq!(t.to_bits(), tau_nn[k].to_bits(), "n {n} joint {k}");
                }
            }
        }
        for (k, a) in alone.iter().enumerate() {
            assert_eq!(bank.joint(k).as_ref(), Some(a), "n {n} joint {k}");
            assert_eq!(bank.stats(k), Some(*a.stats()));
        }
        assert_eq!(bank.joint(n), None);
        assert!(bank.joint_mut(n).is_none());
    }
}

#[test]
fn a_refused_joint_is_named_and_the_joints_after_it_are_unchanged() {
    let n = 7;
    let joints: Vec<Slit2fnn<f64>> = (0..n).map(|k| Slit2fnn::new(config(k)).unwrap()).collect();
    let mut bank = JointBank::new(joints).unwrap();
    let mut out = vec![Output::default(); n];
    let before = (0..n).map(|k| bank.joint(k).unwrap()).collect::<Vec<_>>();
    let mut e = vec![0.01; n];
    e[5] = f64::NAN;
    let err = bank
        .step(&e, &[0.0; 7], 1e-3, &[false; 7], &mut out)
        .unwrap_err();
    assert!(matches!(err, Error::InJoint { joint: 5, .. }), "{err}");
    assert!(err.to_string().starts_with("joint 5: "), "{err}");
    for (k, b) in before.iter().enumerate() {
        let changed = bank.joint(k).as_ref() != Some(b);
        assert_eq!(changed, k < 5, "joint {k}");
    }
    let err = bank
        .step(&[0.0; 6], &[0.0; 7], 1e-3, &[false; 7], &mut out)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "`e` has 6 values, one per joint expected (7)"
    );
    assert!(JointBank::<2, 2>::new(vec![]).is_err());
}

#[test]
fn a_feedback_bank_is_a_pid_per_joint_with_a_clamped_integral() {
    let gains: Vec<PidGains> = (0..5)
        .map(|k| PidGains {
            kp: 10.0 + k as f64,
            ki: 100.0 * k as f64,
            kd: 1.0,
            integral_limit_nm: 0.5,
            conditional_integration: false,
        })
        .collect();
    let mut bank = FeedbackBank::new(gains.clone()).unwrap();
    let mut integral = [0.0f64; 5];
    let mut tau = [0.0; 5];
    let mut r = Rng(3);
    for step in 0..2000 {
        let e: Vec<f64> = (0..5).map(|_| 0.1 + 0.01 * r.next()).collect();
        let de: Vec<f64> = (0..5).map(|_| r.next()).collect();
        let sat = [step % 7 == 0; 5];
        bank.step_with_saturation(&e, &de, 1e-3, Some(&sat), &mut tau)
            .unwrap();
        for k in 0..5 {
            let g = &gains[k];
            if !sat[k] {
                integral[k] = (integral[k] + g.ki * 1e-3 * e[k]).clamp(-0.5, 0.5);
            }
            assert_eq!(tau[k], g.kp * e[k] + integral[k] + g.kd * de[k]);
        }
    }
    // A positive error for 2 s: every joint with K_I > 0 reached its bound.
    assert_eq!(bank.integral()[0], 0.0);
    assert!(bank.integral()[1..].iter().all(|&i| i == 0.5));
    let err = bank
        .step(
            &[0.0, f64::INFINITY, 0.0, 0.0, 0.0],
            &[0.0; 5],
            1e-3,
            &mut tau,
        )
        .unwrap_err();
    assert!(err.to_string().starts_with("joint 1: "), "{err}");
    assert!(bank.step(&[0.0; 5], &[0.0; 5], 0.0, &mut tau).is_err());
    assert!(
        FeedbackBank::new(vec![PidGains {
            kp: -1.0,
            ..PidGains::default()
        }])
        .is_err()
    );
}
