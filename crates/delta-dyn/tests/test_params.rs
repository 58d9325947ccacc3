//! Parameters: TOML round trip, defaults, validation naming the field.
use delta_dyn::Error;
use delta_dyn::model::{Delta, DeltaParams};

#[test]
fn toml_round_trip_and_partial_files() {
    let p = DeltaParams {
        arm_mass_kg: 1.3,
        shoulder_angles_deg: [90.0, 210.0, 330.0],
        ..DeltaParams::default()
    };
    let back = DeltaParams::from_toml_str(&p.to_toml()).unwrap();
    assert_eq!(back, p);
    let partial = DeltaParams::from_toml_str("payload_free = 1").unwrap_err();
    assert!(
        partial.to_string().contains("payload_free"),
        "unknown keys are named: {partial}"
    );
    let q = DeltaParams::from_toml_str("arm_length_m = 0.31\n").unwrap();
    assert_eq!(q.arm_length_m, 0.31);
    assert_eq!(q.forearm_length_m, 0.70, "missing keys take their defaults");
    assert!(Delta::new(q).is_ok());
}

#[test]
fn invalid_parameters_name_the_field() {
    let d = DeltaParams::default;
    let cases = [
        (
            DeltaParams {
                base_radius_m: 0.0,
                ..d()
            },
            "base_radius_m",
        ),
        (
            DeltaParams {
                forearm_length_m: 0.2,
                ..d()
            },
            "forearm_length_m",
        ),
        (
            DeltaParams {
                forearm_elbow_share: 1.5,
                ..d()
            },
            "forearm_elbow_share",
        ),
        (
            DeltaParams {
                platform_mass_kg: -1.0,
                ..d()
            },
            "platform_mass_kg",
        ),
        (
            DeltaParams {
                viscous_friction_nms: f64::NAN,
                ..d()
            },
            "viscous_friction_nms",
        ),
        (
            DeltaParams {
                coulomb_smoothing_rad_s: 0.0,
                ..d()
            },
            "coulomb_smoothing_rad_s",
        ),
        (
            DeltaParams {
                shoulder_angles_deg: [0.0, 10.0, 240.0],
                ..d()
            },
            "shoulder_angles_deg",
        ),
        (
            DeltaParams {
                joint_max_rad: -1.0,
                ..d()
            },
            "joint_max_rad",
        ),
        (
            DeltaParams {
                max_condition: 0.5,
                ..d()
            },
            "max_condition",
        ),
    ];
    for (p, name) in cases {
        match Delta::new(p) {
            Err(Error::InvalidParam { field, .. }) => assert_eq!(field, name),
            other => panic!("{name}: expected InvalidParam, got {other:?}"),
        }
    }
    // Valid numbers that cannot reach the home.
    let short = DeltaParams {
        arm_length_m: 0.1,
        forearm_length_m: 0.3,
        ..d()
    };
    assert!(matches!(
        Delta::new(short),
        Err(Error::HomeUnreachable { .. })
    ));
}

#[test]
fn model_mismatch_scales_every_mass() {
    let p = DeltaParams::default();
    let m = p.with_mass_scale(1.2);
    assert!((m.arm_inertia() / p.arm_inertia() - 1.2).abs() < 1e-12);
    assert!((m.platform_effective_mass() / p.platform_effective_mass() - 1.2).abs() < 1e-12);
    let f = p.with_friction_scale(2.0);
    assert_eq!((f.viscous_friction_nms, f.coulomb_friction_nm), (0.2, 0.4));
}
