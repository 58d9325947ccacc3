//! Dynamics: energy conservation, dissipation, inverse/forward
//! consistency, and the holding torque against a hand computation.
use delta_dyn::Vector3;
use delta_dyn::model::{Delta, DeltaParams, Integrator, State};
use proptest::prelude::*;

fn frictionless() -> DeltaParams {
    DeltaParams {
        viscous_friction_nms: 0.0,
        coulomb_friction_nm: 0.0,
        ..DeltaParams::default()
    }
}

/// Total energy computed from positions: kinetic energy of the arms (rod
/// and motor), the elbow point masses and the platform point mass, with
/// velocities from central differences of positions; potential of arm
/// centres of mass, elbows and platform. Independent of `A(q)`.
fn energy(r: &Delta, s: &State, payload: f64) -> f64 {
    let p = r.params();
    let (la, g) = (p.arm_length_m, p.gravity_m_s2);
    let me = p.elbow_mass_kg + p.forearm_elbow_share * p.forearm_mass_kg;
    let mn = p.platform_mass_kg + 3.0 * (1.0 - p.forearm_elbow_share) * p.forearm_mass_kg + payload;
    let i_rot = p.arm_mass_kg * la * la / 3.0 + p.motor_inertia_kgm2;
    let h = 1e-6;
    let x = r.forward_kinematics(&s.q).unwrap();
    let xd = (r.forward_kinematics(&(s.q + s.qd * h)).unwrap()
        - r.forward_kinematics(&(s.q - s.qd * h)).unwrap())
        / (2.0 * h);
    let mut kin = 0.5 * mn * xd.norm_squared();
    let mut pot = mn * g * x.z;
    for i in 0..3 {
        let ed = (r.elbow(i, s.q[i] + s.qd[i] * h) - r.elbow(i, s.q[i] - s.qd[i] * h)) / (2.0 * h);
        kin += 0.5 * i_rot * s.qd[i] * s.qd[i] + 0.5 * me * ed.norm_squared();
        let z_elbow = -la * s.q[i].sin();
        pot += p.arm_mass_kg * g * 0.5 * z_elbow + me * g * z_elbow;
    }
    kin + pot
}

fn home(r: &Delta) -> Vector3<f64> {
    r.inverse_kinematics(&Vector3::new(0.0, 0.0, -0.6769))
        .unwrap()
}

/// Runs RK4 with τ = 0 and returns the largest relative energy drift.
fn drift(r: &Delta, qd0: Vector3<f64>, payload: f64, seconds: f64) -> f64 {
    let mut s = State {
        q: home(r),
        qd: qd0,
    };
    let e0 = energy(r, &s, payload);
    let scale = e0.abs().max(1e-3);
    let dt = 1e-4;
    let mut worst = 0.0f64;
    for _ in 0..(seconds / dt).round() as usize {
        s = Integrator::Rk4
            .step(r, &s, &Vector3::zeros(), payload, dt)
            .unwrap();
        worst = worst.max(((energy(r, &s, payload) - e0) / scale).abs());
    }
    assert!((s.q - home(r)).norm() > 0.05, "the robot did move");
    worst
}

#[test]
fn rk4_conserves_energy_without_friction() {
    // Without gravity, 2 s of coupled free motion from an asymmetric kick:
    // all the energy is kinetic and A(q) changes along the way.
    let r = Delta::new(DeltaParams {
        gravity_m_s2: 0.0,
        ..frictionless()
    })
    .unwrap();
    let d = drift(&r, Vector3::new(0.25, -0.15, 0.05), 0.7, 2.0);
    eprintln!("drift without gravity over 2 s: {d:e}");
    assert!(d < 1e-8, "relative energy drift {d:e} (no gravity, 2 s)");
    // With gravity and τ = 0 the robot falls into the hanging
    // configuration, a parallel singularity (forearms vertical), about
    // 0.65 s after leaving the home: test the 0.5 s before it.
    let r = Delta::new(frictionless()).unwrap();
    let d = drift(&r, Vector3::new(0.8, -0.5, 0.2), 0.7, 0.5);
    eprintln!("drift with gravity over 0.5 s: {d:e}");
    assert!(d < 1e-8, "relative energy drift {d:e} (gravity, 0.5 s)");
}

#[test]
fn friction_only_dissipates() {
    let r = Delta::new(DeltaParams::default()).unwrap();
    let mut s = State {
        q: home(&r),
        qd: Vector3::new(0.8, -0.5, 0.2),
    };
    let mut e = energy(&r, &s, 0.0);
    let e0 = e;
    for _ in 0..20_000 {
        s = Integrator::Rk4
            .step(&r, &s, &Vector3::zeros(), 0.0, 1e-4)
            .unwrap();
        let e1 = energy(&r, &s, 0.0);
        assert!(e1 <= e + 1e-9, "energy rose from {e} to {e1}");
        e = e1;
    }
    assert!(e < e0 - 0.1, "friction removed energy: {e0} -> {e}");
}

