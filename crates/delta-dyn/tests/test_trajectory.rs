//! Trajectories: derivatives against finite differences, the paper's
//! start point, the pick-and-place geometry, the spline, the CSV errors.
use delta_dyn::Error;
use delta_dyn::model::{Delta, DeltaParams};
use delta_dyn::reference::{
    Circle, PickPlace, Trajectory, Waypoints, check_workspace, joint_reference,
};

fn check_derivatives(tr: &dyn Trajectory, from: f64, to: f64) {
    let h = 1e-5;
    let mut t = from;
    while t < to {
        let (p, pm, pp) = (tr.pose(t), tr.pose(t - h), tr.pose(t + h));
        let v = (pp.x - pm.x) / (2.0 * h);
        let a = (pp.xd - pm.xd) / (2.0 * h);
        assert!(
            (v - p.xd).norm() < 1e-6 * (1.0 + v.norm()),
            "{} at {t}: ẋ {} vs {}",
            tr.name(),
            p.xd,
            v
        );
        assert!(
            (a - p.xdd).norm() < 1e-4 * (1.0 + a.norm()),
            "{} at {t}: ẍ {} vs {}",
            tr.name(),
            p.xdd,
            a
        );
        t += 0.0137;
    }
}

#[test]
fn circle_and_helix_follow_eqs_62_and_63() {
    for tr in [Circle::paper(), Circle::helix()] {
        let p = tr.pose(0.0);
        assert!(
            (p.x - delta_dyn::Vector3::new(0.0, 0.0, -0.6769)).norm() < 1e-15,
            "{} starts at the home",
            tr.name
        );
        check_derivatives(&tr, 0.01, 8.0);
    }
    // Eq. (62) at t = 1 s: x = 0.1 cos(3π/2) + 0.1, y = 0.1 sin(3π/2).
    let p = Circle::paper().pose(1.0);
    assert!((p.x.x - 0.1).abs() < 1e-12 && (p.x.y + 0.1).abs() < 1e-12);
    // Eq. (63) at t = 0.25 s: z = −0.025 − 0.6769.
    assert!((Circle::helix().pose(0.25).x.z + 0.7019).abs() < 1e-12);
}

#[test]
fn pick_place_is_the_25_305_25_cycle() {
    let pp = PickPlace::default();
    check_derivatives(&pp, 0.001, 4.0);
    let (mut zmax, mut xmin, mut xmax) = (f64::MIN, f64::MAX, f64::MIN);
    let mut t = 0.0;
    while t <= pp.cycle_s {
        let x = pp.pose(t).x;
        zmax = zmax.max(x.z);
        xmin = xmin.min(x.x);
        xmax = xmax.max(x.x);
        t += 1e-3;
    }
    assert!((zmax - (pp.pick[2] + 0.025)).abs() < 1e-9, "lift 25 mm");
    assert!((xmax - xmin - 0.305).abs() < 1e-9, "span 305 mm");
    // At rest at the pick and place points, and periodic.
    for t in [0.0, pp.cycle_s / 2.0, pp.cycle_s] {
        let p = pp.pose(t);
        assert!(
            p.xd.norm() < 1e-12 && p.xdd.norm() < 1e-9,
            "at rest at t = {t}"
        );
    }
    assert!((pp.pose(0.3).x - pp.pose(0.3 + pp.cycle_s).x).norm() < 1e-12);
    assert!(PickPlace::with_cycle(0.0).is_err());
}

