//! The guards of docs/MODEL.md §6: each one acts, is counted, and leaves a
//! valid state.
use it2fnn::{Config, Error, Params, Slit2fnn};

fn valid<const I: usize, const J: usize>(ctl: &Slit2fnn<f64, I, J>) {
    ctl.params()
        .validate(ctl.config())
        .expect("the guards keep the state valid");
}

#[test]
fn q_law_is_regularized_where_s_vanishes() {
    // At the start all f = 0, so S = 0 and Eq. (40) would divide by zero.
    let cfg = Config::<f64>::default();
    let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
    ctl.step(0.02, 0.1, 1e-3).unwrap();
    assert_eq!(ctl.stats().q_regularized, 1);
    assert_eq!(ctl.params().q, cfg.q0, "S = 0 gives q̇ = 0, not NaN");
    valid(&ctl);
    // With a tiny but non-zero S, the rate is bounded by β / (2ε).
    let mut p = *ctl.params();
    p.f = [[1e-9, 0.0], [0.0, -1e-9]];
    let mut ctl = Slit2fnn::with_params(cfg, p).unwrap();
    let dt = 1e-3;
    ctl.step(0.02, 0.1, dt).unwrap();
    let dq = (ctl.params().q - p.q).abs();
    assert!(
        dq <= dt * cfg.beta / (2.0 * cfg.guards.q_epsilon),
        "Δq = {dq}"
    );
    assert_eq!(ctl.stats().q_regularized, 1);
}

#[test]
fn q_is_clamped_to_the_unit_interval() {
    let mut cfg = Config::<f64>::default();
    cfg.guards.q_epsilon = 1e-6;
    cfg.beta = 50.0;
    let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
    for _ in 0..2000 {
        ctl.step(0.03, 0.0, 1e-3).unwrap();
        valid(&ctl);
    }
    assert!(ctl.stats().q_clamped > 0, "{:?}", ctl.stats());
    let q = ctl.params().q;
    assert!(q == 0.0 || q == 1.0, "q sits at a bound: {q}");
}

#[test]
fn alpha_is_projected_back_into_its_range() {
    // Eqs. (31)–(34) move α with ẋ: a fast-swinging ė (large ë) drives the
    // blurring degrees of the ė MFs out of [0, ρc].
    let mut ctl = Slit2fnn::<f64>::new(Config::default()).unwrap();
    for n in 0..200 {
        let de = if n % 2 == 0 { 0.3 } else { -0.3 };
        ctl.step(0.001, de, 1e-3).unwrap();
        valid(&ctl);
    }
    assert!(ctl.stats().alpha_projected > 0, "{:?}", ctl.stats());
}

/// Runs a constant τ_PD of sign `sign` (only the ė channel drives it) until
/// the base points reach a bound.
fn drive_c(sign: f64) -> Slit2fnn<f64, 2, 2> {
    let cfg = Config::<f64> {
        kp: 0.0,
        kd: 100.0,
        beta: 50.0,
        ..Config::default()
    };
    let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
    for _ in 0..3000 {
        ctl.step(0.0, sign * 1e-4, 1e-3).unwrap();
        valid(&ctl);
    }
    ctl
}

#[test]
fn c_is_bounded_when_it_decays() {
    // ċ = −β c sgn(τ_PD) in the ramp: a persistent positive τ_PD shrinks c.
    let ctl = drive_c(1.0);
    let cfg = ctl.config();
    assert!(ctl.stats().c_bounded > 0, "{:?}", ctl.stats());
    let lo = cfg.guards.c_min_ratio * cfg.c0_e;
    let at_lo = ctl
        .params()
        .mf_e
        .iter()
        .any(|m| m.c_lower == lo || m.c_upper == lo);
    assert!(at_lo, "an e MF sits at c_min: {:?}", ctl.params().mf_e);
}

#[test]
fn c_is_bounded_when_it_grows() {
    let ctl = drive_c(-1.0);
    let cfg = ctl.config();
    assert!(ctl.stats().c_bounded > 0, "{:?}", ctl.stats());
    let hi = cfg.guards.c_max_ratio * cfg.c0_e;
    let at_hi = ctl
        .params()
        .mf_e
        .iter()
        .any(|m| m.c_lower == hi || m.c_upper == hi);
    assert!(at_hi, "an e MF sits at c_max: {:?}", ctl.params().mf_e);
}

#[test]
fn fou_is_repaired_when_lower_and_upper_base_points_learn_apart() {
    // e between −c − α and −c + ᾱ: the lower MF 1 is in its ramp (c shrinks
    // at β c) while the upper one is saturated (c̄ shrinks slower), and
    // their blurring degrees shrink: the gap |c̄ − c| outgrows α + ᾱ.
    let cfg = Config::<f64> {
        kp: 0.0,
        kd: 10.0,
        beta: 20.0,
        ..Config::default()
    };
    let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
    for _ in 0..500 {
        ctl.step(-0.055, 0.01, 1e-3).unwrap();
        valid(&ctl);
    }
    assert!(ctl.stats().fou_repaired > 0, "{:?}", ctl.stats());
    for m in ctl.params().mf_e.iter().chain(&ctl.params().mf_de) {
        assert!(m.fou_valid());
    }
}

