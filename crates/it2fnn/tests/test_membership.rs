//! Layer 2 against the paper's piecewise Eqs. (10)–(17).
mod common;

use common::paper_mu;
use it2fnn::TrapezoidIt2;
use it2fnn::membership::{fuzzify, mf_sign};
use proptest::prelude::*;

fn crate_mu(k: usize, x: f64, m: &TrapezoidIt2<f64>) -> (f64, f64) {
    let s = mf_sign::<f64>(k);
    (m.lower(s, x), m.upper(s, x))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-15
}

#[test]
fn signs_follow_the_paper_arrangement() {
    // k = 1, 3, 5 (indices 0, 2, 4) decrease; k = 2, 4 increase.
    assert_eq!(
        [0, 1, 2, 3, 4].map(mf_sign::<f64>),
        [-1.0, 1.0, -1.0, 1.0, -1.0]
    );
}

#[test]
fn every_breakpoint_and_segment_matches_eqs_10_to_17() {
    let m = TrapezoidIt2 {
        c_lower: 0.05,
        c_upper: 0.06,
        alpha_lower: 0.01,
        alpha_upper: 0.012,
    };
    let (c, a, cu, au) = (m.c_lower, m.alpha_lower, m.c_upper, m.alpha_upper);
    // The breakpoints of the four piecewise definitions, and points inside
    // and beyond every segment.
    let breaks = [
        -c - a,
        c - a,
        -c + a,
        c + a,
        -cu + au,
        cu + au,
        -cu - au,
        cu - au,
    ];
    let mut xs: Vec<f64> = breaks.to_vec();
    let mut sorted = breaks.to_vec();
    sorted.sort_by(f64::total_cmp);
    for w in sorted.windows(2) {
        xs.push(0.5 * (w[0] + w[1]));
    }
    xs.extend([sorted[0] - 1.0, sorted[7] + 1.0, 0.0]);
    for k in 0..4 {
        for &x in &xs {
            let (l, u) = crate_mu(k, x, &m);
            let (pl, pu) = paper_mu(k, x, &m);
            assert!(close(l, pl), "lower k={} x={x}: {l} vs {pl}", k + 1);
            assert!(close(u, pu), "upper k={} x={x}: {u} vs {pu}", k + 1);
        }
    }
    // Explicit values at the lower odd MF's breakpoints (Eq. 10): 1 at
    // −c − α, 0 at c − α, 1/2 at −α.
    let s = mf_sign::<f64>(0);
    assert!(close(m.lower(s, -c - a), 1.0));
    assert!(close(m.lower(s, c - a), 0.0));
    assert!(close(m.lower(s, -a), 0.5));
    // And the even upper one (Eq. 13): 0 at −c̄ − ᾱ, 1 at c̄ − ᾱ, 1/2 at −ᾱ.
    let s = mf_sign::<f64>(1);
    assert!(close(m.upper(s, -cu - au), 0.0));
    assert!(close(m.upper(s, cu - au), 1.0));
    assert!(close(m.upper(s, -au), 0.5));
}

/// A random MF satisfying the documented FOU conditions: c > 0,
/// 0 ≤ α ≤ 0.9 c, |c̄ − c| ≤ α + ᾱ.
fn valid_mf() -> impl Strategy<Value = TrapezoidIt2<f64>> {
    (1e-3f64..2.0, 0.0f64..0.9, 0.0f64..0.9, -1.0f64..=1.0).prop_map(|(c, ra, rau, t)| {
        let a = ra * c;
        // c̄ = c + t (α + ᾱ) with ᾱ = rau c̄, solved for c̄ (> 0).
        let cu = (c + t * a) / (1.0 - t * rau);
        TrapezoidIt2 {
            c_lower: c,
            c_upper: cu,
            alpha_lower: a,
            alpha_upper: rau * cu,
        }
    })
}

proptest! {
    #[test]
    fn matches_the_piecewise_equations(m in valid_mf(), k in 0usize..6, x in -5.0f64..5.0) {
        let (l, u) = crate_mu(k, x, &m);
        let (pl, pu) = paper_mu(k, x, &m);
        prop_assert!(close(l, pl) && close(u, pu), "{l} {pl} {u} {pu}");
    }

    #[test]
    fn lower_never_exceeds_upper(m in valid_mf(), k in 0usize..6, x in -5.0f64..5.0) {
        prop_assert!(m.fou_valid());
        let (l, u) = crate_mu(k, x, &m);
        prop_assert!((0.0..=1.0).contains(&l) && (0.0..=1.0).contains(&u));
        prop_assert!(l <= u + 1e-15, "lower {l} > upper {u}");
    }

    #[test]
    fn fuzzify_gives_every_mf(m in valid_mf(), x in -1.0f64..1.0) {
        let mfs = [m; 3];
        let (lo, up) = fuzzify(&mfs, x);
        for k in 0..3 {
            prop_assert_eq!((lo[k], up[k]), crate_mu(k, x, &m));
        }
    }
}

#[test]
fn the_fou_condition_is_needed_when_base_points_differ() {
    // c > 0 and 0 ≤ α < c alone (docs/MODEL.md §2) do not keep lower ≤ upper
    // once c and c̄ differ: here |c̄ − c| = 0.9 > α + ᾱ = 0.
    let m = TrapezoidIt2 {
        c_lower: 1.0,
        c_upper: 0.1,
        alpha_lower: 0.0,
        alpha_upper: 0.0,
    };
    assert!(!m.fou_valid());
    let s = mf_sign::<f64>(0);
    assert!(m.lower(s, 0.1) > m.upper(s, 0.1));
}
