//! Layers 3–7: firing, normalization and the type reduction of Eq. (28).
mod common;

use common::paper_mu;
use it2fnn::{Config, Params, TrapezoidIt2};
use proptest::prelude::*;

fn mf(c: f64, ra: f64) -> TrapezoidIt2<f64> {
    TrapezoidIt2::symmetric(c, ra * c)
}

fn params<const I: usize, const J: usize>(
    ce: f64,
    cde: f64,
    ra: f64,
    fs: &[f64],
    q: f64,
) -> Params<f64, I, J> {
    let mut p = Params::<f64, I, J>::initial(&Config::default());
    for (k, m) in p.mf_e.iter_mut().enumerate() {
        *m = mf(ce * (1.0 + (k / 2) as f64), ra);
    }
    for (k, m) in p.mf_de.iter_mut().enumerate() {
        *m = mf(cde * (1.0 + (k / 2) as f64), ra);
    }
    for (k, f) in p.f.iter_mut().flatten().enumerate() {
        *f = fs[k % fs.len()];
    }
    p.q = q;
    p
}

/// Eq. (28) in its first form, from the paper's piecewise MFs:
/// q Σ W f / Σ W + (1 − q) Σ W̄ f / Σ W̄.
fn eq28<const I: usize, const J: usize>(p: &Params<f64, I, J>, e: f64, de: f64) -> f64 {
    let (mut nl, mut dl, mut nu, mut du) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..I {
        for j in 0..J {
            let (l1, u1) = paper_mu(i, e, &p.mf_e[i]);
            let (l2, u2) = paper_mu(j, de, &p.mf_de[j]);
            nl += l1 * l2 * p.f[i][j];
            dl += l1 * l2;
            nu += u1 * u2 * p.f[i][j];
            du += u1 * u2;
        }
    }
    p.q * nl / dl + (1.0 - p.q) * nu / du
}

fn check<const I: usize, const J: usize>(
    p: &Params<f64, I, J>,
    e: f64,
    de: f64,
) -> Result<(), TestCaseError> {
    let l = p.forward(e, de);
    let sl: f64 = l.w_lower_norm.iter().flatten().sum();
    let su: f64 = l.w_upper_norm.iter().flatten().sum();
    prop_assert!(
        (sl - 1.0).abs() < 1e-12 && (su - 1.0).abs() < 1e-12,
        "sums {sl} {su}"
    );
    for i in 0..I {
        for j in 0..J {
            // Eqs. (19), (20), (22), (23).
            prop_assert_eq!(l.w_lower[i][j], l.mu_e_lower[i] * l.mu_de_lower[j]);
            prop_assert_eq!(l.w_upper[i][j], l.mu_e_upper[i] * l.mu_de_upper[j]);
            prop_assert_eq!(l.y_lower[i][j], p.f[i][j] * l.w_lower[i][j]);
            prop_assert_eq!(l.y_upper[i][j], p.f[i][j] * l.w_upper[i][j]);
            prop_assert!(l.w_lower[i][j] <= l.w_upper[i][j] + 1e-15);
        }
    }
    let want = eq28(p, e, de);
    prop_assert!(
        (l.tau_nn - want).abs() <= 1e-12 * (1.0 + want.abs()),
        "{} vs {want}",
        l.tau_nn
    );
    prop_assert!((l.tau_nn - (p.q * l.y_l + (1.0 - p.q) * l.y_r)).abs() < 1e-15);
    Ok(())
}

proptest! {
    #[test]
    fn normalized_strengths_sum_to_one_and_eq28_holds_2x2(
        ce in 1e-3f64..1.0, cde in 1e-2f64..5.0, ra in 0.0f64..0.9,
        fs in proptest::collection::vec(-10.0f64..10.0, 4),
        q in 0.0f64..=1.0, e in -2.0f64..2.0, de in -20.0f64..20.0,
    ) {
        check(&params::<2, 2>(ce, cde, ra, &fs, q), e, de)?;
    }

    #[test]
    fn normalized_strengths_sum_to_one_and_eq28_holds_3x3(
        ce in 1e-3f64..1.0, cde in 1e-2f64..5.0, ra in 0.0f64..0.9,
        fs in proptest::collection::vec(-10.0f64..10.0, 9),
        q in 0.0f64..=1.0, e in -2.0f64..2.0, de in -20.0f64..20.0,
    ) {
        check(&params::<3, 3>(ce, cde, ra, &fs, q), e, de)?;
    }

    #[test]
    fn asymmetric_5x3_network(
        fs in proptest::collection::vec(-10.0f64..10.0, 15),
        q in 0.0f64..=1.0, e in -0.3f64..0.3, de in -3.0f64..3.0,
    ) {
        check(&params::<5, 3>(0.05, 0.5, 0.2, &fs, q), e, de)?;
    }
}

#[test]
fn q_selects_the_left_or_right_point() {
    let p = params::<2, 2>(0.05, 0.5, 0.3, &[1.0, -2.0, 3.0, 0.5], 1.0);
    let l = p.forward(0.01, 0.1);
    assert_eq!(l.tau_nn, l.y_l);
    let p0 = Params { q: 0.0, ..p };
    let l0 = p0.forward(0.01, 0.1);
    assert_eq!(l0.tau_nn, l0.y_r);
    assert!(l.y_l != l.y_r, "an open FOU gives distinct end points");
}
