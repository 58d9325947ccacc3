//! The learning laws, Eqs. (31)–(40), against the equations written out
//! here, the identities they imply (docs/MODEL.md §5), and the guards (§6).
mod common;

use common::paper_mu;
use it2fnn::{Config, GuardStats, Params, Slit2fnn, TrapezoidIt2};

/// A state where no guard binds: every MF in its ramp at the test inputs,
/// an open FOU, non-zero consequents and q inside (0, 1).
fn open_state() -> Params<f64, 2, 2> {
    Params {
        mf_e: [
            TrapezoidIt2 {
                c_lower: 0.05,
                c_upper: 0.05,
                alpha_lower: 0.010,
                alpha_upper: 0.012,
            },
            TrapezoidIt2 {
                c_lower: 0.05,
                c_upper: 0.05,
                alpha_lower: 0.008,
                alpha_upper: 0.011,
            },
        ],
        mf_de: [
            TrapezoidIt2 {
                c_lower: 0.5,
                c_upper: 0.5,
                alpha_lower: 0.10,
                alpha_upper: 0.12,
            },
            TrapezoidIt2 {
                c_lower: 0.5,
                c_upper: 0.5,
                alpha_lower: 0.09,
                alpha_upper: 0.13,
            },
        ],
        f: [[8.0, -3.0], [17.0, 4.0]],
        q: 0.4,
    }
}

/// A configuration whose `q` regularization is negligible, so that Eq. (40)
/// is the paper's `1/S` to ~1e-16.
fn config() -> Config<f64> {
    let mut c = Config::default();
    c.guards.q_epsilon = 1e-9;
    c
}

/// One forward-Euler step of Eqs. (31)–(40) written from the paper, with
/// sgn replaced by Eq. (61).
fn paper_euler(
    p: &Params<f64, 2, 2>,
    cfg: &Config<f64>,
    x: [f64; 2],
    xdot: [f64; 2],
    dt: f64,
) -> Params<f64, 2, 2> {
    let tau_pd = cfg.kp * x[0] + cfg.kd * x[1];
    let sgn = tau_pd / (tau_pd.abs() + cfg.delta);
    let beta = cfg.beta;
    let mut n = *p;
    // Antecedents, Eqs. (31)–(38), with (−1)^k for k = index + 1.
    let update = |mfs: &mut [TrapezoidIt2<f64>; 2],
                  old: &[TrapezoidIt2<f64>; 2],
                  x: f64,
                  xd: f64| {
        for k in 0..2 {
            let m = old[k];
            let s = if (k + 1) % 2 == 0 { 1.0 } else { -1.0 };
            let (mu_l, mu_u) = paper_mu(k, x, &m);
            let dcl =
                -2.0 * beta * m.c_lower.powi(2) * sgn / (m.c_lower - m.alpha_lower + s * x) * mu_l; // (35)/(37)
            let dcu =
                -2.0 * beta * m.c_upper.powi(2) * sgn / (m.c_upper + m.alpha_upper + s * x) * mu_u; // (36)/(38)
            let dal = dcl + s * xd; // (31)/(33)
            let dau = -dcu - s * xd; // (32)/(34)
            mfs[k].c_lower = m.c_lower + dt * dcl;
            mfs[k].c_upper = m.c_upper + dt * dcu;
            mfs[k].alpha_lower = m.alpha_lower + dt * dal;
            mfs[k].alpha_upper = m.alpha_upper + dt * dau;
        }
    };
    update(&mut n.mf_e, &p.mf_e, x[0], xdot[0]);
    update(&mut n.mf_de, &p.mf_de, x[1], xdot[1]);
    // Normalized firing strengths, Eqs. (19), (20), (26), (27).
    let mut wl = [[0.0; 2]; 2];
    let mut wu = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let (l1, u1) = paper_mu(i, x[0], &p.mf_e[i]);
            let (l2, u2) = paper_mu(j, x[1], &p.mf_de[j]);
            wl[i][j] = l1 * l2;
            wu[i][j] = u1 * u2;
        }
    }
    let (sl, su): (f64, f64) = (wl.iter().flatten().sum(), wu.iter().flatten().sum());
    let mut df = 0.0;
    let mut s_big = 0.0;
    for i in 0..2 {
        for j in 0..2 {
            wl[i][j] /= sl;
            wu[i][j] /= su;
            df += (p.q * wl[i][j] + (1.0 - p.q) * wu[i][j]).powi(2);
            s_big += p.f[i][j] * (wl[i][j] - wu[i][j]);
        }
    }
    for i in 0..2 {
        for j in 0..2 {
            n.f[i][j] =
                p.f[i][j] - dt * beta * sgn * (p.q * wl[i][j] + (1.0 - p.q) * wu[i][j]) / df; // (39)
        }
    }
    n.q = p.q - dt * beta * sgn / s_big; // (40)
    n
}

