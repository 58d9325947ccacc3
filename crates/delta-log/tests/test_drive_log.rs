//! The log shows the drive: `/measured` is what the controllers saw (the
//! measurement latency visible as a lag of exactly its periods behind
//! `/joint_state`), `/actuator` the actuator's output per step (its
//! extremes and mean over the drive ticks, the saturation flag at the
//! limit) and the disturbance apart from it; a run with none of these
//! has neither channel.
use delta_dyn::control::ControllerKind;
use delta_dyn::sim::{Actuator, Cancel, Drive, Event, Preset, RunSpec};
use delta_log::{LogOptions, McapSink};
use std::collections::BTreeMap;

/// Every message of the log at `path`, by topic, in order.
fn messages(path: &std::path::Path) -> BTreeMap<String, Vec<Vec<u8>>> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone())
            .or_default()
            .push(m.data.to_vec());
    }
    out
}

fn logged(spec: RunSpec, name: &str) -> BTreeMap<String, Vec<Vec<u8>>> {
    let dir = std::env::temp_dir().join(format!("delta-log-drive-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.mcap");
    let run = spec.validate().unwrap();
    let mut sink = McapSink::create(&path, LogOptions::for_run(&run)).unwrap();
    run.run(&mut sink, &Cancel::new()).unwrap();
    delta_dyn::sim::Sink::finish(&mut sink).unwrap();
    let m = messages(&path);
    let _ = std::fs::remove_dir_all(&dir);
    m
}

fn v3(data: &[u8], field: usize) -> [f64; 3] {
    delta_log::cdr::vec3(data, field).unwrap()
}

#[test]
fn the_measurement_latency_is_visible_in_the_log_at_its_periods() {
    for m in [2usize, 5] {
        let spec = RunSpec {
            duration_s: 0.5,
            controller: ControllerKind::None.default_spec(),
            drive: Some(Drive::default()),
            actuator: Some(Actuator {
                measurement_delay_periods: m as u32,
                ..Actuator::default()
            }),
            ..RunSpec::preset(Preset::Sim1)
        };
        let log = logged(spec, &format!("lag{m}"));
        let (measured, state) = (&log["/measured"], &log["/joint_state"]);
        assert_eq!(measured.len(), state.len());
        // The robot starts at rest but its reference moves: the angle
        // changes from the first steps, so a lag of any other length
        // would not match.
        let mut moved = 0;
        for k in 0..measured.len() {
            let truth = &state[k.saturating_sub(m)];
            assert_eq!(v3(&measured[k], 0), v3(truth, 0), "q, lag {m}, step {k}");
            assert_eq!(v3(&measured[k], 1), v3(truth, 2), "qd, lag {m}, step {k}");
            if k >= m && v3(&measured[k], 0) != v3(&state[k], 0) {
                moved += 1;
            }
        }
        assert!(moved > measured.len() / 2, "the lag shows: {moved}");
    }
}

#[test]
fn the_actuator_channel_holds_its_output_saturation_and_the_disturbance_apart() {
    let limit = 3.15;
    let spec = RunSpec {
        duration_s: 1.0,
        controller: ControllerKind::Slit2fnn.default_spec(),
        drive: Some(Drive {
            ticks: 4,
            ..Drive::default()
        }),
        actuator: Some(Actuator {
            torque_limit_nm: Some(limit),
            ..Actuator::default()
        }),
        events: vec![Event::Disturbance {
            from_s: 0.3,
            to_s: 0.6,
            torque_nm: [2.0, -1.0, 0.5],
        }],
        ..RunSpec::preset(Preset::Sim3)
    };
    let log = logged(spec, "actuator");
    let (act, torque) = (&log["/actuator"], &log["/torque"]);
    assert_eq!(act.len(), 1000);
    let mut saturated = 0;
    for (k, (a, t)) in act.iter().zip(torque).enumerate() {
        let (lo, hi, mean, dist) = (v3(a, 0), v3(a, 1), v3(a, 2), v3(a, 3));
        let flags = &a[a.len() - 3..];
        let time = k as f64 * 1e-3;
        let in_disturbance = (0.3..0.6).contains(&time);
        let tau = v3(t, 0);
        for j in 0..3 {
            assert!(lo[j] <= mean[j] + 1e-12 && mean[j] <= hi[j] + 1e-12);
            // The actuator never exceeds its limit; the plant's torque
            // does, by the disturbance, which is logged apart.
            assert!(hi[j] <= limit && lo[j] >= -limit, "step {k}");
            let want = if in_disturbance {
                [2.0, -1.0, 0.5][j]
            } else {
                0.0
            };
            assert_eq!(dist[j], want, "step {k}");
            // /torque's tau is the first tick's output plus the
            // disturbance: within the tick extremes once it is taken off.
            assert!(tau[j] - dist[j] >= lo[j] - 1e-12 && tau[j] - dist[j] <= hi[j] + 1e-12);
            // The flag is set exactly when some tick sat at the limit.
            let at_limit = hi[j] == limit || lo[j] == -limit;
            assert_eq!(flags[j] == 1, at_limit, "step {k} joint {j}");
            saturated += usize::from(flags[j] == 1);
        }
    }
    assert!(saturated > 0, "the limit binds in this run");

    // Neither channel in a run with nothing between plant and controller.
    let plain = logged(
        RunSpec {
            duration_s: 0.1,
            ..RunSpec::preset(Preset::Sim1)
        },
        "plain",
    );
    assert!(!plain.contains_key("/measured") && !plain.contains_key("/actuator"));
    assert!(plain.contains_key("/torque"));
}
