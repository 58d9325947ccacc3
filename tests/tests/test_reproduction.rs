//! The reproduction's outcomes as properties (docs/REPRODUCTION.md): not
//! pinned floats, but the shape of the paper's result.
use delta_dyn::sim::{Cancel, Preset, Recorder, RunSpec, metrics_of};
use delta_run::reproduce::{SimTable, reproduce};

fn tables() -> Vec<SimTable> {
    reproduce(
        &delta_dyn::model::DeltaParams::default(),
        None,
        &[],
        "test",
        &Cancel::new(),
    )
    .unwrap()
    .expect("not cancelled")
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
            let (pd, sl) = (sim.pd.ours.joint_rad[j], sim.slit2fnn.ours.joint_rad[j]);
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
    for e in t[0].pd.ours.joint_rad {
        assert!((0.02..=0.05).contains(&e), "PD sim 1 joint RMSE {e}");
    }
    // Sim 2: the error drops once the network joins at 8 s.
    for j in 0..3 {
        assert!(t[1].slit2fnn.ours.joint_rad[j] < 0.5 * t[1].pd.ours.joint_rad[j]);
    }
    let take = t[1]
        .slit2fnn
        .takeover_time_s
        .expect("the network takes over in sim 2");
    assert!(take > 0.0 && take < 4.0, "{take}");
}

#[test]
fn after_takeover_pd_is_small_against_the_network() {
    let s = RunSpec::preset(Preset::Sim1).validate().unwrap();
    let mut rec = Recorder::new();
    s.run(&mut rec, &Cancel::new()).unwrap();
    let late: Vec<_> = rec.samples.iter().filter(|x| x.t >= 2.0).collect();
    for j in 0..3 {
        let rms = |f: &dyn Fn(&delta_dyn::sim::Sample) -> f64| {
            (late.iter().map(|x| f(x).powi(2)).sum::<f64>() / late.len() as f64).sqrt()
        };
        let (pd, nn) = (rms(&|x| x.tau_pd[j]), rms(&|x| x.tau_nn[j]));
        // Measured ratios 0.019 / 0.028 / 0.027.
        assert!(pd < 0.1 * nn, "joint {}: |τ_PD| {pd} vs |τ_NN| {nn}", j + 1);
    }
    // And the late error is far below the early one.
    let early = metrics_of(&rec.samples, 0.0, 1.0).rmse.joint_rad;
    let after = metrics_of(&rec.samples, 4.0, 8.0).rmse.joint_rad;
    for j in 0..3 {
        assert!(after[j] < 0.5 * early[j]);
    }
}