#[test]
fn breakpoint_is_counted_at_the_ramp_end() {
    // e = c − α exactly: the lower numerator of MF 1 is 0, where the
    // paper's quotient is 0/0.
    let cfg = Config::<f64>::default();
    let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
    let m = ctl.params().mf_e[0];
    ctl.step(m.c_lower - m.alpha_lower, 0.0, 1e-3).unwrap();
    assert!(ctl.stats().breakpoint >= 1, "{:?}", ctl.stats());
    valid(&ctl);
}

#[test]
fn breakpoints_are_the_numerators_within_the_tolerance_in_every_region() {
    // Every numerator N = c ∓ α + s x of both inputs, on either side of
    // its zero, at and beyond the tolerance, and inputs far on the ramps'
    // tops: one step counts exactly the numerators with |N| ≤ tol c,
    // computed here from the MFs before the step. The second network's
    // base points, blurring degrees and tolerance are powers of two, so
    // that N lands exactly on ±tol c.
    let mut defaults = Config::<f64>::default();
    defaults.guards.breakpoint_tol = 1e-3;
    let mut dyadic = Config::<f64> {
        c0_e: 0.5,
        c0_de: 0.5,
        alpha0_ratio: 0.5,
        ..Config::default()
    };
    dyadic.guards.breakpoint_tol = 1.0 / 1024.0;
    let sign = |k: usize| if k % 2 == 0 { -1.0 } else { 1.0 };
    for cfg in [defaults, dyadic] {
        let tol = cfg.guards.breakpoint_tol;
        let p = *Slit2fnn::<f64>::new(cfg).unwrap().params();
        let expected = |e: f64, de: f64| -> u64 {
            let mut count = 0;
            for (mfs, x) in [(&p.mf_e, e), (&p.mf_de, de)] {
                for (k, m) in mfs.iter().enumerate() {
                    let (nl, nu) = (m.lower_numerator(sign(k), x), m.upper_numerator(sign(k), x));
                    count += u64::from(nl.abs() <= tol * m.c_lower);
                    count += u64::from(nu.abs() <= tol * m.c_upper);
                }
            }
            count
        };
        let xs = |mfs: &[it2fnn::TrapezoidIt2<f64>; 2]| {
            let mut xs = vec![0.0, 1e3, -1e3];
            for (k, m) in mfs.iter().enumerate() {
                for (zero, c) in [
                    (-(m.c_lower - m.alpha_lower) * sign(k), m.c_lower),
                    (-(m.c_upper + m.alpha_upper) * sign(k), m.c_upper),
                ] {
                    for d in [0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5, 3.0, -3.0] {
                        xs.push(zero + d * tol * c);
                    }
                }
            }
            xs
        };
        let (es, des) = (xs(&p.mf_e), xs(&p.mf_de));
        let mut seen = [false; 2];
        for &e in &es {
            for &de in &des {
                let mut ctl = Slit2fnn::<f64>::new(cfg).unwrap();
                ctl.step(e, de, 1e-3).unwrap();
                let want = expected(e, de);
                assert_eq!(ctl.stats().breakpoint, want, "e = {e}, de = {de}");
                seen[usize::from(want > 0)] = true;
            }
        }
        assert_eq!(seen, [true, true], "both counted and uncounted steps");
    }
    // The dyadic network's numerators do land on ±tol c.
    let p = *Slit2fnn::<f64>::new(dyadic).unwrap().params();
    let m = p.mf_e[0];
    let t = dyadic.guards.breakpoint_tol * m.c_lower;
    for d in [1.0, -1.0] {
        let x = -(m.c_lower - m.alpha_lower) * -1.0 + d * t;
        assert_eq!(m.lower_numerator(-1.0, x).abs(), t);
    }
}

/// A small deterministic generator (64-bit LCG), so the stress runs repeat.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn stress<const I: usize, const J: usize>(type1: bool, seed: u64) {
    let mut rng = Lcg(seed);
    let cfg = Config::<f64> {
        beta: 10.0,
        ..Config::default()
    };
    let mut ctl = if type1 {
        Slit2fnn::<f64, I, J>::new_type1(cfg).unwrap()
    } else {
        Slit2fnn::<f64, I, J>::new(cfg).unwrap()
    };
    for n in 0..20_000 {
        // Inputs over five decades, with jumps.
        let scale = 10f64.powi((n / 2000) % 5 - 3);
        let (e, de) = (scale * rng.next(), 10.0 * scale * rng.next());
        let out = ctl.step(e, de, 1e-3).unwrap();
        assert!(out.tau.is_finite() && out.tau_nn.is_finite());
        valid(&ctl);
    }
    if type1 {
        for m in ctl.params().mf_e.iter().chain(&ctl.params().mf_de) {
            assert_eq!((m.alpha_lower, m.alpha_upper), (0.0, 0.0));
            assert_eq!(m.c_lower, m.c_upper);
        }
    }
}

