//! The reproduction's outcomes as properties (docs/REPRODUCTION.md): not
//! pinned floats, but the shape of the paper's result.
use delta_dyn::{
    ControllerKind, Error, Recorder, RunSettings, Sample, SimTable, Sink, metrics_of, reproduce,
};
use std::cell::RefCell;
use std::rc::Rc;

/// What happened to one run's sink: samples recorded, then finishes.
#[derive(Debug, Default, Clone, Copy)]
struct Seen {
    records: usize,
    finishes: usize,
    records_at_finish: usize,
}

/// A sink that tells `seen` what it receives, and fails its first record at
/// or after `fail_at` s.
struct Watch {
    seen: Rc<RefCell<Vec<Seen>>>,
    k: usize,
    fail_at: f64,
}

impl Sink for Watch {
    fn record(&mut self, s: &Sample) -> Result<(), Error> {
        if s.t >= self.fail_at {
            return Err(Error::Sink(format!("disk full at {} s", s.t)));
        }
        self.seen.borrow_mut()[self.k].records += 1;
        Ok(())
    }

    fn finish(&mut self) -> Result<(), Error> {
        let mut v = self.seen.borrow_mut();
        v[self.k].finishes += 1;
        v[self.k].records_at_finish = v[self.k].records;
        Ok(())
    }
}

fn watched(fail_at: f64) -> (Result<Vec<SimTable>, Error>, Vec<Seen>) {
    let seen = Rc::new(RefCell::new(Vec::new()));
    let r = reproduce(
        &delta_dyn::DeltaParams::default(),
        |_, _| {
            seen.borrow_mut().push(Seen::default());
            Ok(Box::new(Watch {
                seen: seen.clone(),
                k: seen.borrow().len() - 1,
                fail_at,
            }))
        },
        |_, _, _| Ok(()),
    );
    let v = seen.borrow().clone();
    (r, v)
}

fn tables() -> Vec<SimTable> {
    let (t, seen) = watched(f64::INFINITY);
    // Five runs (sims 1 and 3 with PD and SLIT2FNN, sim 2 once), each sink
    // finished exactly once, after its run's last sample.
    assert_eq!(seen.len(), 5, "{seen:?}");
    for s in &seen {
        assert!(s.records >= 8000 && s.finishes == 1 && s.records_at_finish == s.records);
    }
    t.unwrap()
}

#[test]
fn a_failed_run_is_reported_and_its_sink_not_finished() {
    let (r, seen) = watched(1.0);
    let e = r.expect_err("the sink fails at 1 s");
    assert!(e.to_string().contains("disk full"), "{e}");
    // The first run stops at its failure; nothing is finished, no run follows.
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].finishes, 0);
    assert_eq!(seen[0].records, 1000);
}

#[test]
fn slit2fnn_removes_most_of_pd_error_on_sims_1_and_3() {
    let t = tables();
    assert_eq!(
        t.iter().map(|x| x.sim.as_str()).collect::<Vec<_>>(),
        ["sim1", "sim2", "sim3"]
    );
    for sim in [&t[0], &t[2]] {
        for j in 0..3 {
            let (pd, sl) = (
                sim.pd.ours.rmse_joint_rad[j],
                sim.slit2fnn.ours.rmse_joint_rad[j],
            );
            assert!(
                sl <= 0.4 * pd,
                "{} joint {}: {sl} vs PD {pd}",
                sim.sim,
                j + 1
            );
            assert!(sim.improvement_pct[j] >= 60.0);
        }
        assert!(sim.paper_improvement_pct.is_some() && sim.pd.paper.is_some());
    }
    // PD on sim 1 lies in (a band around) the paper's 0.028-0.039 rad.
    for e in t[0].pd.ours.rmse_joint_rad {
        assert!((0.02..=0.05).contains(&e), "PD sim 1 joint RMSE {e}");
    }
    // Sim 2: the error drops once the network joins at 8 s.
    for j in 0..3 {
        assert!(t[1].slit2fnn.ours.rmse_joint_rad[j] < 0.5 * t[1].pd.ours.rmse_joint_rad[j]);
    }
    let take = t[1]
        .slit2fnn
        .takeover_time_s
        .expect("the network takes over in sim 2");
    assert!(take > 0.0 && take < 4.0, "{take}");
}

#[test]
fn after_takeover_pd_is_small_against_the_network() {
    let s = RunSettings::preset("sim1", ControllerKind::Slit2fnn).unwrap();
    let mut rec = Recorder::new();
    s.run(&mut rec).unwrap();
    let late: Vec<_> = rec.samples.iter().filter(|x| x.t >= 2.0).collect();
    for j in 0..3 {
        let rms = |f: &dyn Fn(&delta_dyn::Sample) -> f64| {
            (late.iter().map(|x| f(x).powi(2)).sum::<f64>() / late.len() as f64).sqrt()
        };
        let (pd, nn) = (rms(&|x| x.tau_pd[j]), rms(&|x| x.tau_nn[j]));
        // Measured ratios 0.019 / 0.028 / 0.027.
        assert!(pd < 0.1 * nn, "joint {}: |τ_PD| {pd} vs |τ_NN| {nn}", j + 1);
    }
    // And the late error is far below the early one.
    let early = metrics_of(&rec.samples, 0.0, 1.0).rmse_joint_rad;
    let after = metrics_of(&rec.samples, 4.0, 8.0).rmse_joint_rad;
    for j in 0..3 {
        assert!(after[j] < 0.5 * early[j]);
    }
}
