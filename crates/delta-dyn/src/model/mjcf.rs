//! The robot as a MuJoCo model (MJCF), for MuJoCo's viewer and as an
//! independent check of the dynamics.
//!
//! Codourey's model (paper Eqs. 2–4, `docs/MODEL.md` §7) is exact
//! Lagrangian mechanics of rigid arms, point masses at the elbows and a
//! point mass at the platform joined by massless forearms. The export
//! builds exactly that system, which MuJoCo can express without
//! approximation:
//!
//! - each **arm** a body on a hinge at its shoulder (the axis `ẑ × u_i`, so
//!   `q_i > 0` turns it down, as here) carrying the rod (`m_a`, CoM at
//!   `L_a/2`, `m_a L_a²/3` about the shoulder) and the elbow's effective
//!   mass (hardware plus the forearms' elbow share) lumped in one
//!   `inertial`; the motor's reflected inertia is the hinge's `armature`;
//! - the **platform** a body on three slide joints (the parallelograms keep
//!   it level, so it only translates) with the platform's effective mass
//!   and, as a child body, the payload;
//! - each **forearm** a spatial tendon from the elbow to the platform joint
//!   whose length an `equality` constraint holds at `L_b`: the closed chain
//!   (which URDF cannot express) with no forearm mass left over to lump;
//! - viscous friction as joint `damping`, Coulomb friction as
//!   `frictionloss` (MuJoCo's exact dry friction; the simulator here
//!   smooths the sign within a few `coulomb_smoothing_rad_s` of rest);
//! - three `motor` actuators on the shoulders, torque in N·m, unlimited.
//!
//! Where MuJoCo cannot follow exactly: its constraints are soft (the
//! export sets the stiffest `solref`/`solimp` MuJoCo accepts at the
//! timestep), bodies with joints need a positive mass and inertia (masses
//! and the inertias about axes that cannot turn are floored at 1e-9), and
//! the dry friction differs near rest as said. The cross-check of sim 1
//! with PD (`crates/py-slit2fnn/tests/test_mujoco.py`) measures what these
//! cost.
//!
//! The model's reference pose (all `qpos` zero) has the arms horizontal and
//! the platform where forward kinematics puts it; the keyframe `home` is the
//! paper's home (0, 0, −0.6769) m.

use crate::error::Error;
use crate::model::dynamics::check_payload;
use crate::model::kinematics::Delta;
use crate::model::params::HOME;
use core::fmt::Write;
use nalgebra::Vector3;

/// The smallest mass and inertia written, kg and kg·m² (MuJoCo refuses a
/// moving body without).
const FLOOR: f64 = 1e-9;

/// MuJoCo's timestep in the export, s: the default control period with
/// RK4, as the simulator here integrates (a finer step, or MuJoCo's
/// `implicitfast`, leaves the joint errors of interest as they are).
pub const MJCF_TIMESTEP_S: f64 = 1e-3;

/// An `f64` as MJCF text: the shortest decimal that reads back to the same
/// value.
struct N(f64);

impl core::fmt::Display for N {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        // `{:?}` is Rust's shortest round-trip form; MJCF reads `1e-9`.
        write!(f, "{:?}", self.0)
    }
}

struct V(Vector3<f64>);

impl core::fmt::Display for V {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} {} {}", N(self.0.x), N(self.0.y), N(self.0.z))
    }
}

