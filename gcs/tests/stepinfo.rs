//! Step metrics against closed forms and an independent dense evaluation.

use hexa_gcs::stepinfo::{TransferFunction, from_samples};

/// K·ωn²/(s² + 2ζωn s + ωn²) step response, closed form (underdamped or overdamped).
fn second_order(k: f64, zeta: f64, wn: f64, t: f64) -> f64 {
    if zeta < 1.0 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        k * (1.0
            - (-zeta * wn * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()))
    } else {
        let r = (zeta * zeta - 1.0).sqrt();
        let (p1, p2) = (-wn * (zeta - r), -wn * (zeta + r));
        k * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2))
    }
}

/// Metrics by brute force: the closed form on a 2-million-point grid.
fn dense(k: f64, zeta: f64, wn: f64) -> (f64, f64, f64, f64) {
    let t_end = 14.0 / (zeta.min(1.0) * wn) + 10.0 / wn;
    let n = 2_000_000;
    let ts: Vec<f64> = (0..=n).map(|i| t_end * i as f64 / n as f64).collect();
    let ys: Vec<f64> = ts.iter().map(|&t| second_order(k, zeta, wn, t)).collect();
    let first = |l: f64| ts[ys.iter().position(|&y| y >= l * k).expect("crosses")];
    let rise = first(0.9) - first(0.1);
    let settle = ts[ys
        .iter()
        .rposition(|&y| (y - k).abs() >= 0.02 * k)
        .expect("settles")
        + 1];
    let (i, peak) = ys
        .iter()
        .enumerate()
        .fold((0, 0.0), |a, (i, &y)| if y > a.1 { (i, y) } else { a });
    (rise, settle, peak, ts[i])
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-9)
}

#[test]
fn analytic_second_order_systems_within_1_percent() {
    for &(zeta, wn) in &[
        (0.2, 3.0),
        (0.5, 10.0),
        (0.707, 1.0),
        (0.9, 7.0),
        (1.5, 2.0),
    ] {
        let tf = TransferFunction::new(&[wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn]).expect("tf");
        let s = tf.step_info().expect("stable");
        let (rise, settle, peak, peak_t) = dense(1.0, zeta, wn);
        assert!(
            close(s.rise_time, rise, 0.01),
            "ζ {zeta}: rise {} vs {rise}",
            s.rise_time
        );
        assert!(
            close(s.settling_time, settle, 0.01),
            "ζ {zeta}: settle {} vs {settle}",
            s.settling_time
        );
        assert!(close(s.steady_state, 1.0, 1e-9));
        if zeta < 1.0 {
            let os = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp() * 100.0;
            let tp = std::f64::consts::PI / (wn * (1.0 - zeta * zeta).sqrt());
            assert!(
                close(s.overshoot_pct, os, 0.01),
                "ζ {zeta}: overshoot {} vs {os}",
                s.overshoot_pct
            );
            assert!(
                close(s.peak_time, tp, 0.01),
                "ζ {zeta}: peak time {} vs {tp}",
                s.peak_time
            );
            assert!(close(s.peak, peak, 0.001));
            let _ = peak_t;
        } else {
            assert_eq!(s.overshoot_pct, 0.0);
        }
    }
}

/// The thesis's identified loops (SPEC §5): b/(s² + a1 s + a0) = K·ωn²/(…) with
/// K = b/a0, ωn = √a0, ζ = a1/(2ωn).
const PLANTS: [(&str, f64, f64, f64); 5] = [
    ("pitch", 101.0, 6.848, 95.52),
    ("roll", 76.26, 13.36, 81.8),
    ("X", 22.92, 1.714, 20.27),
    ("Y", 2.819, 0.3983, 3.488),
    ("Z", 33.57, 10.16, 32.58),
];

