//! `Joints`: a robot's joint controllers stepped together.

use core::ops::Range;

use crate::controller::{Feedback, Output, Slit2fnn, check_dt};
use crate::error::Error;
use crate::learning::GuardStats;
use crate::network::Params;
use crate::real::Real;

/// The joints one lockstep takes at most: the lanes of one AVX2 register
/// of `f64` (an `f32` register's other four lanes stay unused, so that
/// both floats take the same chunks).
pub const LANES: usize = 4;

/// The chunks in which [`Joints`] steps `n` joints in lockstep, in order:
/// [`LANES`] joints each, except that a last chunk of one joint (which
/// has nothing to overlap with) is avoided by making the last two 3 and
/// 2; a single joint is a chunk of one, stepped by itself.
///
/// ```
/// use it2fnn::lane_chunks;
///
/// assert_eq!(lane_chunks(3).collect::<Vec<_>>(), [0..3]);
/// assert_eq!(lane_chunks(7).collect::<Vec<_>>(), [0..4, 4..7]);
/// assert_eq!(lane_chunks(9).collect::<Vec<_>>(), [0..4, 4..7, 7..9]);
/// ```
pub fn lane_chunks(n: usize) -> impl Iterator<Item = Range<usize>> + Clone {
    let count = n.div_ceil(LANES);
    let split = n > LANES && n % LANES == 1;
    (0..count).map(move |c| {
        let start = c * LANES - usize::from(split && c + 1 == count);
        let end = if split && c + 2 == count {
            start + LANES - 1
        } else {
            (start + LANES).min(n)
        };
        start..end
    })
}

/// `N` joints' controllers (three for a Delta robot, Fig. 6; any number
/// from 1) stepped together: [`step`](Self::step) and
/// [`step_feedback`](Self::step_feedback) give, bit for bit, what
/// stepping each joint in turn gives, and on an x86-64 CPU with AVX2 (the
/// `simd` feature, on by default) the joints' learning steps run in
/// lockstep, a chunk of up to [`LANES`] joints at a time ([`lane_chunks`]),
/// a joint a lane of one register, so that their chains of dependent
/// operations overlap (`docs/PERFORMANCE.md`, "Where a run's time goes"):
/// `f64` or `f32`, any MF grid.
///
/// Each joint keeps its own configuration, kind, state and counters; in a
/// chunk where one of them would refuse a step, or is frozen, or its
/// actuator saturated, that chunk's joints are stepped one by one (the
/// other chunks stay in lockstep).
///
/// ```
/// use it2fnn::{Config, Joints, Slit2fnn};
///
/// let one = Slit2fnn::<f64>::new(Config::default())?;
/// let mut joints = Joints::new([one.clone(), one.clone(), one.clone()]);
/// let mut alone = [one.clone(), one.clone(), one];
/// let (e, de) = ([0.01, -0.02, 0.005], [0.0, 0.1, -0.3]);
/// for _ in 0..100 {
///     let together = joints.step(e, de, 1e-3, [false; 3])?;
///     for k in 0..3 {
///         let by_itself = alone[k].step(e[k], de[k], 1e-3)?;
///         assert_eq!(together[k].tau.to_bits(), by_itself.tau.to_bits());
///     }
/// }
/// assert_eq!(joints.params(1).as_ref(), Some(alone[1].params()));
/// # Ok::<(), it2fnn::Error>(())
/// ```
///
/// A 7-joint arm is two chunks, of 4 and 3 joints:
///
/// ```
/// use it2fnn::{Config, Joints, Slit2fnn};
///
/// let one = Slit2fnn::<f64>::new(Config::default())?;
/// let mut arm = Joints::new(core::array::from_fn::<_, 7, _>(|_| one.clone()));
/// let out = arm.step([0.01; 7], [0.0; 7], 1e-3, [false; 7])?;
/// assert!(out.iter().all(|o| o.tau.is_finite()));
/// # Ok::<(), it2fnn::Error>(())
/// ```
#[derive(Clone)]
pub struct Joints<F, const I: usize = 2, const J: usize = 2, const N: usize = 3> {
    /// The joints. While a chunk's `lanes` hold its joints' parameters,
    /// theirs are those of the last step not taken in lockstep.
    joints: [Slit2fnn<F, I, J>; N],
    /// Chunk `c`'s joints' parameters and configurations as lanes, while
    /// they step in lockstep (slot `c` of `lane_chunks(N)`; the slots past
    /// the chunks stay `None`): built at the chunk's first such step,
    /// written back into `joints` (and dropped) when those are handed out
    /// mutably or a step of the chunk is taken joint by joint.
    #[cfg(all(feature = "simd", target_arch = "x86_64"))]
    lanes: [Option<crate::lockstep::LaneState<F, I, J>>; N],
}

