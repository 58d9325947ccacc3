//! A measurement, not a feature: the learning step of three networks in
//! lockstep, against three `Slit2fnn::step` calls (`docs/PERFORMANCE.md`,
//! "Where a run's time goes").
//!
//! `step_soa` is the step of `Slit2fnn<f64, 2, 2>` written once for four
//! lanes (three joints and a spare), each operation across the lanes at
//! once and every branch a select, so that the three networks' chains of
//! dependent operations are in flight together. It gives the
//! controller's τ to the bit (`check`), but it is not the controller: it
//! has no input checks, no error for an overflow, no guard counters but
//! the breakpoints', no saturation freeze, and `f64` 2×2 only.
//!
//! ```sh
//! cargo run --release -p slit2fnn-tools --bin lockstep_probe -- 0 check        # τ against the controller
//! cargo run --release -p slit2fnn-tools --bin lockstep_probe -- 2000000 calls  # ns a joint step, three calls
//! cargo run --release -p slit2fnn-tools --bin lockstep_probe -- 2000000 soa    # ns a joint step, in lockstep
//! ```
//!
//! `step_soa` takes AVX2 at run time where the CPU has it
//! (`multiversion`), without `-C target-cpu`.
use it2fnn::{Config, Params, Slit2fnn};
use std::hint::black_box;
use std::time::Instant;

/// Lanes: three joints and a spare (four `f64`, one AVX register).
const L: usize = 4;
/// A value and a comparison's result per lane; the functions below are
/// the lane-wise operations (`sp`: the same value in every lane; `se`: a
/// select, what each branch of the controller becomes).
type V = [f64; L];
type M = [bool; L];
#[inline(always)]
fn sp(x: f64) -> V {
    [x; L]
}
#[inline(always)]
fn ad(a: V, b: V) -> V {
    core::array::from_fn(|i| a[i] + b[i])
}
#[inline(always)]
fn sb(a: V, b: V) -> V {
    core::array::from_fn(|i| a[i] - b[i])
}
#[inline(always)]
fn ml(a: V, b: V) -> V {
    core::array::from_fn(|i| a[i] * b[i])
}
#[inline(always)]
fn dv(a: V, b: V) -> V {
    core::array::from_fn(|i| a[i] / b[i])
}
#[inline(always)]
fn ab(a: V) -> V {
    core::array::from_fn(|i| a[i].abs())
}
#[inline(always)]
fn gt(a: V, b: V) -> M {
    core::array::from_fn(|i| a[i] > b[i])
}
#[inline(always)]
fn ge(a: V, b: V) -> M {
    core::array::from_fn(|i| a[i] >= b[i])
}
#[inline(always)]
fn lt(a: V, b: V) -> M {
    core::array::from_fn(|i| a[i] < b[i])
}
#[inline(always)]
fn le(a: V, b: V) -> M {
    core::array::from_fn(|i| a[i] <= b[i])
}
#[inline(always)]
fn and(a: M, b: M) -> M {
    core::array::from_fn(|i| a[i] & b[i])
}
#[inline(always)]
fn se(m: M, a: V, b: V) -> V {
    core::array::from_fn(|i| if m[i] { a[i] } else { b[i] })
}
#[inline(always)]
fn cnt(m: M, c: &mut [u64; L]) {
    for i in 0..L {
        c[i] += u64::from(m[i]);
    }
}

#[derive(Clone, Copy)]
struct Mf {
    cl: V,
    cu: V,
    al: V,
    au: V,
}
#[derive(Clone, Copy)]
struct Soa {
    mf: [[Mf; 2]; 2],
    f: [[V; 2]; 2],
    q: V,
    prev_de: V,
    counts: [u64; L],
}

impl Soa {
    /// Every lane at the initial network of `cfg` (`Params::initial`).
    fn initial(cfg: &Config<f64>) -> Self {
        let p = Params::<f64, 2, 2>::initial(cfg);
        let mf = |m: &it2fnn::TrapezoidIt2<f64>| Mf {
            cl: sp(m.c_lower),
            cu: sp(m.c_upper),
            al: sp(m.alpha_lower),
            au: sp(m.alpha_upper),
        };
        Self {
            mf: [
                [mf(&p.mf_e[0]), mf(&p.mf_e[1])],
                [mf(&p.mf_de[0]), mf(&p.mf_de[1])],
            ],
            f: p.f.map(|row| row.map(sp)),
            q: sp(p.q),
            prev_de: sp(0.0),
            counts: [0; L],
        }
    }
}

