//! `sin_cos3` against `f64::sin_cos` (glibc's, correctly rounded in all
//! but rare cases): within one ulp over the angles a run visits, two up
//! to where it hands over to `f64::sin_cos`, and exactly that beyond.
use delta_dyn::model::sin_cos3;

/// Distance in units in the last place of the exact value `b`.
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let m = b.abs();
    let ulp = f64::from_bits(m.to_bits() + 1) - m;
    ((a - b) / ulp).abs()
}

fn worst(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut w = (0.0, 0.0);
    for x in points {
        let [(s, c), (s2, c2), _] = sin_cos3([x, -x, 0.3]);
        let (es, ec) = x.sin_cos();
        let e = ulps(s, es).max(ulps(c, ec));
        assert_eq!((s2, c2), (-s, c), "odd and even at {x}");
        if e > w.0 {
            w = (e, x);
        }
    }
    w
}

#[test]
fn within_one_ulp_of_sin_cos_where_runs_go_and_two_far_beyond() {
    // A joint's whole range and its neighbourhood, densely.
    let near = worst((0..2_000_000).map(|i| -4.0 + 8.0 * i as f64 / 2e6));
    assert!(near.0 <= 1.0, "{near:?}");
    // Near multiples of π/2, where the reduction cancels.
    let edges = worst((-64..=64).flat_map(|k| {
        let c = k as f64 * core::f64::consts::FRAC_PI_2;
        (-500..=500).map(move |j| c + j as f64 * 1e-12)
    }));
    assert!(edges.0 <= 1.0, "{edges:?}");
    // Up to the hand-over, spread out: the reduced angle's own rounding
    // (fdlibm carries it as a tail; this does not) adds up to an ulp.
    let far = worst((0..1_000_000).map(|i| (i as f64 * 0.618_033_988_749) % 8.2e5));
    assert!(far.0 <= 2.0, "{far:?}");
}

#[test]
fn beyond_the_reduction_and_for_non_finite_angles_it_is_sin_cos() {
    for x in [1e6, -3e7, 1e300, f64::MAX, f64::INFINITY, f64::NEG_INFINITY] {
        let [a, _, _] = sin_cos3([x, 0.0, 0.0]);
        let b = x.sin_cos();
        assert_eq!(
            (a.0.to_bits(), a.1.to_bits()),
            (b.0.to_bits(), b.1.to_bits()),
            "{x}"
        );
    }
    let [(s, c), _, _] = sin_cos3([f64::NAN, 0.0, 0.0]);
    assert!(s.is_nan() && c.is_nan());
    // Signed zero and tiny angles keep their sign and exactness.
    let [(s0, c0), (s1, c1), (s2, _)] = sin_cos3([0.0, -0.0, 1e-300]);
    assert_eq!(
        (s0.to_bits(), c0, s1.to_bits(), c1),
        (0.0f64.to_bits(), 1.0, (-0.0f64).to_bits(), 1.0)
    );
    assert_eq!(s2, 1e-300);
}