#[test]
fn waypoints_spline_passes_through_the_points_c2() {
    let pts = [
        [0.0, 0.0, 0.0, -0.6769],
        [0.5, 0.05, 0.02, -0.67],
        [1.2, 0.1, -0.04, -0.69],
        [2.0, 0.0, 0.0, -0.6769],
    ];
    let w = Waypoints::new(&pts).unwrap();
    for p in &pts {
        let x = w.pose(p[0]).x;
        assert!((x - delta_dyn::Vector3::new(p[1], p[2], p[3])).norm() < 1e-12);
    }
    // Clamped: at rest at both ends.
    assert!(w.pose(0.0).xd.norm() < 1e-12 && w.pose(2.0).xd.norm() < 1e-12);
    check_derivatives(&w, 0.01, 1.99);
    // C² at an inner knot: the acceleration is continuous.
    let (a, b) = (w.pose(0.5 - 1e-9).xdd, w.pose(0.5 + 1e-9).xdd);
    assert!((a - b).norm() < 1e-6, "{a} vs {b}");
}

#[test]
fn waypoint_csv_errors_name_the_line() {
    let ok = Waypoints::from_csv_str("t,x,y,z\n0,0,0,-0.6769\n1,0.05,0,-0.68\n").unwrap();
    assert_eq!(ok.end_time(), 1.0);
    let cases = [
        ("t,x,y,z\n0,0,0,-0.6769\n0.5,abc,0,-0.68\n", 3),
        ("0,0,0,-0.6769\n1,0,0\n", 2),
        ("0,0,0,-0.6769\n1,0,0,-0.6\n1,0,0,-0.6\n", 3),
        ("0,0,0,-0.6769\n", 0),
        ("-1,0,0,-0.6769\n1,0,0,-0.6\n", 1),
        // A typo in a header-less file's first point is an error, not a
        // header that drops the point (class 5 of the hostile-input
        // issue, round three).
        ("0,0,0,-0.6769x\n1,0.05,0,-0.68\n2,0,0,-0.68\n", 1),
        ("O,0,0,-0.6769\n1,0.05,0,-0.68\n2,0,0,-0.68\n", 1),
    ];
    // A header is a row with no number in it, whatever its names.
    let named = Waypoints::from_csv_str("time_s,x_m,y_m,z_m\n0,0,0,-0.6769\n1,0.05,0,-0.68\n");
    assert_eq!(named.unwrap().end_time(), 1.0);
    for (text, want) in cases {
        match Waypoints::from_csv_str(text) {
            Err(Error::Csv { line, message, .. }) => {
                assert_eq!(line, want, "{text:?}");
                if text.starts_with('O') {
                    assert!(
                        message.contains("only a first row with no number"),
                        "{message}"
                    );
                }
            }
            other => panic!("{text:?}: expected a CSV error, got {other:?}"),
        }
    }
}

#[test]
fn joint_reference_is_consistent_with_the_jacobian() {
    let r = Delta::new(DeltaParams::default()).unwrap();
    let tr = Circle::helix();
    let h = 1e-5;
    for &t in &[0.3, 1.7, 3.2] {
        let (a, m, p) = (
            joint_reference(&r, &tr, t).unwrap(),
            joint_reference(&r, &tr, t - h).unwrap(),
            joint_reference(&r, &tr, t + h).unwrap(),
        );
        assert!(((p.q - m.q) / (2.0 * h) - a.qd).norm() < 1e-6);
        assert!(((p.qd - m.qd) / (2.0 * h) - a.qdd).norm() < 1e-4);
    }
}

#[test]
fn leaving_the_workspace_says_when_and_where() {
    let r = Delta::new(DeltaParams::default()).unwrap();
    let big = Circle {
        center: [0.4, 0.0],
        radius: 0.4,
        ..Circle::paper()
    };
    match check_workspace(&r, &big, 8.0, 1e-3) {
        Err(Error::LeavesWorkspace { time, point, .. }) => {
            assert!(time > 0.0 && time < 4.0, "{time}");
            let p = big.pose(time).x;
            assert_eq!(point, [p.x, p.y, p.z]);
        }
        other => panic!("expected LeavesWorkspace, got {other:?}"),
    }
    check_workspace(&r, &Circle::paper(), 8.0, 1e-3).unwrap();
    check_workspace(&r, &Circle::helix(), 8.0, 1e-3).unwrap();
    check_workspace(&r, &PickPlace::default(), 8.0, 1e-3).unwrap();
}
