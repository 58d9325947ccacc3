//! delta-dyn's SLIT2FNN adapter is exactly three it2fnn controllers: a
//! closed-loop run through the adapter equals stepping three controllers by
//! hand on the same inputs, and a learned state saved mid-run restores the
//! run bit for bit.
use delta_dyn::{ControlOutput, Delta, DeltaParams, LearningJoints, Recorder, Scenario};
use it2fnn::{Config, Slit2fnn};

#[test]
fn adapter_equals_three_hand_stepped_controllers() {
    let sc = Scenario::sim3(Delta::new(DeltaParams::default()).unwrap());
    let mut rec = Recorder::new();
    let mut adapter = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    sc.run(&mut adapter, None, &mut rec).unwrap();
    let mut joints: [Slit2fnn<f64>; 3] =
        core::array::from_fn(|_| Slit2fnn::new(Config::default()).unwrap());
    for s in &rec.samples {
        let mut out = ControlOutput::default();
        for j in 0..3 {
            let o = joints[j]
                .step(s.q_ref[j] - s.q[j], s.qd_ref[j] - s.qd[j], sc.dt_s)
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
    let robot = Delta::new(DeltaParams::default()).unwrap();
    let half = Scenario {
        duration_s: 4.0,
        ..Scenario::sim1(robot.clone())
    };
    let mut a = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    half.run(&mut a, None, &mut Recorder::new()).unwrap();
    // Save through JSON, restore into fresh controllers.
    let saved: Vec<String> = a
        .joints()
        .iter()
        .map(|j| serde_json_like(&j.snapshot()))
        .collect();
    let mut b = LearningJoints::<2, 2>::type2(Config::default()).unwrap();
    for (j, s) in b.joints_mut().iter_mut().zip(&saved) {
        let snap = parse_snapshot(s);
        j.restore(&snap).unwrap();
    }
    let full = Scenario::sim1(robot);
    let (mut ra, mut rb) = (Recorder::new(), Recorder::new());
    full.run(&mut a, None, &mut ra).unwrap();
    full.run(&mut b, None, &mut rb).unwrap();
    // The guard counters are not part of the saved text; everything the
    // robot does is.
    assert_eq!(ra.samples.len(), rb.samples.len());
    for (x, y) in ra.samples.iter().zip(&rb.samples) {
        assert!(
            x.tau == y.tau && x.q == y.q && x.tau_nn == y.tau_nn,
            "runs differ at t = {}",
            x.t
        );
    }
    for j in 0..3 {
        assert_eq!(a.joints()[j].params(), b.joints()[j].params());
    }
}

/// A snapshot as text: the bit patterns of every field, so that the test
/// needs no JSON crate and the round trip is exact by construction.
fn serde_json_like(s: &it2fnn::Snapshot<f64, 2, 2>) -> String {
    let p = &s.params;
    let mut v: Vec<u64> = vec![];
    for m in p.mf_e.iter().chain(&p.mf_de) {
        v.extend([m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper].map(f64::to_bits));
    }
    v.extend(p.f.iter().flatten().map(|f| f.to_bits()));
    v.push(p.q.to_bits());
    v.push(s.prev_de.map_or(u64::MAX, f64::to_bits));
    v.iter()
        .map(|b| format!("{b:016x}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn parse_snapshot(text: &str) -> it2fnn::Snapshot<f64, 2, 2> {
    let v: Vec<f64> = text
        .split(',')
        .map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap()))
        .collect();
    let mut p = it2fnn::Params::<f64, 2, 2>::initial(&Config::default());
    let mut k = 0;
    for m in p.mf_e.iter_mut().chain(p.mf_de.iter_mut()) {
        (m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper) = (v[k], v[k + 1], v[k + 2], v[k + 3]);
        k += 4;
    }
    for f in p.f.iter_mut().flatten() {
        *f = v[k];
        k += 1;
    }
    p.q = v[k];
    let prev = v[k + 1];
    it2fnn::Snapshot {
        kind: it2fnn::Kind::Type2,
        params: p,
        prev_de: if prev.to_bits() == u64::MAX {
            None
        } else {
            Some(prev)
        },
        frozen: false,
        stats: it2fnn::GuardStats::default(),
    }
}