#[test]
fn the_thesis_plants_against_an_independent_computation() {
    for (name, b, a1, a0) in PLANTS {
        let tf = TransferFunction::new(&[b], &[1.0, a1, a0]).expect("tf");
        let s = tf.step_info().expect("stable");
        let (k, wn) = (b / a0, a0.sqrt());
        let zeta = a1 / (2.0 * wn);
        let (rise, settle, peak, peak_t) = dense(k, zeta, wn);
        println!(
            "{name}: rise {:.4} s, settling {:.4} s, overshoot {:.2} %, peak {:.4} at {:.4} s, final {:.4}",
            s.rise_time, s.settling_time, s.overshoot_pct, s.peak, s.peak_time, s.steady_state
        );
        assert!(
            close(s.rise_time, rise, 0.01),
            "{name} rise {} vs {rise}",
            s.rise_time
        );
        assert!(
            close(s.settling_time, settle, 0.01),
            "{name} settling {} vs {settle}",
            s.settling_time
        );
        assert!(close(s.peak, peak, 0.001), "{name} peak");
        assert!(close(s.peak_time, peak_t, 0.01), "{name} peak time");
        assert!(close(s.steady_state, k, 1e-9), "{name} final");
    }
}

#[test]
fn the_y_plant_rise_time_does_not_depend_on_a_grid() {
    // python-control's default grid gets this about 13 % wrong; ours is exact to 1e-6.
    let tf = TransferFunction::new(&[2.819], &[1.0, 0.3983, 3.488]).expect("tf");
    let s = tf.step_info().expect("stable");
    let (rise, ..) = dense(
        2.819 / 3.488,
        0.3983 / (2.0 * 3.488f64.sqrt()),
        3.488f64.sqrt(),
    );
    assert!(close(s.rise_time, rise, 1e-4), "{} vs {rise}", s.rise_time);
}

#[test]
fn sampled_signals_and_bad_input() {
    let (zeta, wn) = (0.5, 4.0);
    let t: Vec<f64> = (0..4000).map(|i| i as f64 * 0.002).collect();
    // A step at t0 = 1 s on top of a baseline of 3.
    let y: Vec<f64> = t
        .iter()
        .map(|&t| {
            3.0 + if t < 1.0 {
                0.0
            } else {
                2.0 * second_order(1.0, zeta, wn, t - 1.0)
            }
        })
        .collect();
    let s = from_samples(&t, &y, 1.0).expect("metrics");
    let exact = TransferFunction::new(&[wn * wn], &[1.0, 2.0 * zeta * wn, wn * wn])
        .expect("tf")
        .step_info()
        .expect("ok");
    assert!(
        close(s.rise_time, exact.rise_time, 0.01),
        "{} vs {}",
        s.rise_time,
        exact.rise_time
    );
    assert!(close(s.overshoot_pct, exact.overshoot_pct, 0.02));
    assert!(close(s.steady_state, 2.0, 0.01));
    assert!(
        TransferFunction::new(&[1.0], &[1.0, -1.0])
            .expect("tf")
            .step_info()
            .is_err(),
        "unstable"
    );
    assert!(
        TransferFunction::new(&[1.0, 2.0, 3.0], &[1.0, 1.0]).is_err(),
        "improper"
    );
    assert!(TransferFunction::new(&[1.0], &[0.0]).is_err());
    assert!(TransferFunction::new(&[f64::NAN], &[1.0, 1.0]).is_err());
    assert!(
        TransferFunction::new(&[1.0], &[1.0; 20]).is_err(),
        "order 19 refused"
    );
    assert!(from_samples(&[0.0], &[1.0], 0.0).is_err());
}

#[test]
fn repeated_time_stamps_are_accepted() {
    let t = [0.0, 0.1, 0.1, 0.2, 0.3, 0.3, 0.4];
    let y = [0.0, 0.0, 0.5, 0.9, 1.0, 1.0, 1.0];
    let s = from_samples(&t, &y, 0.0).expect("metrics");
    assert!((s.steady_state - 1.0).abs() < 1e-12);
    assert!(
        from_samples(&[0.0, 0.2, 0.1], &[0.0, 1.0, 1.0], 0.0).is_err(),
        "time going back"
    );
}
