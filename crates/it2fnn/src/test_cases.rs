//! Random configurations, networks and their bits, for the tests that
//! compare a packed step with the scalar one (`lanes`, `lockstep`).

use crate::config::{Config, Guards};
use crate::controller::Snapshot;
use crate::kind::Kind;
use crate::learning::GuardStats;
use crate::membership::TrapezoidIt2;
use crate::network::Params;
use crate::real::Real;

/// splitmix64: a small, fixed sequence of random numbers.
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    pub(crate) fn u(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.u()
    }
    /// Log-uniform in `[lo, hi]`, `lo > 0`.
    pub(crate) fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.u()).exp()
    }
    pub(crate) fn signed(&mut self, lo: f64, hi: f64) -> f64 {
        let v = self.log(lo, hi);
        if self.u() < 0.5 { -v } else { v }
    }
    pub(crate) fn one_in(&mut self, n: u32) -> bool {
        self.u() * f64::from(n) < 1.0
    }
}

/// `x` as an `f64`.
pub(crate) fn wide<F: Real>(x: F) -> f64 {
    Real::to_f64(x)
}

/// The largest finite value of `F`.
pub(crate) fn big<F: Real>() -> f64 {
    wide(F::max_value())
}

pub(crate) fn config<F: Real>(r: &mut Rng) -> Config<F> {
    let l = F::lit;
    // Now and then a rate so large that an update overflows.
    let beta = if r.one_in(10) {
        r.log(big::<F>() * 1e-2, big::<F>() * 0.99)
    } else {
        r.log(1e-3, 1e3)
    };
    let (delta, c0_e, c0_de) = (r.log(1e-3, 10.0), r.log(1e-3, 1.0), r.log(1e-2, 10.0));
    let (f0, q0) = (r.range(-10.0, 10.0), r.u());
    let guards = Guards {
        q_epsilon: l(r.log(1e-3, 1.0)),
        alpha_max_ratio: l(r.range(0.05, 0.99)),
        c_min_ratio: l(r.range(0.3, 1.0)),
        c_max_ratio: l(r.range(1.0, 3.0)),
        breakpoint_tol: l(if r.one_in(3) { 0.0 } else { r.range(0.0, 0.5) }),
        // Now and then consequents so large that τ overflows.
        f_max: l(if r.one_in(10) {
            big::<F>() * 0.99
        } else {
            r.log(1e-2, 100.0)
        }),
    };
    Config {
        beta: l(beta),
        delta: l(delta),
        c0_e: l(c0_e),
        c0_de: l(c0_de),
        f0: l(f0),
        q0: l(q0),
        alpha0_ratio: l(r.range(0.0, wide(guards.alpha_max_ratio))),
        guards,
        ..Config::default()
    }
}

/// A network of `cfg` away from its initial one (valid but for
/// rounding, which `set_params` finds).
pub(crate) fn params<F: Real, const I: usize, const J: usize>(
    r: &mut Rng,
    cfg: &Config<F>,
    kind: Kind,
) -> Params<F, I, J> {
    let rho = wide(cfg.guards.alpha_max_ratio);
    let l = F::lit;
    let mf = |r: &mut Rng, input: u8, k: usize| loop {
        let [lo, hi] = cfg.c_bounds(input, k).map(wide);
        let c_lower = r.range(lo, hi);
        let c_upper = if kind == Kind::Type1 || r.one_in(3) {
            c_lower
        } else {
            r.range(lo, hi)
        };
        let m = if kind == Kind::Type1 {
            TrapezoidIt2::symmetric(l(c_lower), F::zero())
        } else {
            TrapezoidIt2 {
                c_lower: l(c_lower),
                c_upper: l(c_upper),
                alpha_lower: l(r.range(0.0, rho * c_lower)),
                alpha_upper: l(r.range(0.0, rho * c_upper)),
            }
        };
        if m.fou_valid() {
            break m;
        }
    };
    let f_top = wide(cfg.guards.f_max).min(big::<F>() * 0.6);
    Params {
        mf_e: core::array::from_fn(|k| mf(r, 1, k)),
        mf_de: core::array::from_fn(|k| mf(r, 2, k)),
        f: core::array::from_fn(|_| core::array::from_fn(|_| l(r.range(-1.5, 1.5) * f_top))),
        q: l(if r.one_in(4) {
            f64::from(u8::from(r.one_in(2)))
        } else {
            r.u()
        }),
    }
}

/// Every learned value's bits, and the counters.
pub(crate) fn bits<F: Real, const I: usize, const J: usize>(
    s: &Snapshot<F, I, J>,
) -> (Vec<u64>, GuardStats) {
    let p = &s.params;
    let b = |x: F| wide(x).to_bits();
    let mut v: Vec<u64> = p
        .mf_e
        .iter()
        .chain(&p.mf_de)
        .flat_map(|m| [m.c_lower, m.c_upper, m.alpha_lower, m.alpha_upper].map(b))
        .collect();
    v.extend(p.f.iter().flatten().map(|&f| b(f)));
    v.push(b(p.q));
    (v, s.stats)
}

/// Asserts that each of the guards' counters in `total` (every counter of
/// [`GuardStats`]) counted at least once.
pub(crate) fn every_guard_acted(total: &GuardStats) {
    let GuardStats {
        q_regularized,
        q_clamped,
        alpha_projected,
        c_bounded,
        fou_repaired,
        breakpoint,
        f_bounded,
        saturation_frozen,
    } = *total;
    for (name, n) in [
        ("q_regularized", q_regularized),
        ("q_clamped", q_clamped),
        ("alpha_projected", alpha_projected),
        ("c_bounded", c_bounded),
        ("fou_repaired", fou_repaired),
        ("breakpoint", breakpoint),
        ("f_bounded", f_bounded),
        ("saturation_frozen", saturation_frozen),
    ] {
        assert!(n > 0, "{name} never acted");
    }
}