impl<F: Real, const I: usize, const J: usize, const N: usize> PartialEq for Joints<F, I, J, N> {
    /// The joints, with what they learned, are equal.
    fn eq(&self, other: &Self) -> bool {
        self.joints() == other.joints()
    }
}

impl<F: Real, const I: usize, const J: usize, const N: usize> core::fmt::Debug
    for Joints<F, I, J, N>
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Joints")
            .field("joints", &self.joints())
            .finish()
    }
}

impl<F: Real, const I: usize, const J: usize, const N: usize> Joints<F, I, J, N> {
    /// The joints `joints`, joint `k` taking the inputs at index `k` (at
    /// least one joint: `N = 0` does not compile).
    pub fn new(joints: [Slit2fnn<F, I, J>; N]) -> Self {
        const { assert!(N >= 1, "Joints needs at least one joint") };
        Self {
            joints,
            #[cfg(all(feature = "simd", target_arch = "x86_64"))]
            lanes: [const { None }; N],
        }
    }

    /// The joint controllers as they are now (copies: while the joints
    /// step in lockstep, what they learned is kept in the lanes).
    pub fn joints(&self) -> [Slit2fnn<F, I, J>; N] {
        #[allow(unused_mut)]
        let mut out = self.joints.clone();
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        for (r, lanes) in lane_chunks(N).zip(&self.lanes) {
            if let Some(lanes) = lanes {
                lanes.write_into(&mut out[r]);
            }
        }
        out
    }

    /// Joint `k`'s learned parameters (`None` for `k ≥ N`).
    pub fn params(&self, k: usize) -> Option<Params<F, I, J>> {
        let j = self.joints.get(k)?;
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        for (r, lanes) in lane_chunks(N).zip(&self.lanes) {
            if let (true, Some(lanes)) = (r.contains(&k), lanes) {
                return Some(lanes.params(k - r.start));
            }
        }
        Some(j.params)
    }

    /// Joint `k`'s guard counters (`None` for `k ≥ N`).
    pub fn stats(&self, k: usize) -> Option<&GuardStats> {
        self.joints.get(k).map(Slit2fnn::stats)
    }

    /// The joint controllers, to freeze, restore, reset or replace one.
    pub fn joints_mut(&mut self) -> &mut [Slit2fnn<F, I, J>; N] {
        for (c, r) in lane_chunks(N).enumerate() {
            self.leave_lanes(c, r);
        }
        &mut self.joints
    }

    /// The joint controllers, taken back.
    pub fn into_joints(mut self) -> [Slit2fnn<F, I, J>; N] {
        self.joints_mut();
        self.joints
    }

    /// What chunk `c`'s lanes learned written back into its joints `r`,
    /// and the lanes dropped (rebuilt at the chunk's next step in
    /// lockstep).
    fn leave_lanes(&mut self, c: usize, r: Range<usize>) {
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        if let Some(lanes) = self.lanes[c].take() {
            lanes.write_into(&mut self.joints[r]);
        }
        #[cfg(not(all(feature = "simd", target_arch = "x86_64")))]
        let _ = (c, r);
    }

