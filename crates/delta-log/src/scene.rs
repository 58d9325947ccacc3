//! The 3-D scene, the platform's frame and the tool paths, written from
//! templates made once per log from the robot's geometry.

use crate::json_template::{JsonTemplate, placeholder};
use crate::messages::{self, FrameTransform, Pose, SceneUpdate, Stamp};
use delta_dyn::Vector3;
use delta_dyn::model::Delta;

/// The JSON messages written from templates ([`crate::json_template`]),
/// made once per log from the robot's geometry.
pub(crate) struct Templates {
    /// `/robot`: the numbers of [`scene_numbers`].
    pub(crate) scene: JsonTemplate<24>,
    /// `/tf`: the platform's position.
    pub(crate) tf: JsonTemplate<3>,
    /// A path's pose: the tool's position.
    pub(crate) pose: JsonTemplate<3>,
}

impl Templates {
    pub(crate) fn new(robot: &Delta) -> Result<Self, delta_dyn::Error> {
        let v = |k: usize| Vector3::new(placeholder(k), placeholder(k + 1), placeholder(k + 2));
        let (elbows, joints) = ([v(6), v(9), v(12)], [v(15), v(18), v(21)]);
        let scene = scene_at(robot, Stamp::PLACEHOLDER, &v(0), &v(3), &elbows, &joints);
        let tf = FrameTransform::platform(Stamp::PLACEHOLDER, &v(0));
        // The placeholders are negative and of the order of 1e-300: no
        // valid robot has such a length, so the templates are always made.
        fn made<const N: usize>(
            t: Option<JsonTemplate<N>>,
            what: &str,
        ) -> Result<JsonTemplate<N>, delta_dyn::Error> {
            t.ok_or_else(|| {
                delta_dyn::Error::Sink(format!("the MCAP log's {what} template could not be made"))
            })
        }
        Ok(Self {
            scene: made(JsonTemplate::new(&scene, true), "scene")?,
            tf: made(JsonTemplate::new(&tf, true), "frame")?,
            pose: made(JsonTemplate::new(&Pose::at(&v(0)), false), "pose")?,
        })
    }
}

/// The elbows at joint angles `q`, and the forearms' platform ends with the
/// platform at `x` (m).
pub(crate) fn moving_points(
    robot: &Delta,
    q: &Vector3<f64>,
    x: &Vector3<f64>,
) -> ([Vector3<f64>; 3], [Vector3<f64>; 3]) {
    let r = robot.params().platform_radius_m;
    (
        core::array::from_fn(|i| robot.elbow(i, q[i])),
        core::array::from_fn(|i| x + robot.arm_direction(i) * r),
    )
}

/// The numbers of a scene message that change, in the order of its
/// template: the platform, the target, the elbows, the forearms' ends.
pub(crate) fn scene_numbers(
    x: &Vector3<f64>,
    x_ref: &Vector3<f64>,
    elbows: &[Vector3<f64>; 3],
    joints: &[Vector3<f64>; 3],
) -> [f64; 24] {
    let mut n = [0.0; 24];
    let points = [x, x_ref].into_iter().chain(elbows).chain(joints);
    for (chunk, p) in n.chunks_exact_mut(3).zip(points) {
        chunk.copy_from_slice(p.as_slice());
    }
    n
}

/// The scene message: the base and the shoulders from the robot, the rest
/// from the moving points.
pub(crate) fn scene_at(
    robot: &Delta,
    timestamp: Stamp,
    x: &Vector3<f64>,
    x_ref: &Vector3<f64>,
    elbows: &[Vector3<f64>; 3],
    joints: &[Vector3<f64>; 3],
) -> SceneUpdate {
    let p = robot.params();
    let mut base = Vec::with_capacity(4);
    let mut arms = Vec::with_capacity(6);
    let mut forearms = Vec::with_capacity(6);
    for i in 0..3 {
        let shoulder = robot.arm_direction(i) * p.base_radius_m;
        base.push(messages::Point::from(&shoulder));
        arms.extend([messages::Point::from(&shoulder), (&elbows[i]).into()]);
        forearms.extend([messages::Point::from(&elbows[i]), (&joints[i]).into()]);
    }
    base.push(base[0]);
    SceneUpdate::delta(
        timestamp,
        x,
        x_ref,
        2.0 * p.platform_radius_m,
        [base, arms, forearms],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::stamp;
    use delta_dyn::model::DeltaParams;

    /// The templates write the bytes serde writes for the typed messages,
    /// for two robots and poses all over (and off) the workspace.
    #[test]
    fn templates_write_what_serde_writes() {
        let odd = DeltaParams {
            base_radius_m: 0.1234567,
            platform_radius_m: 0.0371,
            shoulder_angles_deg: [0.0, 115.5, 240.0],
            ..DeltaParams::default()
        };
        for params in [DeltaParams::default(), odd] {
            let robot = Delta::new(params).unwrap();
            let tpl = Templates::new(&robot).unwrap();
            let mut rng = delta_dyn::sim::Gaussian::new(0x2545_f491_4f6c_dd1d);
            let mut uniform = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
            for k in 0..500 {
                let t = k as f64 * 0.0213;
                let mut v =
                    || Vector3::new(uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.2, 0.0));
                let (q, x, x_ref) = (v(), v(), v());
                let (elbows, joints) = moving_points(&robot, &q, &x);
                let scene = scene_at(&robot, stamp(t), &x, &x_ref, &elbows, &joints);
                let mut out = Vec::new();
                let numbers = scene_numbers(&x, &x_ref, &elbows, &joints);
                tpl.scene.write(&mut out, stamp(t), &numbers).unwrap();
                assert_eq!(out, serde_json::to_vec(&scene).unwrap(), "scene {k}");
                let xs = [x.x, x.y, x.z];
                out.clear();
                tpl.tf.write(&mut out, stamp(t), &xs).unwrap();
                let tf = FrameTransform::platform(stamp(t), &x);
                assert_eq!(out, serde_json::to_vec(&tf).unwrap(), "tf {k}");
                out.clear();
                tpl.pose.write(&mut out, stamp(t), &xs).unwrap();
                assert_eq!(out, serde_json::to_vec(&Pose::at(&x)).unwrap(), "pose {k}");
            }
        }
    }
}
