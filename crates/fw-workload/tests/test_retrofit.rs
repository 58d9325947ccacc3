//! The retrofit workload on the host: the network beside the drive
//! reduces the drive's tracking error (both through the same encoders and
//! actuator), the limits bind and hold, the network's output is
//! `τ_fb − applied` wherever they do not bind, and the interrupt sees the
//! encoder exactly one period late.
use fw_workload::*;

/// Joint RMSE over the last 2 s, with the network (`true`) or the drive
/// alone (the same PD and limit, computed here).
fn rmse(network: bool) -> [f32; JOINTS] {
    let mut l = RetrofitLoop::new().unwrap();
    let mut sum = [0f32; JOINTS];
    let mut n = 0;
    while l.k < RETROFIT_STEPS {
        let t = l.k as f32 * DT;
        assert_eq!(l.setpoints, core::array::from_fn(|j| reference(j, t)));
        if network {
            l.interrupt().unwrap();
        } else {
            // The same drive on the same measurement and actuator.
            let m = l.measure();
            for j in 0..JOINTS {
                let (qd, wd) = reference(j, t);
                let (e, de) = (qd - m[j].0, wd - m[j].1);
                l.out[j].applied = l.actuate(j, DRIVE_KP * e + DRIVE_KD * de).0;
            }
            l.k += 1;
        }
        if t >= 3.0 {
            for j in 0..JOINTS {
                let e = reference(j, t).0 - l.plants[j].theta;
                sum[j] += e * e;
            }
            n += 1;
        }
        l.advance();
    }
    sum.map(|s| (s / n as f32).sqrt())
}

#[test]
fn the_network_beside_the_drive_reduces_its_error() {
    let (with, alone) = (rmse(true), rmse(false));
    eprintln!("joint RMSE over 3-5 s: drive alone {alone:?}, with SLIT2FNN {with:?}");
    for j in 0..JOINTS {
        assert!(
            with[j] < 0.5 * alone[j],
            "joint {j}: {} vs {}",
            with[j],
            alone[j]
        );
    }
}

#[test]
fn the_drive_limit_binds_and_the_torques_add_up() {
    let mut l = RetrofitLoop::new().unwrap();
    let mut prev = [0f32; JOINTS];
    while l.k < RETROFIT_STEPS {
        l.interrupt().unwrap();
        for o in &l.out {
            assert!(o.applied.abs() <= DRIVE_LIMIT);
            if !o.saturated {
                assert_eq!(o.applied, o.tau_fb - o.tau_nn);
            }
        }
        // The slew limit holds between periods.
        for (o, p) in l.out.iter().zip(&prev) {
            assert!((o.applied - p).abs() <= SLEW_NM_PER_S * DT * (1.0 + 1e-6));
        }
        prev = l.out.map(|o| o.applied);
        l.advance();
    }
    eprintln!("saturated joint periods: {}", l.saturated_periods);
    assert!(l.saturated_periods > 0, "the limit binds");
    let g = l
        .joints
        .iter()
        .map(|j| j.stats().saturation_frozen)
        .sum::<u64>();
    // Each saturated period freezes the next learning step (the last
    // period's status is never read).
    assert!(g + 3 >= u64::from(l.saturated_periods) && g <= u64::from(l.saturated_periods));
}

#[test]
fn the_host_record_is_the_loop_run_in_the_firmwares_order() {
    let mut lines = Vec::new();
    let end = run_retrofit(|l| lines.push(l)).unwrap();
    assert_eq!(end.k, RETROFIT_STEPS);
    let samples = lines
        .iter()
        .filter(|l| matches!(l, RetrofitLine::Sample { .. }))
        .count();
    assert_eq!(samples as u32, RETROFIT_STEPS / SAMPLE_EVERY);
    assert!(lines.contains(&RetrofitLine::Saturated(end.saturated_periods)));
}

#[test]
fn the_interrupt_sees_the_encoder_one_period_late() {
    let mut l = RetrofitLoop::new().unwrap();
    let mut seen = Vec::new();
    let mut truth = Vec::new();
    while l.k < 500 {
        truth.push(encoder(&l.plants));
        // What the interrupt will measure now: the reading of
        // MEASUREMENT_DELAY periods before.
        seen.push(l.readings[0]);
        l.interrupt().unwrap();
        l.advance();
    }
    for k in MEASUREMENT_DELAY..seen.len() {
        assert_eq!(seen[k], truth[k - MEASUREMENT_DELAY], "period {k}");
    }
    // And it moves: a lag of any other length would not match.
    assert!((1..seen.len()).filter(|&k| seen[k] != seen[k - 1]).count() > 250);
}
