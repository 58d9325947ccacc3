//! Kinematics: IK and FK invert each other, the Jacobian and J̇q̇ match
//! finite differences, and bad points give typed errors.
use approx::assert_relative_eq;
use delta_dyn::model::{Delta, DeltaParams};
use delta_dyn::{Error, Vector3};
use proptest::prelude::*;

fn robot() -> Delta {
    Delta::new(DeltaParams::default()).unwrap()
}

/// Points of the useful workspace: a cylinder of radius 0.2 m around the
/// axis, 0.15 m high around the home height.
fn point() -> impl Strategy<Value = Vector3<f64>> {
    (-0.2f64..0.2, -0.2f64..0.2, -0.78f64..-0.58).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #[test]
    fn fk_of_ik_is_the_identity(x in point()) {
        let r = robot();
        let q = r.inverse_kinematics(&x);
        prop_assume!(q.is_ok());
        let back = r.forward_kinematics(&q.unwrap()).unwrap();
        prop_assert!((back - x).norm() < 1e-10, "{x} -> {back}");
    }

    #[test]
    fn ik_of_fk_is_the_identity(x in point()) {
        let r = robot();
        let q = r.inverse_kinematics(&x);
        prop_assume!(q.is_ok());
        let q = q.unwrap();
        let q2 = r.inverse_kinematics(&r.forward_kinematics(&q).unwrap()).unwrap();
        prop_assert!((q2 - q).norm() < 1e-10);
    }

    // The FK's closed form (the circumcentre of the three sphere centres
    // moved along their normal) against the textbook trilateration in the
    // frame of the centres, and against its own definition: a point at the
    // forearm length from every centre, the lower of the two.
    #[test]
    fn fk_is_the_lower_point_at_forearm_length_from_the_three_centres(
        q in proptest::array::uniform3(-0.6f64..1.4),
    ) {
        let r = robot();
        let p = r.params();
        let q = Vector3::from(q);
        let centres = [0, 1, 2].map(|i| r.elbow(i, q[i]) - r.arm_direction(i) * p.platform_radius_m);
        let x = r.forward_kinematics(&q);
        let frame = trilateration_in_the_frame(&centres, p.forearm_length_m);
        prop_assert_eq!(x.is_ok(), frame.is_some(), "{:?} / {:?}", x, frame);
        let Ok(x) = x else { return Ok(()) };
        let (lower, upper) = frame.unwrap();
        prop_assert!((x - lower).norm() < 1e-13, "{x} / {lower}");
        prop_assert!(x.z <= upper.z);
        for c in centres {
            prop_assert!(((x - c).norm() - p.forearm_length_m).abs() < 1e-13);
        }
    }

    #[test]
    fn jacobian_matches_central_differences_of_fk(x in point()) {
        let r = robot();
        let q = r.inverse_kinematics(&x);
        prop_assume!(q.is_ok());
        let q = q.unwrap();
        let j = r.jacobian(&q);
        prop_assume!(j.is_ok());
        let j = j.unwrap();
        let h = 1e-6;
        for c in 0..3 {
            let mut dq = Vector3::zeros();
            dq[c] = h;
            let fd = (r.forward_kinematics(&(q + dq)).unwrap() - r.forward_kinematics(&(q - dq)).unwrap()) / (2.0 * h);
            for row in 0..3 {
                prop_assert!((j[(row, c)] - fd[row]).abs() < 1e-7 * (1.0 + fd[row].abs()), "J[{row},{c}] {} vs {}", j[(row, c)], fd[row]);
            }
        }
    }

    #[test]
    fn jdot_qdot_matches_differences_of_j_qdot(x in point(), qd in proptest::array::uniform3(-3.0f64..3.0)) {
        let r = robot();
        let q = r.inverse_kinematics(&x);
        prop_assume!(q.is_ok());
        let q = q.unwrap();
        prop_assume!(r.jacobian(&q).is_ok());
        let qd = Vector3::from(qd);
        // d/dt (J(q(t)) q̇) along q(t) = q + q̇ t at fixed q̇.
        let h = 1e-6;
        let jq = |s: f64| r.kin(&(q + qd * s)).unwrap().j * qd;
        let fd = (jq(h) - jq(-h)) / (2.0 * h);
        let an = r.jdot_qdot(&q, &qd).unwrap();
        prop_assert!((an - fd).norm() < 1e-6 * (1.0 + fd.norm()), "{an} vs {fd}");
    }
}

#[test]
fn home_is_the_paper_configuration() {
    let r = robot();
    let q = r
        .inverse_kinematics(&Vector3::new(0.0, 0.0, -0.6769))
        .unwrap();
    for qi in q.iter() {
        assert_relative_eq!(qi.to_degrees(), 23.68, epsilon = 0.005); // docs/MODEL.md §8
    }
    // Elbow-out: every elbow lies outside its shoulder circle.
    for i in 0..3 {
        let e = r.elbow(i, q[i]);
        assert!(e.xy().norm() > r.params().base_radius_m);
    }
}

