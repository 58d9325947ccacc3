//! The joints log (`delta_log::joints_log`): every period's messages with
//! one entry a joint, read back with an independent CDR reading of the
//! sequences; its integrity as `inspect` checks it; its scene and events;
//! nothing at the path when the record does not fit or the log is dropped
//! unwritten.
use delta_log::LogCompression;
use delta_log::joints_log::{
    FixedShapes, JointsLog, JointsLogOptions, JointsRecord, LogEvent, SceneFrames, Shape, ShapeKind,
};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("delta-log-joints-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A record of `steps` periods of `n` joints with distinct values.
struct Arrays {
    t: Vec<f64>,
    v: Vec<Vec<f64>>,
    saturated: Vec<bool>,
    gear: Vec<f64>,
}

fn arrays(steps: usize, n: usize) -> Arrays {
    let t = (0..steps).map(|k| k as f64 * 0.002).collect();
    let v = (0..8)
        .map(|field| {
            (0..steps * n)
                .map(|i| (field as f64 + 1.0) * 0.1 + i as f64 * 1e-3 - 0.3)
                .collect()
        })
        .collect();
    let saturated = (0..steps * n).map(|i| i % 3 == 0).collect();
    let gear = (0..n).map(|j| 10.0 + j as f64).collect();
    Arrays {
        t,
        v,
        saturated,
        gear,
    }
}

fn record(a: &Arrays) -> JointsRecord<'_> {
    JointsRecord {
        t_s: &a.t,
        q: &a.v[0],
        q_ref: &a.v[1],
        qd: &a.v[2],
        qd_ref: &a.v[3],
        tau: &a.v[4],
        tau_pd: &a.v[5],
        tau_nn: &a.v[6],
        ctrl: &a.v[7],
        gear: &a.gear,
        saturated: &a.saturated,
    }
}

fn names(n: usize) -> Vec<String> {
    (0..n).map(|j| format!("joint{j}")).collect()
}

/// Reads CDR as its specification says: each primitive at a multiple of
/// its size from the end of the 4-byte encapsulation.
struct Cdr<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cdr<'_> {
    fn align(&mut self, n: usize) {
        while (self.at - 4) % n != 0 {
            self.at += 1;
        }
    }
    fn u32(&mut self) -> u32 {
        self.align(4);
        let v = u32::from_le_bytes(self.b[self.at..self.at + 4].try_into().unwrap());
        self.at += 4;
        v
    }
    fn f64s(&mut self) -> Vec<f64> {
        let n = self.u32() as usize;
        (0..n)
            .map(|_| {
                self.align(8);
                let v = f64::from_le_bytes(self.b[self.at..self.at + 8].try_into().unwrap());
                self.at += 8;
                v
            })
            .collect()
    }
    fn bools(&mut self) -> Vec<bool> {
        let n = self.u32() as usize;
        let v = self.b[self.at..self.at + n]
            .iter()
            .map(|&b| b != 0)
            .collect();
        self.at += n;
        v
    }
}

fn messages(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.to_vec())
        })
        .collect()
}

