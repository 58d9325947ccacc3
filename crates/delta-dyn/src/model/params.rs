//! The robot's parameters: geometry, masses, friction, limits. SI units;
//! defaults from `docs/MODEL.md` §8 (the paper gives the robot only as a figure).

use crate::error::{Error, check};
use serde::{Deserialize, Serialize};

/// Geometry, masses, inertias, friction and limits of a Delta robot.
///
/// The frame: z up, gravity along −z, origin at the centre of the base
/// (the plane of the shoulder axes). Arm `i` lies in the vertical plane at
/// angle `shoulder_angles_deg[i]` from +x; `q_i > 0` rotates it down.
///
/// Loaded from and saved to TOML with these field names; missing keys take
/// their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeltaParams {
    /// Distance from the base centre to each shoulder axis, m. Default 0.20
    /// (docs/MODEL.md §8).
    pub base_radius_m: f64,
    /// Distance from the platform centre to each forearm joint, m. Default
    /// 0.05 (docs/MODEL.md §8).
    pub platform_radius_m: f64,
    /// Active arm length (shoulder to elbow), m. Default 0.30 (docs/MODEL.md §8).
    pub arm_length_m: f64,
    /// Forearm (parallelogram) length, m. Default 0.70 (docs/MODEL.md §8), which
    /// puts the home (0, 0, −0.6769) mid-workspace with q = 23.68° on all
    /// arms.
    pub forearm_length_m: f64,
    /// Angle of each arm's plane from +x, degrees. Default 0, 120, 240
    /// (arm 1 on +x; docs/MODEL.md §8).
    pub shoulder_angles_deg: [f64; 3],
    /// Mass of one active arm, kg: a uniform rod, CoM at half its length,
    /// inertia m L²/3 about the shoulder. Default 1.0 (docs/MODEL.md §8).
    pub arm_mass_kg: f64,
    /// Elbow hardware of one arm, kg, a point mass at the elbow. Default
    /// 0.10 (docs/MODEL.md §8).
    pub elbow_mass_kg: f64,
    /// One arm's forearm pair, kg. Default 0.20 (docs/MODEL.md §8).
    pub forearm_mass_kg: f64,
    /// Share of the forearm mass lumped at the elbow, the rest at the
    /// platform (Codourey's approximation). Default 2/3 (docs/MODEL.md §8).
    pub forearm_elbow_share: f64,
    /// Travelling platform, kg (the payload is separate and can change at
    /// run time). Default 0.50 (docs/MODEL.md §8).
    pub platform_mass_kg: f64,
    /// Motor and gearbox inertia seen at the arm, kg·m². Default 0.020
    /// (gear ratio 20, rotor 5e-5 kg·m²; docs/MODEL.md §8).
    pub motor_inertia_kgm2: f64,
    /// Viscous friction at each joint, N·m·s/rad. Default 0.10 (docs/MODEL.md §8).
    pub viscous_friction_nms: f64,
    /// Coulomb friction at each joint, N·m. Default 0.20 (docs/MODEL.md §8).
    pub coulomb_friction_nm: f64,
    /// Velocity scale of the smoothed Coulomb sign, rad/s: the plant's
    /// Coulomb torque is `F_c q̇ / √(q̇² + ω_s²)`, within 0.5 % of the ideal
    /// `F_c sgn(q̇)` beyond 10 ω_s. It keeps the ODE Lipschitz for the fixed-step integrators
    /// (stiffness F_c/ω_s ≈ 20 N·m·s/rad at the default, stable for RK4 at
    /// 1 ms). Default 0.01 (our choice). Range: > 0.
    pub coulomb_smoothing_rad_s: f64,
    /// Gravity, m/s², along −z. Default 9.81.
    pub gravity_m_s2: f64,
    /// Lower joint limit, rad (arm up). Default −π/4 (our choice).
    pub joint_min_rad: f64,
    /// Upper joint limit, rad (arm down). Default π/2 (our choice).
    pub joint_max_rad: f64,
    /// Largest accepted Frobenius condition number of the Jacobian,
    /// `‖J‖_F ‖J⁻¹‖_F` (an upper bound of the 2-norm one); beyond it a
    /// configuration counts as singular. Default 100 (our choice; the home
    /// has about 5).
    pub max_condition: f64,
}