#[test]
fn unreachable_points_are_errors() {
    let r = robot();
    match r.inverse_kinematics(&Vector3::new(0.0, 0.0, -1.2)) {
        Err(Error::Unreachable { point, arm }) => {
            assert_eq!(point, [0.0, 0.0, -1.2]);
            assert!((1..=3).contains(&arm));
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    let err = r
        .inverse_kinematics(&Vector3::new(f64::NAN, 0.0, -0.6))
        .unwrap_err();
    assert!(
        matches!(err, Error::Unreachable { .. }),
        "NaN is unreachable, not NaN: {err}"
    );
}

#[test]
fn joint_limits_are_errors() {
    // Limits that admit the home (23.68°) but not a point 7 cm lower.
    let r = Delta::new(DeltaParams {
        joint_max_rad: 0.5,
        ..DeltaParams::default()
    })
    .unwrap();
    match r.inverse_kinematics(&Vector3::new(0.0, 0.0, -0.75)) {
        Err(Error::OutOfLimit {
            joint,
            position,
            max,
            ..
        }) => {
            assert_eq!((joint, max), (1, 0.5));
            assert!(position > 0.5);
        }
        other => panic!("expected OutOfLimit, got {other:?}"),
    }
    assert!(matches!(
        robot().jacobian(&Vector3::new(2.0, 0.3, 0.3)),
        Err(Error::OutOfLimit { joint: 1, .. })
    ));
}

#[test]
fn near_singular_configurations_are_errors() {
    // The workspace boundary: arms and forearms nearly aligned (serial
    // singularity); with a strict bound even the home is refused.
    let r = robot();
    let mut z = -0.6769;
    let mut last = None;
    while z > -1.1 {
        z -= 0.002;
        match r
            .inverse_kinematics(&Vector3::new(0.0, 0.0, z))
            .and_then(|q| r.jacobian(&q))
        {
            Ok(_) => continue,
            Err(e) => {
                last = Some(e);
                break;
            }
        }
    }
    let e = last.expect("going down leaves the workspace");
    assert!(
        matches!(
            e,
            Error::Singular { .. } | Error::OutOfLimit { .. } | Error::Unreachable { .. }
        ),
        "{e}"
    );
    let strict = Delta::new(DeltaParams {
        max_condition: 1.5,
        ..DeltaParams::default()
    });
    assert!(
        matches!(strict, Err(Error::HomeUnreachable { .. })),
        "{strict:?}"
    );
    let q = robot()
        .inverse_kinematics(&Vector3::new(0.0, 0.0, -0.6769))
        .unwrap();
    let c = robot().kin(&q).unwrap().condition();
    assert!(c > 1.5 && c < 10.0, "the home is well conditioned: {c}");
}

#[test]
fn fk_without_assembly_is_an_error() {
    // A wide base with short forearms: with all arms raised the three
    // forearm spheres do not meet.
    let p = DeltaParams {
        base_radius_m: 0.6,
        platform_radius_m: 0.0,
        forearm_length_m: 0.75,
        ..DeltaParams::default()
    };
    let r = Delta::new(p).unwrap();
    assert!(matches!(
        r.forward_kinematics(&Vector3::new(-0.7, -0.7, -0.7)),
        Err(Error::NoAssembly { .. })
    ));
    // NaN angles give the error too, never a NaN position.
    assert!(matches!(
        robot().forward_kinematics(&Vector3::new(f64::NAN, 0.3, 0.3)),
        Err(Error::NoAssembly { .. })
    ));
}

/// Three spheres of radius `l` meeting, in the frame of their centres
/// (x along c1 − c0, y in their plane): the lower and the upper point.
fn trilateration_in_the_frame(
    c: &[Vector3<f64>; 3],
    l: f64,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let d = (c[1] - c[0]).norm();
    let ex = (c[1] - c[0]) / d;
    let i = ex.dot(&(c[2] - c[0]));
    let ey = (c[2] - c[0] - ex * i).normalize();
    let j = ey.dot(&(c[2] - c[0]));
    let ez = ex.cross(&ey);
    let x = d / 2.0;
    let y = (i * i + j * j - 2.0 * i * x) / (2.0 * j);
    let z2 = l * l - x * x - y * y;
    if !(z2 >= 0.0) {
        return None;
    }
    let (p, m) = (
        c[0] + ex * x + ey * y + ez * z2.sqrt(),
        c[0] + ex * x + ey * y - ez * z2.sqrt(),
    );
    Some(if p.z < m.z { (p, m) } else { (m, p) })
}