#[test]
fn random_inputs_never_leave_the_valid_region() {
    stress::<2, 2>(false, 1);
    stress::<3, 3>(false, 2);
    stress::<5, 2>(false, 3);
    stress::<2, 2>(true, 4);
    stress::<3, 3>(true, 5);
}

#[test]
fn extreme_inputs_keep_the_state_finite() {
    let mut ctl = Slit2fnn::<f64>::new(Config::default()).unwrap();
    ctl.step(0.01, 0.0, 1e-3).unwrap();
    for &(e, de) in &[
        (1e300, -1e300),
        (-1e300, 1e300),
        (1e-300, 1e300),
        (f64::MAX / 100.0, 0.0),
    ] {
        let before = ctl.clone();
        match ctl.step(e, de, 1e-3) {
            Ok(out) => assert!(out.tau_nn.is_finite()),
            Err(Error::NonFiniteUpdate { .. }) | Err(Error::InvalidInput { .. }) => {
                assert_eq!(ctl, before, "a rejected step changes nothing")
            }
            Err(other) => panic!("unexpected error {other}"),
        }
        valid(&ctl);
    }
    let p: &Params<f64, 2, 2> = ctl.params();
    assert!(p.f.iter().flatten().all(|f| f.is_finite()));
}

#[test]
fn guard_counters_add_and_saturate() {
    let a = it2fnn::GuardStats {
        q_regularized: 2,
        c_bounded: u64::MAX - 1,
        ..Default::default()
    };
    let b = it2fnn::GuardStats {
        q_regularized: 3,
        c_bounded: 5,
        breakpoint: 1,
        ..Default::default()
    };
    let mut s = a;
    s += b;
    assert_eq!(
        (s.q_regularized, s.c_bounded, s.breakpoint),
        (5, u64::MAX, 1)
    );
    assert_eq!(s.total(), u64::MAX, "total saturates too");
}

/// An update that overflows (a learning rate so large that `dt β / D_f`
/// is infinite) is refused with the field it would have broken, and the
/// controller is left as it was: the consequents first, then `q`.
#[test]
fn an_overflowing_update_names_its_field_and_changes_nothing() {
    let cfg = Config::<f64> {
        beta: f64::MAX,
        ..Config::default()
    };
    let mut ctl = Slit2fnn::<f64, 2, 2>::new(cfg).unwrap();
    let before = ctl.clone();
    match ctl.step(0.01, 0.02, 1.0) {
        Err(Error::NonFiniteUpdate { field, value }) => {
            assert_eq!(field, "f");
            assert!(value.is_infinite(), "{value}");
        }
        other => panic!("expected an overflow of f, got {other:?}"),
    }
    assert_eq!(ctl, before);

    // With every consequent's update finite, the q law overflows alone:
    // at dt = 1 s, β = MAX/8 and sgn τ_PD ≈ 1 the consequents move by at
    // most β/D_f ≤ 4β (D_f ≥ 1/4 for 2 × 2 rules), while q moves by
    // β S/(S² + ε²), more than MAX for ε = 10⁻³ and S of a few hundredths
    // (checked below).
    let cfg = Config::<f64> {
        beta: f64::MAX / 8.0,
        guards: it2fnn::Guards {
            q_epsilon: 1e-3,
            ..Config::<f64>::default().guards
        },
        ..Config::default()
    };
    let mut p = Params::<f64, 2, 2>::initial(&cfg);
    p.f = [[0.25, -0.25], [0.5, 0.125]];
    let mut ctl = Slit2fnn::<f64, 2, 2>::with_params(cfg, p).unwrap();
    let (e, de) = (1.0, 0.3);
    let l = ctl.forward(e, de).unwrap();
    let s: f64 = (0..2)
        .flat_map(|i| (0..2).map(move |j| (i, j)))
        .map(|(i, j)| p.f[i][j] * (l.w_lower_norm[i][j] - l.w_upper_norm[i][j]))
        .sum();
    assert!(s.abs() > 0.01 && s.abs() < 0.1, "S = {s}");
    let before = ctl.clone();
    match ctl.step(e, de, 1.0) {
        Err(Error::NonFiniteUpdate { field, .. }) => assert_eq!(field, "q"),
        other => panic!("expected an overflow of q, got {other:?}"),
    }
    assert_eq!(ctl, before);
}