    /// [`Slit2fnn::step_with_saturation`] of each joint `k` at `e[k]`
    /// (rad), `de[k]` (rad/s), `saturated[k]`, after `dt` (s), in turn:
    /// on the first joint's error that error, the joints before it
    /// stepped, it and those after it unchanged.
    pub fn step(
        &mut self,
        e: [F; N],
        de: [F; N],
        dt: F,
        saturated: [bool; N],
    ) -> Result<[Output<F>; N], Error> {
        self.step_indexed(e, de, dt, saturated).map_err(|(_, e)| e)
    }

    /// [`step`](Self::step), its error with the index of the joint that
    /// refused.
    pub fn step_indexed(
        &mut self,
        e: [F; N],
        de: [F; N],
        dt: F,
        saturated: [bool; N],
    ) -> Result<[Output<F>; N], (usize, Error)> {
        let tau_pd: [F; N] = core::array::from_fn(|k| {
            let c = &self.joints[k].config;
            c.kp * e[k] + c.kd * de[k]
        });
        let x: [[F; 3]; N] = core::array::from_fn(|k| [e[k], de[k], tau_pd[k]]);
        let dt_ok = check_dt(dt).is_ok();
        let mut out = [Output::default(); N];
        for (c, r) in lane_chunks(N).enumerate() {
            // What `step_with_saturation` checks: e, ė (through τ_PD) and dt.
            let ready = dt_ok && r.clone().all(|k| tau_pd[k].is_finite() && !saturated[k]);
            let mut tau_nn = [F::zero(); LANES];
            if ready && self.lockstep(c, r.clone(), &x, dt, &mut tau_nn) {
                for (k, t) in r.zip(tau_nn) {
                    out[k] = Output {
                        tau: tau_pd[k] - t,
                        tau_pd: tau_pd[k],
                        tau_nn: t,
                    };
                }
                continue;
            }
            self.leave_lanes(c, r.clone());
            for k in r {
                out[k] = self.joints[k]
                    .step_with_saturation(e[k], de[k], dt, saturated[k])
                    .map_err(|err| (k, err))?;
            }
        }
        Ok(out)
    }

    /// [`Slit2fnn::step_feedback`] of each joint `k` at `fb[k]` after `dt`
    /// (s), in turn: each joint's `τ_NN` (N·m), or the first joint's error,
    /// the joints before it stepped, it and those after it unchanged.
    pub fn step_feedback(&mut self, fb: [Feedback<F>; N], dt: F) -> Result<[F; N], Error> {
        self.step_feedback_indexed(fb, dt).map_err(|(_, e)| e)
    }

    /// [`step_feedback`](Self::step_feedback), its error with the index of
    /// the joint that refused.
    pub fn step_feedback_indexed(
        &mut self,
        fb: [Feedback<F>; N],
        dt: F,
    ) -> Result<[F; N], (usize, Error)> {
        let x: [[F; 3]; N] = core::array::from_fn(|k| [fb[k].e, fb[k].de, fb[k].tau_fb]);
        let dt_ok = check_dt(dt).is_ok();
        let mut out = [F::zero(); N];
        for (c, r) in lane_chunks(N).enumerate() {
            let ready = dt_ok
                && r.clone().all(|k| {
                    let f = &fb[k];
                    f.e.is_finite() && f.de.is_finite() && f.tau_fb.is_finite() && !f.saturated
                });
            let mut tau_nn = [F::zero(); LANES];
            if ready && self.lockstep(c, r.clone(), &x, dt, &mut tau_nn) {
                out[r.clone()].copy_from_slice(&tau_nn[..r.len()]);
                continue;
            }
            self.leave_lanes(c, r.clone());
            for k in r {
                out[k] = self.joints[k]
                    .step_feedback(fb[k], dt)
                    .map_err(|err| (k, err))?;
            }
        }
        Ok(out)
    }