/// The three joints' `(e, ė)` as lanes, the spare lane a copy of the third.
fn lanes(x: &[(f64, f64); 3]) -> (V, V) {
    (
        core::array::from_fn(|j| x[j.min(2)].0),
        core::array::from_fn(|j| x[j.min(2)].1),
    )
}

#[inline(always)]
fn ramp_v(n: V, c: V, b: V, tol: f64, count: &mut [u64; L]) -> (V, V) {
    let two_c = ad(c, c);
    let q = dv(n, two_c);
    let on = and(gt(n, sp(0.0)), lt(n, two_c));
    let above = ge(n, two_c);
    let mu = se(on, q, se(above, sp(1.0), sp(0.0)));
    let bb = ad(b, b);
    let rate_above = dv(ml(ml(sb(sp(0.0), bb), c), c), n);
    let rate = se(on, ml(sb(sp(0.0), b), c), se(above, rate_above, sp(0.0)));
    cnt(le(ab(n), ml(sp(tol), c)), count);
    (mu, rate)
}

// AVX2 chosen at run time where the CPU has it: `multiversion` compiles a
// clone with the features and a check that picks it, and its `unsafe` call
// stays inside that crate (this workspace forbids its own).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
// One function on purpose: the measured step, whole, as the controller's
// step is one function.
fn step_soa(s: &mut Soa, cfg: &Config<f64>, bounds: &[[f64; 2]; 4], e: V, de: V, dt: f64) -> V {
    let tau_pd = ad(ml(sp(cfg.kp), e), ml(sp(cfg.kd), de));
    let b = ml(sp(cfg.beta), dv(tau_pd, ad(ab(tau_pd), sp(cfg.delta))));
    let tol = cfg.guards.breakpoint_tol;
    let xs = [e, de];
    let mut mu = [[[sp(0.0); 2]; 2]; 2];
    let mut dc = [[[sp(0.0); 2]; 2]; 2];
    for inp in 0..2 {
        for k in 0..2 {
            let sg = sp(if k == 0 { -1.0 } else { 1.0 });
            let m = s.mf[inp][k];
            let sx = ml(sg, xs[inp]);
            let nl = ad(sb(m.cl, m.al), sx);
            let nu = ad(ad(m.cu, m.au), sx);
            let (a, ra) = ramp_v(nl, m.cl, b, tol, &mut s.counts);
            let (u, ru) = ramp_v(nu, m.cu, b, tol, &mut s.counts);
            mu[inp][k] = [a, u];
            dc[inp][k] = [ra, ru];
        }
    }
    let (mut sl, mut su) = (sp(0.0), sp(0.0));
    let mut w = [[[sp(0.0); 2]; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            w[i][j] = [ml(mu[0][i][0], mu[1][j][0]), ml(mu[0][i][1], mu[1][j][1])];
            sl = ad(sl, w[i][j][0]);
            su = ad(su, w[i][j][1]);
        }
    }
    let (il, iu) = (dv(sp(1.0), sl), dv(sp(1.0), su));
    let q = s.q;
    let oq = sb(sp(1.0), q);
    let (mut yl, mut yr, mut d_f, mut bs) = (sp(0.0), sp(0.0), sp(0.0), sp(0.0));
    let mut wn = [[[sp(0.0); 2]; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let nl = ml(w[i][j][0], il);
            let nu = ml(w[i][j][1], iu);
            wn[i][j] = [nl, nu];
            yl = ad(yl, ml(nl, s.f[i][j]));
            yr = ad(yr, ml(nu, s.f[i][j]));
            let ww = ad(ml(q, nl), ml(oq, nu));
            d_f = ad(d_f, ml(ww, ww));
            bs = ad(bs, ml(s.f[i][j], sb(nl, nu)));
        }
    }
    let tau_nn = ad(ml(q, yl), ml(oq, yr));
    let gain = dv(ml(sp(dt), b), d_f);
    let fmax = sp(cfg.guards.f_max);
    let nfmax = sp(-cfg.guards.f_max);
    for i in 0..2 {
        for j in 0..2 {
            let ww = ad(ml(q, wn[i][j][0]), ml(oq, wn[i][j][1]));
            let v = sb(s.f[i][j], ml(gain, ww));
            s.f[i][j] = se(gt(v, fmax), fmax, se(lt(v, nfmax), nfmax, v));
        }
    }
    let eps = cfg.guards.q_epsilon;
    let qn = sb(q, dv(ml(ml(sp(dt), b), bs), ad(ml(bs, bs), sp(eps * eps))));
    s.q = se(gt(qn, sp(1.0)), sp(1.0), se(ge(qn, sp(0.0)), qn, sp(0.0)));
    let dde = dv(sb(de, s.prev_de), sp(dt));
    let xd = [de, dde];
    let rho = sp(cfg.guards.alpha_max_ratio);
    for inp in 0..2 {
        for k in 0..2 {
            let sg = sp(if k == 0 { -1.0 } else { 1.0 });
            let m = &mut s.mf[inp][k];
            let [lo, hi] = bounds[inp * 2 + k];
            let (lo, hi) = (sp(lo), sp(hi));
            let [dl, du] = dc[inp][k];
            let sxd = ml(sg, xd[inp]);
            let al = ad(m.al, ml(sp(dt), ad(dl, sxd)));
            let au = ad(m.au, ml(sp(dt), sb(sb(sp(0.0), du), sxd)));
            let cl = ad(m.cl, ml(sp(dt), dl));
            let cu = ad(m.cu, ml(sp(dt), du));
            let cl = se(lt(cl, lo), lo, se(gt(cl, hi), hi, cl));
            let cu = se(lt(cu, lo), lo, se(gt(cu, hi), hi, cu));
            let pa = |a: V, c: V| {
                let top = ml(rho, c);
                se(lt(a, sp(0.0)), sp(0.0), se(gt(a, top), top, a))
            };
            let (al, au) = (pa(al, cl), pa(au, cu));
            let ok = le(ab(sb(cu, cl)), ad(al, au));
            let mean = dv(ad(cl, cu), sp(2.0));
            m.cl = se(ok, cl, mean);
            m.cu = se(ok, cu, mean);
            m.al = se(ok, al, pa(al, mean));
            m.au = se(ok, au, pa(au, mean));
        }
    }
    s.prev_de = de;
    sb(tau_pd, tau_nn)
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3_000_000);
    let which = std::env::args().nth(2).unwrap_or_default();
    let cfg = Config::<f64>::default();
    let bounds: [[f64; 2]; 4] = [
        cfg.c_bounds(1, 0),
        cfg.c_bounds(1, 1),
        cfg.c_bounds(2, 0),
        cfg.c_bounds(2, 1),
    ];
    let inputs: Vec<[(f64, f64); 3]> = (0..10_000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            core::array::from_fn(|j| {
                let ph = j as f64;
                (0.02 * (3.0 * t + ph).sin(), 0.06 * (3.0 * t + ph).cos())
            })
        })
        .collect();
    if which == "check" {
        // The prototype against the controller, lane by lane, from the
        // same start: the largest difference of τ over 10,000 steps.
        let mut st = Soa::initial(&cfg);
        // The controller's first step takes ë = 0.
        st.prev_de = lanes(&inputs[0]).1;
        let mut ctls: [Slit2fnn<f64>; 3] = core::array::from_fn(|_| Slit2fnn::new(cfg).unwrap());
        let (mut worst, mut bits) = (0.0f64, 0usize);
        for x in &inputs {
            let (e, de) = lanes(x);
            let tau = step_soa(&mut st, &cfg, &bounds, e, de, 1e-3);
            for j in 0..3 {
                let t = ctls[j].step(x[j].0, x[j].1, 1e-3).unwrap().tau;
                worst = worst.max((t - tau[j]).abs());
                bits += usize::from(t.to_bits() != tau[j].to_bits());
            }
        }
        println!(
            "largest |tau difference| {worst:e} N m; steps not bit-identical: {bits} of {}",
            3 * inputs.len()
        );
        return;
    }
    let t0 = Instant::now();
    if which == "soa" {
        let mut st = Soa::initial(&cfg);
        for k in 0..n {
            let x = &inputs[k % inputs.len()];
            let (e, de) = lanes(x);
            black_box(step_soa(
                &mut st,
                &cfg,
                &bounds,
                black_box(e),
                black_box(de),
                1e-3,
            ));
        }
        black_box(&st.counts);
    } else {
        let mut ctls: [Slit2fnn<f64>; 3] = core::array::from_fn(|_| Slit2fnn::new(cfg).unwrap());
        for k in 0..n {
            let x = &inputs[k % inputs.len()];
            for j in 0..3 {
                let (e, de) = x[j];
                black_box(
                    ctls[j]
                        .step(black_box(e), black_box(de), 1e-3)
                        .map(|o| o.tau)
                        .ok(),
                );
            }
        }
    }
    let s = t0.elapsed().as_secs_f64();
    println!("{:.3} ns/joint step", s * 1e9 / (3 * n) as f64);
}
