//! Ten minutes of pick-and-place with the payload changing every minute:
//! the learned parameters stay bounded and tracking does not degrade.
//! Prints the per-minute RMSE and the final parameter ranges (run with
//! `--release -- --nocapture` for the report).
use delta_dyn::Error;
use delta_dyn::control::LearningJoints;
use delta_dyn::reference::{PickPlace, TrajectorySpec};
use delta_dyn::sim::{Cancel, Event, RunSpec, Sample, Sink};

/// Payload in each minute, kg.
const SCHEDULE: [f64; 10] = [0.0, 2.0, 1.0, 3.0, 0.0, 2.0, 1.0, 3.0, 0.0, 2.0];

#[derive(Default)]
struct Watch {
    se: [[f64; 3]; 10],
    n: [f64; 10],
    f: [f64; 2],
    c_e: [f64; 2],
    c_de: [f64; 2],
    q: [f64; 2],
}

impl Sink for Watch {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        let m = ((s.t / 60.0) as usize).min(9);
        for j in 0..3 {
            self.se[m][j] += (s.q_ref[j] - s.q[j]).powi(2);
        }
        self.n[m] += 1.0;
        for l in s.learning.iter().flatten() {
            for v in [
                l.f[0], l.f[1], l.c_e[0], l.c_e[1], l.c_de[0], l.c_de[1], l.q,
            ] {
                assert!(
                    v.is_finite(),
                    "a learned parameter is not finite at t = {}",
                    s.t
                );
            }
            self.f = [self.f[0].min(l.f[0]), self.f[1].max(l.f[1])];
            self.c_e = [self.c_e[0].min(l.c_e[0]), self.c_e[1].max(l.c_e[1])];
            self.c_de = [self.c_de[0].min(l.c_de[0]), self.c_de[1].max(l.c_de[1])];
            self.q = [self.q[0].min(l.q), self.q[1].max(l.q)];
        }
        Ok(())
    }
}

#[test]
fn ten_minutes_of_pick_and_place_stay_bounded_and_do_not_degrade() {
    let sc = RunSpec {
        name: Some("long-run".into()),
        trajectory: TrajectorySpec::PickPlace(PickPlace::default()),
        duration_s: 600.0,
        events: SCHEDULE
            .iter()
            .enumerate()
            .skip(1)
            .map(|(m, &kg)| Event::Payload {
                at_s: 60.0 * m as f64,
                kg,
            })
            .collect(),
        ..RunSpec::default()
    }
    .validate()
    .unwrap();
    let mut ctl = LearningJoints::<2, 2>::type2(it2fnn::Config::default()).unwrap();
    let mut w = Watch {
        f: [f64::MAX, f64::MIN],
        c_e: [f64::MAX, f64::MIN],
        c_de: [f64::MAX, f64::MIN],
        q: [f64::MAX, f64::MIN],
        ..Default::default()
    };
    let s = sc.run_with(&mut ctl, None, &mut w, &Cancel::new()).unwrap();
    let rmse: Vec<f64> = (0..10)
        .map(|m| ((w.se[m][0] + w.se[m][1] + w.se[m][2]) / (3.0 * w.n[m])).sqrt())
        .collect();
    for (m, r) in rmse.iter().enumerate() {
        eprintln!(
            "minute {m} payload {} kg: joint RMSE {r:.5} rad",
            SCHEDULE[m]
        );
    }
    eprintln!(
        "f in [{:.3}, {:.3}] N·m, c_e in [{:.4}, {:.4}] rad, c_de in [{:.4}, {:.4}] rad/s, q in [{:.3}, {:.3}]",
        w.f[0], w.f[1], w.c_e[0], w.c_e[1], w.c_de[0], w.c_de[1], w.q[0], w.q[1]
    );
    eprintln!("guards {:?}", s.guard_counts);
    // Bounded: consequents of the order of the torques, base points inside
    // the guard bounds (0.01..100 x the initial 0.05 rad / 0.5 rad/s).
    assert!(w.f[0] > -50.0 && w.f[1] < 50.0, "f range {:?}", w.f);
    assert!(w.c_e[0] >= 0.05 * 0.01 && w.c_e[1] <= 0.05 * 100.0);
    assert!(w.c_de[0] >= 0.5 * 0.01 && w.c_de[1] <= 0.5 * 100.0);
    // No degradation: each late minute tracks at least as well (within 20 %)
    // as the earlier minute with the same payload.
    for (late, early) in [(8, 4), (9, 5), (6, 2), (7, 3)] {
        assert!(
            rmse[late] <= 1.2 * rmse[early],
            "minute {late} ({}) vs minute {early} ({})",
            rmse[late],
            rmse[early]
        );
    }
}