impl Default for DeltaParams {
    fn default() -> Self {
        Self {
            base_radius_m: 0.20,
            platform_radius_m: 0.05,
            arm_length_m: 0.30,
            forearm_length_m: 0.70,
            shoulder_angles_deg: [0.0, 120.0, 240.0],
            arm_mass_kg: 1.0,
            elbow_mass_kg: 0.10,
            forearm_mass_kg: 0.20,
            forearm_elbow_share: 2.0 / 3.0,
            platform_mass_kg: 0.50,
            motor_inertia_kgm2: 0.020,
            viscous_friction_nms: 0.10,
            coulomb_friction_nm: 0.20,
            coulomb_smoothing_rad_s: 0.01,
            gravity_m_s2: 9.81,
            joint_min_rad: -core::f64::consts::FRAC_PI_4,
            joint_max_rad: core::f64::consts::FRAC_PI_2,
            max_condition: 100.0,
        }
    }
}

/// The home position of the paper's experiments, m (Eqs. 62, 63).
pub const HOME: [f64; 3] = [0.0, 0.0, -0.6769];

impl DeltaParams {
    /// Checks every field; the home must also be reachable, which
    /// [`Delta::new`](crate::model::kinematics::Delta::new) checks.
    // Long on purpose: one check a field, in the fields' order, each naming
    // the field and its range.
    pub fn validate(&self) -> Result<(), Error> {
        let pos = "(0, inf)";
        let nonneg = "[0, inf)";
        check(
            "base_radius_m",
            self.base_radius_m,
            self.base_radius_m > 0.0,
            pos,
        )?;
        check(
            "platform_radius_m",
            self.platform_radius_m,
            self.platform_radius_m >= 0.0,
            nonneg,
        )?;
        check(
            "arm_length_m",
            self.arm_length_m,
            self.arm_length_m > 0.0,
            pos,
        )?;
        check(
            "forearm_length_m",
            self.forearm_length_m,
            self.forearm_length_m > self.arm_length_m,
            "(arm_length_m, inf)",
        )?;
        for &a in &self.shoulder_angles_deg {
            check(
                "shoulder_angles_deg",
                a,
                (-360.0..=360.0).contains(&a),
                "[-360, 360]",
            )?;
        }
        let [a0, a1, a2] = self.shoulder_angles_deg;
        let min_gap = [(a1 - a0), (a2 - a1), (a0 - a2)]
            .iter()
            .map(|d| d.rem_euclid(360.0).min(360.0 - d.rem_euclid(360.0)))
            .fold(f64::INFINITY, f64::min);
        check(
            "shoulder_angles_deg",
            min_gap,
            min_gap >= 30.0,
            "three angles at least 30 degrees apart",
        )?;
        check(
            "arm_mass_kg",
            self.arm_mass_kg,
            self.arm_mass_kg >= 0.0,
            nonneg,
        )?;
        check(
            "elbow_mass_kg",
            self.elbow_mass_kg,
            self.elbow_mass_kg >= 0.0,
            nonneg,
        )?;
        check(
            "forearm_mass_kg",
            self.forearm_mass_kg,
            self.forearm_mass_kg >= 0.0,
            nonneg,
        )?;
        check(
            "forearm_elbow_share",
            self.forearm_elbow_share,
            (0.0..=1.0).contains(&self.forearm_elbow_share),
            "[0, 1]",
        )?;
        check(
            "platform_mass_kg",
            self.platform_mass_kg,
            self.platform_mass_kg > 0.0,
            pos,
        )?;
        check(
            "motor_inertia_kgm2",
            self.motor_inertia_kgm2,
            self.motor_inertia_kgm2 >= 0.0,
            nonneg,
        )?;
        let inertia = self.arm_inertia();
        check(
            "arm_mass_kg + motor_inertia_kgm2",
            inertia,
            inertia > 0.0,
            "a positive arm inertia",
        )?;
        check(
            "viscous_friction_nms",
            self.viscous_friction_nms,
            self.viscous_friction_nms >= 0.0,
            nonneg,
        )?;
        check(
            "coulomb_friction_nm",
            self.coulomb_friction_nm,
            self.coulomb_friction_nm >= 0.0,
            nonneg,
        )?;
        check(
            "coulomb_smoothing_rad_s",
            self.coulomb_smoothing_rad_s,
            self.coulomb_smoothing_rad_s > 0.0,
            pos,
        )?;
        check(
            "gravity_m_s2",
            self.gravity_m_s2,
            self.gravity_m_s2 >= 0.0,
            nonneg,
        )?;
        check(
            "joint_min_rad",
            self.joint_min_rad,
            self.joint_min_rad > -core::f64::consts::PI,
            "(-pi, joint_max_rad)",
        )?;
        check(
            "joint_max_rad",
            self.joint_max_rad,
            self.joint_max_rad > self.joint_min_rad && self.joint_max_rad < core::f64::consts::PI,
            "(joint_min_rad, pi)",
        )?;
        check(
            "max_condition",
            self.max_condition,
            self.max_condition > 1.0,
            "(1, inf)",
        )?;
        Ok(())
    }

