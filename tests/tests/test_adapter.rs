//! delta-dyn's SLIT2FNN adapter is exactly three it2fnn controllers: a
//! closed-loop run through the adapter equals stepping three controllers by
//! hand on the same inputs, and a learned state saved mid-run (JSON)
//! restores the run bit for bit.
use delta_dyn::control::{ControlOutput, LearningJoints};
use delta_dyn::sim::{Cancel, Preset, Recorder, RunSpec};
use it2fnn::{Config, Slit2fnn};

#[test]
fn adapter_equals_three_hand_stepped_controllers() {
    let sc = RunSpec::preset(Preset::Sim3).validate().unwrap();
    let mut rec = Recorder::new();
    let mut adapter = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    sc.run_with(&mut adapter, None, &mut rec, &Cancel::new())
        .unwrap();
    let mut joints: [Slit2fnn<f64>; 3] =
        core::array::from_fn(|_| Slit2fnn::new(Config::default()).unwrap());
    for s in &rec.samples {
        let mut out = ControlOutput::default();
        for j in 0..3 {
            let o = joints[j]
                .step(s.q_ref[j] - s.q[j], s.qd_ref[j] - s.qd[j], sc.spec().dt_s)
                .unwrap();
            (out.tau[j], out.tau_pd[j], out.tau_nn[j]) = (o.tau, o.tau_pd, o.tau_nn);
        }
        assert_eq!(
            (out.tau_pd, out.tau_nn),
            (s.tau_pd, s.tau_nn),
            "t = {}",
            s.t
        );
    }
    for j in 0..3 {
        assert_eq!(joints[j].params(), adapter.joints()[j].params());
    }
}

#[test]
fn a_saved_learned_state_resumes_the_run_exactly() {
    let half = RunSpec {
        duration_s: 4.0,
        ..RunSpec::preset(Preset::Sim1)
    }
    .validate()
    .unwrap();
    let mut a = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    half.run_with(&mut a, None, &mut Recorder::new(), &Cancel::new())
        .unwrap();
    // Save through JSON (it2fnn's serde Snapshot), restore into fresh
    // controllers.
    let saved: Vec<String> = a
        .joints()
        .iter()
        .map(|j| serde_json::to_string(&j.snapshot()).unwrap())
        .collect();
    let mut b = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    for (j, s) in b.joints_mut().iter_mut().zip(&saved) {
        let snap: it2fnn::Snapshot<f64, 2, 2> = serde_json::from_str(s).unwrap();
        j.restore(&snap).unwrap();
    }
    let full = RunSpec::preset(Preset::Sim1).validate().unwrap();
    let (mut ra, mut rb) = (Recorder::new(), Recorder::new());
    full.run_with(&mut a, None, &mut ra, &Cancel::new())
        .unwrap();
    full.run_with(&mut b, None, &mut rb, &Cancel::new())
        .unwrap();
    // Everything, the guard counters included, continues identically.
    assert_eq!(ra.samples.len(), rb.samples.len());
    for (x, y) in ra.samples.iter().zip(&rb.samples) {
        assert!(x == y, "runs differ at t = {}", x.t);
    }
    for j in 0..3 {
        assert_eq!(a.joints()[j].params(), b.joints()[j].params());
    }
}