/// Every period's `/joint_state` and `/torque` decode to the record's rows
/// for joint counts 1, 2, 7 (odd counts move the alignment of the fields
/// after a sequence), with every compression; `inspect` finds the file
/// whole and lists the channels.
#[test]
fn record_reads_back_row_by_row() {
    let d = dir("rows");
    for (n, compression) in [
        (1, LogCompression::None),
        (2, LogCompression::Lz4),
        (7, LogCompression::Zstd),
    ] {
        let (steps, path) = (25, d.join(format!("n{n}.mcap")));
        let a = arrays(steps, n);
        let log = JointsLog::create(
            &path,
            JointsLogOptions {
                compression,
                ..JointsLogOptions::new(names(n))
            },
        )
        .unwrap();
        let counts = log.write(&record(&a), None, &[]).unwrap();
        assert_eq!(counts["/joint_state"], steps as u64);
        assert_eq!(counts["/torque"], steps as u64);
        let bytes = std::fs::read(&path).unwrap();
        let ins = delta_log::inspect(&path).unwrap();
        assert_eq!(ins.channels["/joint_state"].1, steps as u64);
        assert_eq!(ins.metadata["run.joints"], names(n).join(","));
        // Not the Delta's three-entry schema: no joint RMSE of three joints.
        assert!(ins.rmse_joint_rad.is_none());
        let (mut js, mut tq) = (0, 0);
        for (topic, log_time, data) in messages(&bytes) {
            assert_eq!(&data[..4], &[0, 1, 0, 0]);
            let mut r = Cdr { b: &data, at: 12 };
            let row = |field: usize, k: usize| a.v[field][k * n..(k + 1) * n].to_vec();
            match topic.as_str() {
                "/joint_state" => {
                    let k = js;
                    assert_eq!(log_time, (a.t[k] * 1e9).round() as u64);
                    let (q, q_ref) = (r.f64s(), r.f64s());
                    assert_eq!(q, row(0, k));
                    assert_eq!(q_ref, row(1, k));
                    assert_eq!(r.f64s(), row(2, k));
                    assert_eq!(r.f64s(), row(3, k));
                    let e: Vec<f64> = q_ref.iter().zip(&q).map(|(a, b)| a - b).collect();
                    assert_eq!(r.f64s(), e);
                    assert_eq!(r.at, data.len(), "nothing after the fields");
                    js += 1;
                }
                "/torque" => {
                    let k = tq;
                    assert_eq!(r.f64s(), row(4, k));
                    assert_eq!(r.f64s(), row(5, k));
                    assert_eq!(r.f64s(), row(6, k));
                    let applied: Vec<f64> =
                        row(7, k).iter().zip(&a.gear).map(|(c, g)| c * g).collect();
                    assert_eq!(r.f64s(), applied);
                    assert_eq!(r.bools(), a.saturated[k * n..(k + 1) * n].to_vec());
                    assert_eq!(r.at, data.len());
                    tq += 1;
                }
                other => panic!("unexpected topic {other}"),
            }
        }
        assert_eq!((js, tq), (steps, steps));
    }
}