#[test]
fn semi_implicit_euler_tracks_rk4() {
    let r = Delta::new(DeltaParams::default()).unwrap();
    let s0 = State {
        q: home(&r),
        qd: Vector3::new(0.3, 0.0, -0.2),
    };
    let (mut a, mut b) = (s0, s0);
    let tau = Vector3::new(-2.0, -2.5, -3.0);
    for _ in 0..1000 {
        a = Integrator::Rk4.step(&r, &a, &tau, 0.0, 1e-4).unwrap();
        b = Integrator::SemiImplicitEuler
            .step(&r, &b, &tau, 0.0, 1e-4)
            .unwrap();
    }
    assert!((a.q - b.q).norm() < 1e-3, "{} vs {}", a.q, b.q);
}

proptest! {
    #[test]
    fn inverse_dynamics_undoes_forward_dynamics(
        x in (-0.15f64..0.15, -0.15f64..0.15, -0.75f64..-0.6),
        qd in proptest::array::uniform3(-4.0f64..4.0),
        tau in proptest::array::uniform3(-20.0f64..20.0),
        payload in 0.0f64..5.0,
    ) {
        let r = Delta::new(DeltaParams::default()).unwrap();
        let q = r.inverse_kinematics(&Vector3::new(x.0, x.1, x.2));
        prop_assume!(q.is_ok());
        let q = q.unwrap();
        let (qd, tau) = (Vector3::from(qd), Vector3::from(tau));
        let qdd = r.forward_dynamics(&q, &qd, &tau, payload).unwrap();
        let back = r.inverse_dynamics(&q, &qd, &qdd, payload).unwrap();
        // Two different solutions of the same mechanics (forward: the
        // forearm forces; inverse: Codourey's A(q)): they agree to rounding.
        prop_assert!((back - tau).norm() < 1e-11 * (1.0 + tau.norm()), "{back} vs {tau}");
    }
}

#[test]
fn holding_torque_at_home_matches_a_hand_computation() {
    let p = DeltaParams::default();
    let r = Delta::new(p.clone()).unwrap();
    let q0 = home(&r)[0];
    let payload = 2.0;
    // By symmetry the platform moves straight down when all arms turn
    // together: z(q) = −L_a sin q − √(L_b² − ρ²), ρ = R − r + L_a cos q.
    let (la, lb, g) = (p.arm_length_m, p.forearm_length_m, p.gravity_m_s2);
    let rho = p.base_radius_m - p.platform_radius_m + la * q0.cos();
    let dz_dq = -la * q0.cos() - rho * la * q0.sin() / (lb * lb - rho * rho).sqrt();
    // Virtual work: each arm carries a third of the platform weight, and
    // its own rod (CoM at L_a/2) and elbow mass.
    let m_elbow = p.elbow_mass_kg + (2.0 / 3.0) * p.forearm_mass_kg;
    let m_plat = p.platform_mass_kg + (1.0 / 3.0) * 3.0 * p.forearm_mass_kg + payload;
    let arm = g * la * (0.5 * p.arm_mass_kg + m_elbow) * q0.cos();
    let want = m_plat * g * dz_dq / 3.0 - arm;
    let hold = r.gravity_torque(&home(&r), payload).unwrap();
    for t in hold.iter() {
        assert!((t - want).abs() < 1e-9, "{t} vs {want}");
    }
    assert!(want < 0.0, "the motors push the arms up");
    // And it holds: zero acceleration at rest under that torque.
    let qdd = r
        .forward_dynamics(&home(&r), &Vector3::zeros(), &hold, payload)
        .unwrap();
    assert!(qdd.norm() < 1e-9, "{qdd}");
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_grows_with_payload() {
    let r = Delta::new(DeltaParams::default()).unwrap();
    let q = r
        .inverse_kinematics(&Vector3::new(0.1, -0.05, -0.7))
        .unwrap();
    let a0 = r.mass_matrix(&q, 0.0).unwrap();
    let a2 = r.mass_matrix(&q, 2.0).unwrap();
    assert!((a0 - a0.transpose()).norm() < 1e-15);
    assert!(a0.cholesky().is_some());
    assert!(
        (a2 - a0)
            .symmetric_eigenvalues()
            .iter()
            .all(|&l| l >= -1e-15)
    );
    assert!((a2 - a0).trace() > 0.0);
}