fn assert_params_close(a: &Params<f64, 2, 2>, b: &Params<f64, 2, 2>, tol: f64) {
    let flat = |p: &Params<f64, 2, 2>| {
        let mut v = vec![];
        for m in p.mf_e.iter().chain(&p.mf_de) {
            v.extend([m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper]);
        }
        v.extend(p.f.iter().flatten());
        v.push(p.q);
        v
    };
    for (k, (x, y)) in flat(a).iter().zip(flat(b)).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "parameter {k}: {x} vs {y}"
        );
    }
}

#[test]
fn one_step_is_forward_euler_of_eqs_31_to_40() {
    let cfg = config();
    let p0 = open_state();
    let mut ctl = Slit2fnn::with_params(cfg, p0).unwrap();
    let dt = 1e-3;
    // First step: no ė history, so ẋ2 = 0.
    let (e1, de1) = (0.013, -0.07);
    ctl.step(e1, de1, dt).unwrap();
    let want1 = paper_euler(&p0, &cfg, [e1, de1], [de1, 0.0], dt);
    assert_params_close(ctl.params(), &want1, 1e-12);
    assert_ne!(ctl.params(), &p0, "the step learned something");
    // Second step: ẋ2 = (ė₂ − ė₁)/dt.
    let p1 = *ctl.params();
    let (e2, de2) = (0.0125, -0.05);
    ctl.step(e2, de2, dt).unwrap();
    let want2 = paper_euler(&p1, &cfg, [e2, de2], [de2, (de2 - de1) / dt], dt);
    assert_params_close(ctl.params(), &want2, 1e-12);
    assert_eq!(ctl.stats(), &GuardStats::default(), "no guard acted");
}

/// Runs a smooth input `e = A sin(ωt)`, `ė = Aω cos(ωt)` and returns the
/// largest per-step change of the normalized strengths and of
/// `τ_NN − (−2β sgn(τ_PD) dt)` (the error of Eq. 60), relative to dt.
fn identities(dt: f64, frozen: bool) -> (f64, f64) {
    let cfg = {
        let mut c = config();
        c.guards.q_epsilon = 1e-9;
        c
    };
    let mut ctl = Slit2fnn::with_params(cfg, open_state()).unwrap();
    if frozen {
        ctl.freeze();
    }
    let (a, w) = (0.01, 2.0 * std::f64::consts::PI);
    let input = |t: f64| (a * (w * t).sin() + 0.002, a * w * (w * t).cos());
    let (mut dw_max, mut dtau_err) = (0.0f64, 0.0f64);
    let steps = (0.01 / dt).round() as usize;
    let (e, de) = input(0.0);
    ctl.step(e, de, dt).unwrap();
    for n in 1..steps {
        let (e, de) = input(n as f64 * dt);
        let before = ctl.forward(e, de).unwrap();
        let tau_pd = cfg.kp * e + cfg.kd * de;
        let sgn = tau_pd / (tau_pd.abs() + cfg.delta);
        ctl.step(e, de, dt).unwrap();
        let (e2, de2) = input((n + 1) as f64 * dt);
        let after = ctl.forward(e2, de2).unwrap();
        for i in 0..2 {
            for j in 0..2 {
                dw_max = dw_max.max((after.w_lower_norm[i][j] - before.w_lower_norm[i][j]).abs());
                dw_max = dw_max.max((after.w_upper_norm[i][j] - before.w_upper_norm[i][j]).abs());
            }
        }
        // τ_NN(n+1) − τ_NN(n) against −2β sgn(τ_PD) dt (Eq. 60).
        let dtau = after.tau_nn - before.tau_nn;
        dtau_err = dtau_err.max((dtau + 2.0 * cfg.beta * sgn * dt).abs());
    }
    assert_eq!(ctl.stats().total(), 0, "no guard acted: {:?}", ctl.stats());
    (dw_max / dt, dtau_err / dt)
}

#[test]
fn normalized_strengths_stay_constant_and_tau_nn_moves_at_2_beta() {
    // Measured: dw1 ≈ 1.7e-4 /s against 0.46 /s frozen, dτ_NN/dt off by
    // 2.9e-3 of 4 N·m/s; both halve with dt.
    // Learning: the per-step changes are O(dt²), so divided by dt they
    // shrink in proportion to dt.
    let (dw1, dtau1) = identities(1e-4, false);
    let (dw2, dtau2) = identities(0.5e-4, false);
    // Frozen network: the input moves the strengths at O(dt) per step.
    let (dw_frozen, _) = identities(1e-4, true);
    assert!(
        dw_frozen > 0.1,
        "the input does move the frozen strengths: {dw_frozen}"
    );
    assert!(
        dw1 < 1e-3 * dw_frozen,
        "learning keeps them constant: {dw1} vs {dw_frozen}"
    );
    assert!(dw2 < 0.6 * dw1, "the residual is O(dt): {dw2} vs {dw1}");
    // dτ_NN/dt = −2β sgn(τ_PD) (= −4 sgn): the residual is small and O(dt).
    assert!(dtau1 < 0.01 * 2.0 * 2.0, "dτ_NN/dt off by {dtau1}");
    assert!(
        dtau2 < 0.6 * dtau1,
        "the residual is O(dt): {dtau2} vs {dtau1}"
    );
}