/// The scene holds each shape at its pose under its kind (the model
/// entity opaque, the reference translucent), and the events their text.
#[test]
fn scene_and_events() {
    let d = dir("scene");
    let path = d.join("scene.mcap");
    let a = arrays(10, 2);
    let shapes = [
        Shape {
            kind: ShapeKind::Cube,
            size_m: [1.0, 2.0, 0.001],
            rgba: [0.5, 0.5, 0.5, 1.0],
        },
        Shape {
            kind: ShapeKind::Cylinder,
            size_m: [0.1, 0.1, 0.5],
            rgba: [0.1, 0.2, 0.9, 1.0],
        },
    ];
    let t = [0.0, 0.01];
    let pos: Vec<f64> = (0..12).map(|i| i as f64 * 0.1).collect();
    let ori = [0.0, 0.0, 0.0, 1.0].repeat(4);
    let floor = [Shape {
        kind: ShapeKind::Cube,
        size_m: [10.0, 10.0, 0.001],
        rgba: [0.9, 0.9, 0.9, 1.0],
    }];
    let scene = SceneFrames {
        fixed: Some(FixedShapes {
            shapes: &floor,
            position_m: &[0.0, 0.0, -0.5],
            orientation: &[0.0, 0.0, 0.0, 1.0],
        }),
        shapes: &shapes,
        t_s: &t,
        position_m: &pos,
        orientation: &ori,
        reference: Some((&pos, &ori)),
    };
    let events = [LogEvent {
        t_s: 0.004,
        kind: "takeover".into(),
        description: "joint 'joint1' takes over".into(),
    }];
    let log = JointsLog::create(&path, JointsLogOptions::new(names(2))).unwrap();
    let counts = log.write(&record(&a), Some(&scene), &events).unwrap();
    assert_eq!((counts["/robot"], counts["/events"]), (2, 1));
    let bytes = std::fs::read(&path).unwrap();
    let mut frames = 0;
    for (topic, log_time, data) in messages(&bytes) {
        let v: serde_json::Value = match topic.as_str() {
            "/robot" | "/events" => serde_json::from_slice(&data).unwrap(),
            _ => continue,
        };
        if topic == "/events" {
            assert_eq!(v["kind"], "takeover");
            assert_eq!(log_time, 4_000_000);
            continue;
        }
        let f = frames;
        frames += 1;
        let mut entities = v["entities"].as_array().unwrap().clone();
        // The world's shapes once, in the first message.
        if f == 0 {
            assert_eq!(entities[0]["id"], "world");
            assert_eq!(entities[0]["cubes"][0]["pose"]["position"]["z"], -0.5);
            entities.remove(0);
        }
        assert_eq!(entities.len(), 2);
        assert_eq!(
            (entities[0]["id"].as_str(), entities[1]["id"].as_str()),
            (Some("model"), Some("reference"))
        );
        let cube = &entities[0]["cubes"][0];
        assert_eq!(cube["pose"]["position"]["x"], pos[f * 6]);
        assert_eq!(cube["size"]["y"], 2.0);
        let cyl = &entities[0]["cylinders"][0];
        assert_eq!(cyl["pose"]["position"]["z"], pos[f * 6 + 5]);
        assert_eq!(
            (cyl["bottom_scale"].as_f64(), cyl["top_scale"].as_f64()),
            (Some(1.0), Some(1.0))
        );
        assert_eq!(entities[1]["cylinders"][0]["color"]["a"], 0.3);
        assert!(entities[0]["spheres"].as_array().unwrap().is_empty());
    }
    assert_eq!(frames, 2);
}

/// A record whose arrays do not fit its joints, a scene whose poses do
/// not fit its shapes, a log dropped unwritten: an error naming the path,
/// and nothing there (the file a path held before is kept).
#[test]
fn nothing_at_the_path_when_not_written() {
    let d = dir("nothing");
    let path = d.join("run.mcap");
    std::fs::write(&path, b"the user's file").unwrap();
    let a = arrays(5, 3);
    let mut short = record(&a);
    short.q = &a.v[0][..14];
    let log = JointsLog::create(&path, JointsLogOptions::new(names(3))).unwrap();
    let e = log.write(&short, None, &[]).unwrap_err().to_string();
    assert!(
        e.contains("run.mcap") && e.contains("`q` has 14 values where 15"),
        "{e}"
    );
    let shapes = [Shape {
        kind: ShapeKind::Sphere,
        size_m: [0.1; 3],
        rgba: [1.0; 4],
    }];
    let scene = SceneFrames {
        fixed: None,
        shapes: &shapes,
        t_s: &[0.0],
        position_m: &[0.0, 0.0],
        orientation: &[0.0, 0.0, 0.0, 1.0],
        reference: None,
    };
    let log = JointsLog::create(&path, JointsLogOptions::new(names(3))).unwrap();
    let e = log
        .write(&record(&a), Some(&scene), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`position_m` has 2 values where 3"), "{e}");
    drop(JointsLog::create(&path, JointsLogOptions::new(names(3))).unwrap());
    assert_eq!(std::fs::read(&path).unwrap(), b"the user's file");
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(left.len(), 1, "no temporary file left");
    // A folder, a missing folder, no joints: said at create.
    for (p, joints, says) in [
        (d.clone(), names(1), "folder"),
        (d.join("no/such/run.mcap"), names(1), "run.mcap"),
        (d.join("x.mcap"), Vec::new(), "at least one joint"),
    ] {
        let e = JointsLog::create(&p, JointsLogOptions::new(joints))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(says), "{e}");
    }
}