    /// Mass at each elbow: hardware plus the forearm's elbow share, kg.
    pub fn elbow_effective_mass(&self) -> f64 {
        self.elbow_mass_kg + self.forearm_elbow_share * self.forearm_mass_kg
    }

    /// Mass moving with the platform without payload: platform plus the
    /// platform share of the three forearms, kg.
    pub fn platform_effective_mass(&self) -> f64 {
        self.platform_mass_kg + 3.0 * (1.0 - self.forearm_elbow_share) * self.forearm_mass_kg
    }

    /// Inertia of one arm about its shoulder with motor and elbow mass
    /// (`I_L` of Eq. 2), kg·m².
    pub fn arm_inertia(&self) -> f64 {
        let l = self.arm_length_m;
        self.arm_mass_kg * l * l / 3.0
            + self.motor_inertia_kgm2
            + self.elbow_effective_mass() * l * l
    }

    /// Every mass and inertia scaled by `factor` (a model mismatch for
    /// model-based controllers: 1.2 is a model 20 % too heavy).
    pub fn with_mass_scale(&self, factor: f64) -> Self {
        Self {
            arm_mass_kg: self.arm_mass_kg * factor,
            elbow_mass_kg: self.elbow_mass_kg * factor,
            forearm_mass_kg: self.forearm_mass_kg * factor,
            platform_mass_kg: self.platform_mass_kg * factor,
            motor_inertia_kgm2: self.motor_inertia_kgm2 * factor,
            ..self.clone()
        }
    }

    /// Whether `other` has the same kinematics: the geometry, the joint
    /// limits and the singularity bound, everything inverse kinematics and
    /// the workspace check read (masses, friction and gravity are not).
    /// Robots that agree here have the same joint references along any
    /// trajectory, bit for bit ([`WorkspaceChecks`](crate::sim::workspace_checks::WorkspaceChecks)
    /// shares them).
    pub fn same_kinematics(&self, other: &Self) -> bool {
        // Destructured, so that a new field does not compile until it is
        // put on one side or the other.
        let Self {
            base_radius_m,
            platform_radius_m,
            arm_length_m,
            forearm_length_m,
            shoulder_angles_deg,
            joint_min_rad,
            joint_max_rad,
            max_condition,
            arm_mass_kg: _,
            elbow_mass_kg: _,
            forearm_mass_kg: _,
            forearm_elbow_share: _,
            platform_mass_kg: _,
            motor_inertia_kgm2: _,
            viscous_friction_nms: _,
            coulomb_friction_nm: _,
            coulomb_smoothing_rad_s: _,
            gravity_m_s2: _,
        } = self;
        *base_radius_m == other.base_radius_m
            && *platform_radius_m == other.platform_radius_m
            && *arm_length_m == other.arm_length_m
            && *forearm_length_m == other.forearm_length_m
            && *shoulder_angles_deg == other.shoulder_angles_deg
            && *joint_min_rad == other.joint_min_rad
            && *joint_max_rad == other.joint_max_rad
            && *max_condition == other.max_condition
    }

    /// Both friction coefficients scaled by `factor`.
    pub fn with_friction_scale(&self, factor: f64) -> Self {
        Self {
            viscous_friction_nms: self.viscous_friction_nms * factor,
            coulomb_friction_nm: self.coulomb_friction_nm * factor,
            ..self.clone()
        }
    }

    /// Parses TOML (missing keys take their defaults) and validates.
    pub fn from_toml_str(s: &str) -> Result<Self, Error> {
        let p: Self = crate::input::parse_toml("<string>", s)?;
        p.validate()?;
        Ok(p)
    }

    /// Reads and validates a TOML file.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let p: Self = crate::input::load_toml(path.as_ref())?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as TOML.
    pub fn to_toml(&self) -> String {
        // Serializing a struct of numbers cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }
}