    /// Chunk `c`'s (joints `r`) learning step at `x[r]` (`[e, ė, τ_fb]`
    /// each, checked) in lockstep, each joint's `τ_NN` written into
    /// `tau_nn[..r.len()]`; or `false`, nothing touched, where it does not
    /// run: a joint frozen, no AVX2, a chunk of one joint, or a step a
    /// joint would refuse.
    #[inline]
    fn lockstep(
        &mut self,
        c: usize,
        r: Range<usize>,
        x: &[[F; 3]; N],
        dt: F,
        tau_nn: &mut [F; LANES],
    ) -> bool {
        if self.joints[r.clone()].iter().any(|j| j.frozen) {
            return false;
        }
        #[cfg(all(feature = "simd", target_arch = "x86_64"))]
        {
            crate::lockstep::try_step(
                &mut self.joints[r.clone()],
                &mut self.lanes[c],
                &x[r],
                dt,
                tau_nn,
            )
        }
        #[cfg(not(all(feature = "simd", target_arch = "x86_64")))]
        {
            let _ = (c, r, x, dt, tau_nn);
            false
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::Joints;
    use crate::controller::{Feedback, Slit2fnn};
    use crate::kind::Kind;
    use crate::learning::GuardStats;
    use crate::real::Real;
    use crate::test_cases::{Rng, big, bits, config, every_guard_acted, params, wide};

    /// A controller of a random configuration, kind and network.
    fn joint<F: Real, const I: usize, const J: usize>(r: &mut Rng) -> Slit2fnn<F, I, J> {
        loop {
            let cfg = config::<F>(r);
            let kind = if r.one_in(5) {
                Kind::Type1
            } else {
                Kind::Type2
            };
            let mut c = if kind == Kind::Type1 {
                Slit2fnn::<F, I, J>::new_type1(cfg).unwrap()
            } else {
                Slit2fnn::<F, I, J>::new(cfg).unwrap()
            };
            if c.set_params(params(r, &cfg, kind)).is_ok() {
                return c;
            }
        }
    }

    /// `Joints` against its joints stepped one by one, bit for bit, over
    /// random configurations (each joint its own, or all the same), kinds,
    /// networks and inputs from 1e-6 to overflow, with frozen joints,
    /// saturated actuators and refused inputs now and then; and the
    /// lockstep itself ran, refused, and every guard acted in it.
    // Long on purpose: one property test walking every guard, the lockstep
    // and its refusals in turn.
    fn joints_are_their_joints<F: Real, const I: usize, const J: usize, const N: usize>(
        cases: u32,
    ) {
        // Where the lockstep runs: chunks of 2 to 4 joints on a CPU with
        // AVX2, with the `simd` feature (without it the joints step in turn).
        let avx2 = cfg!(feature = "simd") && std::is_x86_feature_detected!("avx2");
        let lanes = avx2 && N >= 2;
        let chunks = super::lane_chunks(N).filter(|r| r.len() > 1).count() as u32;
        let l = F::lit;
        let mut r = Rng(7 + 100 * N as u64 + 10 * I as u64 + J as u64);
        let (mut locked, mut declined, mut steps) = (0u32, 0u32, 0u32);
        let mut total = GuardStats::default();
        for _ in 0..cases {
            let first = joint::<F, I, J>(&mut r);
            let same = r.one_in(3);
            let js: [Slit2fnn<F, I, J>; N] =
                core::array::from_fn(|_| if same { first.clone() } else { joint(&mut r) });
            let mut together = Joints::new(js.clone());
            let mut alone = js;
            for _ in 0..20 {
                let scale = |r: &mut Rng, k: usize| {
                    let c = alone[k].config();
                    [wide(c.c0_e), wide(c.c0_de)][usize::from(r.one_in(2))]
                };
                let x = |r: &mut Rng, k: usize| {
                    let s = scale(r, k);
                    l(if r.one_in(100) {
                        r.signed(big::<F>() * 1e-10, big::<F>() * 1e-8)
                    } else {
                        r.signed(1e-6 * s, 10.0 * s)
                    })
                };
                let e: [F; N] = core::array::from_fn(|k| x(&mut r, k));
                let de: [F; N] = core::array::from_fn(|k| x(&mut r, k));
                let tau_fb: [F; N] = core::array::from_fn(|_| {
                    l(if r.one_in(100) {
                        r.signed(big::<F>() * 0.95, big::<F>() * 0.999)
                    } else {
                        r.signed(1e-6, 1e3)
                    })
                });
                let sat: [bool; N] = core::array::from_fn(|_| r.one_in(60));
                let mut dt = l(if r.one_in(4) { 1.0 } else { r.log(1e-4, 1.0) });
                if r.one_in(100) {
                    dt = [l(0.0), l(1.5), F::nan()][(r.u() * 3.0) as usize % 3];
                }
                let mut e_in = e;
                if r.one_in(100) {
                    e_in[(r.u() * N as f64) as usize % N] = F::infinity();
                }
                if r.one_in(100) {
                    let k = (r.u() * N as f64) as usize % N;
                    alone[k].freeze();
                    together.joints_mut()[k].freeze();
                } else if r.one_in(20) {
                    for c in &mut alone {
                        c.unfreeze();
                    }
                    for c in together.joints_mut() {
                        c.unfreeze();
                    }
                }
                // Whether the lockstep takes each chunk's step: on a copy.
                let fb = r.one_in(2);
                if avx2 {
                    let mut probe = together.clone();
                    let x = core::array::from_fn(|k| {
                        let c = &probe.joints[k].config;
                        let t = if fb {
                            tau_fb[k]
                        } else {
                            c.kp * e_in[k] + c.kd * de[k]
                        };
                        [e_in[k], de[k], t]
                    });
                    for (c, rk) in super::lane_chunks(N).enumerate() {
                        let ok = x[rk.clone()].iter().flatten().all(|v| v.is_finite())
                            && !sat[rk.clone()].iter().any(|&s| s)
                            && dt > F::zero()
                            && dt <= F::one();
                        if ok && rk.len() > 1 {
                            let mut t = [F::zero(); super::LANES];
                            if probe.lockstep(c, rk, &x, dt, &mut t) {
                                locked += 1;
                            } else {
                                declined += 1;
                            }
                        }
                    }
                }
                let (a, b): (Result<Vec<F>, String>, Result<Vec<F>, String>) = if fb {
                    let f: [Feedback<F>; N] = core::array::from_fn(|k| Feedback {
                        e: e_in[k],
                        de: de[k],
                        tau_fb: tau_fb[k],
                        saturated: sat[k],
                    });
                    let a = together.step_feedback(f, dt).map(|t| t.to_vec());
                    let b = (0..N)
                        .map(|k| alone[k].step_feedback(f[k], dt))
                        .collect::<Result<Vec<_>, _>>();
                    (
                        a.map_err(|e| format!("{e:?}")),
                        b.map_err(|e| format!("{e:?}")),
                    )
                } else {
                    let a = together
                        .step(e_in, de, dt, sat)
                        .map(|o| o.iter().flat_map(|o| [o.tau, o.tau_pd, o.tau_nn]).collect());
                    let b = (0..N)
                        .map(|k| alone[k].step_with_saturation(e_in[k], de[k], dt, sat[k]))
                        .collect::<Result<Vec<_>, _>>()
                        .map(|o| o.iter().flat_map(|o| [o.tau, o.tau_pd, o.tau_nn]).collect());
                    (
                        a.map_err(|e| format!("{e:?}")),
                        b.map_err(|e| format!("{e:?}")),
                    )
                };
                let same = match (&a, &b) {
                    (Ok(x), Ok(y)) => x
                        .iter()
                        .map(|v| wide(*v).to_bits())
                        .eq(y.iter().map(|v| wide(*v).to_bits())),
                    (Err(x), Err(y)) => x == y,
                    _ => false,
                };
                let at = format!(
                    "fb {fb}, e {e_in:?}, de {de:?}, tau_fb {tau_fb:?}, sat {sat:?}, dt {dt:?}"
                );
                assert!(same, "{a:?} vs {b:?} at {at}");
                for k in 0..N {
                    let (x, y) = (together.joints()[k].snapshot(), alone[k].snapshot());
                    assert_eq!(bits(&x), bits(&y), "joint {k} at {at}");
                    assert_eq!(
                        x.prev_de.map(wide),
                        y.prev_de.map(wide),
                        "joint {k} at {at}"
                    );
                    assert_eq!(x.frozen, y.frozen);
                    assert_eq!(together.params(k).as_ref(), Some(alone[k].params()));
                    assert_eq!(together.stats(k), Some(alone[k].stats()));
                }
                assert_eq!(together.params(N), None);
                steps += 1;
            }
            assert_eq!(together.clone().into_joints(), alone);
            assert_eq!(together, Joints::new(alone.clone()));
            for c in &alone {
                total += *c.stats();
            }
        }
        eprintln!("{steps} steps, lockstep {locked}, declined {declined}: {total:?}");
        assert!(steps >= cases * 20);
        if lanes {
            assert!(
                locked > steps * chunks / 4,
                "the lockstep took {locked} of {steps} steps of {chunks} chunks"
            );
            assert!(declined > 0, "the lockstep never declined a step");
            every_guard_acted(&total);
        } else {
            assert_eq!(locked, 0);
            eprintln!("{N} joints, no AVX2 or no `std`: the lockstep does not run");
        }
    }

    #[test]
    fn three_f64_2x2_joints_step_as_each_joint_alone() {
        joints_are_their_joints::<f64, 2, 2, 3>(1500);
    }

    #[test]
    fn three_f32_2x2_joints_step_as_each_joint_alone() {
        joints_are_their_joints::<f32, 2, 2, 3>(1500);
    }

    /// Other joint counts and grids, the spare lanes included (2 joints)
    /// and none (4).
    #[test]
    fn other_joints_and_grids_step_as_each_joint_alone() {
        joints_are_their_joints::<f64, 2, 2, 2>(500);
        joints_are_their_joints::<f64, 3, 3, 4>(500);
        joints_are_their_joints::<f32, 3, 2, 3>(500);
        joints_are_their_joints::<f64, 4, 4, 3>(300);
    }

    /// Joint counts past one chunk (5: chunks of 3 and 2; 7: 4 and 3;
    /// 8: 4 and 4; 9: 4, 3 and 2) and a single joint (scalar only).
    #[test]
    fn any_joint_count_steps_as_each_joint_alone() {
        joints_are_their_joints::<f64, 2, 2, 1>(200);
        joints_are_their_joints::<f64, 2, 2, 5>(300);
        joints_are_their_joints::<f64, 2, 2, 7>(300);
        joints_are_their_joints::<f32, 2, 2, 7>(200);
        joints_are_their_joints::<f64, 2, 2, 8>(200);
        joints_are_their_joints::<f64, 3, 2, 9>(150);
    }

    /// The chunks cover `0..n` in order, without a gap or overlap, each of
    /// 1 to `LANES` joints, and only a single joint is a chunk of one.
    #[test]
    fn lane_chunks_cover_every_joint_once() {
        for n in 0..=40 {
            let chunks: Vec<_> = super::lane_chunks(n).collect();
            let mut next = 0;
            for r in &chunks {
                assert_eq!(r.start, next, "n = {n}: {chunks:?}");
                assert!((1..=super::LANES).contains(&r.len()), "n = {n}: {chunks:?}");
                assert!(r.len() > 1 || n == 1, "n = {n}: {chunks:?}");
                next = r.end;
            }
            assert_eq!(next, n, "n = {n}: {chunks:?}");
            assert!(chunks.len() <= n.max(1), "n = {n}: more chunks than slots");
        }
    }
}