impl Delta {
    /// The robot with `payload_kg` on the platform as a MuJoCo MJCF model
    /// (see the module documentation for what maps to what).
    ///
    /// ```
    /// # use delta_dyn::model::{Delta, DeltaParams};
    /// let robot = Delta::new(DeltaParams::default())?;
    /// let xml = robot.to_mjcf(2.0)?;
    /// assert!(xml.contains(r#"<motor name="shoulder1" joint="shoulder1""#));
    /// assert!(xml.contains(r#"<body name="payload""#));
    /// # Ok::<(), delta_dyn::Error>(())
    /// ```
    // One function on purpose (190 lines): the model's XML in document
    // order, read top to bottom like the file it writes.
    pub fn to_mjcf(&self, payload_kg: f64) -> Result<String, Error> {
        check_payload("payload_kg", payload_kg)?;
        let p = self.params();
        let zero = Vector3::zeros();
        // The reference pose: arms horizontal, the platform where the
        // forearms put it.
        let x0 = self.forward_kinematics(&zero)?;
        let home = Vector3::from(HOME);
        let q_home = self.inverse_kinematics(&home)?;
        let la = p.arm_length_m;
        let (ma, me) = (p.arm_mass_kg, p.elbow_effective_mass());
        let arm_mass = (ma + me).max(FLOOR);
        // The rod and the elbow mass as one inertial: CoM, and the inertia
        // about the hinge through the CoM so that about the shoulder it is
        // m_a L_a²/3 + m_e L_a² (the motor is the armature).
        let com = (0.5 * ma + me) * la / arm_mass;
        let about_shoulder = ma * la * la / 3.0 + me * la * la;
        let about_com = (about_shoulder - arm_mass * com * com).max(FLOOR);
        // MuJoCo's stiffest constraint: time constant 2 timesteps, critically
        // damped, impedance near 1 for any violation.
        let solref = format!("{} 1", N(2.0 * MJCF_TIMESTEP_S));
        let solimp = "0.9999 0.9999 0.001 0.5 2";

        let mut x = String::new();
        // Writing to a String cannot fail.
        let w = &mut x;
        let _ = writeln!(
            w,
            "<!-- A Delta robot exported by slit2fnn's delta-dyn {} (Codourey's model, see \
             delta_dyn::model::Delta::to_mjcf). SI units; payload {} kg. -->",
            env!("CARGO_PKG_VERSION"),
            N(payload_kg)
        );
        let _ = writeln!(w, r#"<mujoco model="delta">"#);
        let _ = writeln!(w, r#"  <compiler angle="radian" autolimits="true"/>"#);
        let _ = writeln!(
            w,
            r#"  <option timestep="{}" integrator="RK4" gravity="0 0 {}"/>"#,
            N(MJCF_TIMESTEP_S),
            N(-p.gravity_m_s2)
        );
        let _ = writeln!(
            w,
            r#"  <visual><global azimuth="120" elevation="-20"/></visual>"#
        );
        let _ = writeln!(w, r#"  <default>"#);
        let _ = writeln!(
            w,
            r#"    <geom contype="0" conaffinity="0" density="0" rgba="0.7 0.7 0.75 1"/>"#
        );
        let _ = writeln!(w, r#"    <equality solref="{solref}" solimp="{solimp}"/>"#);
        let _ = writeln!(w, r#"  </default>"#);
        let _ = writeln!(w, r#"  <worldbody>"#);
        let _ = writeln!(
            w,
            r#"    <light pos="0 0 1" dir="0 0 -1" directional="true"/>"#
        );
        let _ = writeln!(
            w,
            r#"    <geom name="base" type="cylinder" size="{} 0.01" rgba="0.3 0.3 0.35 1"/>"#,
            N(p.base_radius_m)
        );
        for i in 0..3 {
            let n = i + 1;
            let u = self.arm_direction(i);
            let shoulder = u * p.base_radius_m;
            let yaw = u.y.atan2(u.x);
            let _ = writeln!(
                w,
                r#"    <body name="arm{n}" pos="{}" euler="0 0 {}">"#,
                V(shoulder),
                N(yaw)
            );
            // In the arm's frame x runs along the arm and y is ẑ × u: a
            // positive turn about y takes x toward −z (the arm down).
            let _ = writeln!(
                w,
                r#"      <joint name="shoulder{n}" type="hinge" axis="0 1 0" range="{} {}" armature="{}" damping="{}" frictionloss="{}"/>"#,
                N(p.joint_min_rad),
                N(p.joint_max_rad),
                N(p.motor_inertia_kgm2),
                N(p.viscous_friction_nms),
                N(p.coulomb_friction_nm)
            );
            let _ = writeln!(
                w,
                r#"      <inertial pos="{} 0 0" mass="{}" diaginertia="{} {} {}"/>"#,
                N(com),
                N(arm_mass),
                N(FLOOR),
                N(about_com),
                N(about_com)
            );
            let _ = writeln!(
                w,
                r#"      <geom type="capsule" fromto="0 0 0 {} 0 0" size="0.012"/>"#,
                N(la)
            );
            let _ = writeln!(
                w,
                r#"      <site name="elbow{n}" pos="{} 0 0" size="0.015"/>"#,
                N(la)
            );
            let _ = writeln!(w, r#"    </body>"#);
        }
        let _ = writeln!(w, r#"    <body name="platform" pos="{}">"#, V(x0));
        for (axis, v) in ["x", "y", "z"].iter().zip(["1 0 0", "0 1 0", "0 0 1"]) {
            let _ = writeln!(
                w,
                r#"      <joint name="platform_{axis}" type="slide" axis="{v}"/>"#
            );
        }
        let _ = writeln!(
            w,
            r#"      <inertial pos="0 0 0" mass="{}" diaginertia="{} {} {}"/>"#,
            N(p.platform_effective_mass().max(FLOOR)),
            N(FLOOR),
            N(FLOOR),
            N(FLOOR)
        );
        let _ = writeln!(
            w,
            r#"      <geom type="cylinder" size="{} 0.008" rgba="0.2 0.5 0.8 1"/>"#,
            N(p.platform_radius_m.max(0.01))
        );
        let _ = writeln!(
            w,
            r#"      <site name="tcp" size="0.01" rgba="1 0.3 0.2 1"/>"#
        );
        for i in 0..3 {
            let _ = writeln!(
                w,
                r#"      <site name="platform{}" pos="{}" size="0.01"/>"#,
                i + 1,
                V(self.arm_direction(i) * p.platform_radius_m)
            );
        }
        if payload_kg > 0.0 {
            let _ = writeln!(
                w,
                r#"      <body name="payload"><inertial pos="0 0 0" mass="{}" diaginertia="{} {} {}"/><geom type="box" size="0.03 0.03 0.03" pos="0 0 -0.03" rgba="0.9 0.6 0.1 1"/></body>"#,
                N(payload_kg),
                N(FLOOR),
                N(FLOOR),
                N(FLOOR)
            );
        }
        let _ = writeln!(w, r#"    </body>"#);
        let _ = writeln!(w, r#"  </worldbody>"#);
        let _ = writeln!(w, r#"  <tendon>"#);
        for n in 1..=3 {
            let _ = writeln!(
                w,
                r#"    <spatial name="forearm{n}" width="0.006" rgba="0.8 0.8 0.85 1"><site site="elbow{n}"/><site site="platform{n}"/></spatial>"#
            );
        }
        let _ = writeln!(w, r#"  </tendon>"#);
        // In the reference pose every forearm is exactly L_b long (the
        // platform is placed by forward kinematics), and MuJoCo holds a
        // tendon of a one-tendon equality at its reference length.
        let _ = writeln!(w, r#"  <equality>"#);
        for n in 1..=3 {
            let _ = writeln!(
                w,
                r#"    <tendon name="forearm{n}_length" tendon1="forearm{n}"/>"#
            );
        }
        let _ = writeln!(w, r#"  </equality>"#);
        let _ = writeln!(w, r#"  <actuator>"#);
        for n in 1..=3 {
            let _ = writeln!(
                w,
                r#"    <motor name="shoulder{n}" joint="shoulder{n}" gear="1"/>"#
            );
        }
        let _ = writeln!(w, r#"  </actuator>"#);
        let slide = home - x0;
        let _ = writeln!(w, r#"  <keyframe>"#);
        let _ = writeln!(
            w,
            r#"    <key name="home" qpos="{} {} {} {}"/>"#,
            N(q_home.x),
            N(q_home.y),
            N(q_home.z),
            V(slide)
        );
        let _ = writeln!(w, r#"  </keyframe>"#);
        let _ = writeln!(w, r#"</mujoco>"#);
        Ok(x)
    }
}
