//! Unit tests of the branch-choice search: unwrapping across ±π, live shifts under
//! limits, restarts, bundles, rounding helpers, input errors.

use super::*;

const INF: f64 = f64::INFINITY;

fn params(
    bound: &[f64],
    lower: [f64; 6],
    upper: [f64; 6],
    start: Option<[f64; 6]>,
) -> FollowParams<'_> {
    FollowParams {
        bound,
        lower,
        upper,
        weights: [1.0; 6],
        start,
        start_tolerance: 1e-6,
    }
}

/// One joint moving, the others at zero: layers of K slots from values[layer][slot].
fn one_joint(values: &[&[f64]]) -> (Vec<f64>, Vec<u8>, usize) {
    let k = values.iter().map(|v| v.len()).max().unwrap_or(1);
    let mut q = Vec::new();
    let mut valid = Vec::new();
    for row in values {
        for s in 0..k {
            match row.get(s) {
                Some(&x) if x.is_finite() => {
                    q.extend_from_slice(&[x, 0., 0., 0., 0., 0.]);
                    valid.push(1);
                }
                _ => {
                    q.extend_from_slice(&[f64::NAN; 6]);
                    valid.push(0);
                }
            }
        }
    }
    (q, valid, k)
}

#[test]
fn unwraps_across_pi_and_respects_a_2pi_range() {
    // Joint 1 goes 3.0 → 3.1 → −3.1 (= 3.18) → −3.0 (= 3.28): continuous across π.
    let (q, v, k) = one_joint(&[&[3.0], &[3.1], &[-3.1], &[-3.0]]);
    let b = [0.3; 18];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, [-INF; 6], [INF; 6], None),
    )
    .unwrap();
    assert_eq!(out.breaks, 0);
    let j1: Vec<f64> = (0..4).map(|l| out.q[6 * l]).collect();
    assert!((j1[3] - (2.0 * PI - 3.0)).abs() < 1e-12, "{j1:?}");
    // With limits ±π the crossing is impossible: one break (jump of 2π − 0.2).
    let lim = [PI; 6];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, lim.map(|x| -x), lim, None),
    )
    .unwrap();
    assert_eq!(out.breaks, 1);
    assert_eq!(out.gap, vec![Gap::Continuous, Gap::Jump, Gap::Continuous]);
    assert!((out.step[1] - 6.2).abs() < 1e-12);
    // With ±2π limits both equivalents are live: no break, and the sequence is the
    // one centred in the range (2.9 … 3.28 rather than 2.9 − 2π … −3.0).
    let (q, v, k) = one_joint(&[&[2.9], &[3.1], &[-3.1], &[-3.0]]);
    let lim = [2.0 * PI; 6];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, lim.map(|x| -x), lim, None),
    )
    .unwrap();
    assert_eq!(out.breaks, 0);
    let j1: Vec<f64> = (0..4).map(|l| out.q[6 * l]).collect();
    assert!(
        (j1[0] - 2.9).abs() < 1e-15 && (j1[3] - (2.0 * PI - 3.0)).abs() < 1e-12,
        "{j1:?}"
    );
}

#[test]
fn q_start_picks_the_equivalent_and_the_limits_then_bind() {
    // Joint 1 in [−2π, 2π] rises from 1.0 by 0.2 per sample to 2.4 (8 samples).
    let vals: Vec<[f64; 1]> = (0..8).map(|i| [1.0 + 0.2 * i as f64]).collect();
    let rows: Vec<&[f64]> = vals.iter().map(|r| &r[..]).collect();
    let (q, v, k) = one_joint(&rows);
    let b = [0.3; 42];
    let lim = [2.0 * PI; 6];
    // Start at the equivalent 1.0 − 2π: it is kept throughout.
    let start = [1.0 - 2.0 * PI, 0., 0., 0., 0., 0.];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, lim.map(|x| -x), lim, Some(start)),
    )
    .unwrap();
    assert_eq!(out.breaks, 0);
    assert!((out.q[6 * 7] - (2.4 - 2.0 * PI)).abs() < 1e-12);
    // Starting at 1.0 with an upper limit of 2.1, the sequence reaches 2.0 at
    // sample 5 and must jump to the other equivalent, 2.2 − 2π, at sample 6.
    let mut up = lim;
    up[0] = 2.1;
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, lim.map(|x| -x), up, Some([1.0, 0., 0., 0., 0., 0.])),
    )
    .unwrap();
    assert_eq!(out.breaks, 1);
    assert_eq!(out.gap[5], Gap::Jump);
    assert!((out.q[6 * 5] - 2.0).abs() < 1e-12 && (out.q[6 * 6] - (2.2 - 2.0 * PI)).abs() < 1e-12);
    // A start outside the limits is refused.
    let r = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, [0.5; 6], up, Some([1.0, 0., 0., 0., 0., 0.])),
    );
    assert!(r.is_err());
}

#[test]
fn restart_goes_as_far_as_possible() {
    // Slot 0 continues to layer 2 then ends; slot 1 exists from layer 1 on.
    let (q, v, k) = one_joint(&[
        &[0.0, f64::NAN],
        &[0.1, 2.0],
        &[0.2, 2.1],
        &[f64::NAN, 2.2],
        &[f64::NAN, 2.3],
    ]);
    let b = [0.3; 24];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, [-INF; 6], [INF; 6], Some([0.0; 6])),
    )
    .unwrap();
    assert_eq!(out.breaks, 1);
    assert_eq!(&out.slot[..], &[0, 0, 0, 1, 1]);
    assert_eq!(
        out.gap,
        vec![Gap::Continuous, Gap::Continuous, Gap::Jump, Gap::Continuous]
    );
    assert!((out.step[2] - 2.0).abs() < 1e-12);
    // A sample without nodes is a hole, crossed with a restart.
    let (q, v, k) = one_joint(&[&[0.0], &[f64::NAN], &[0.1]]);
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&[0.3; 12], [-INF; 6], [INF; 6], None),
    )
    .unwrap();
    assert_eq!(out.gap, vec![Gap::Hole, Gap::Hole]);
    assert_eq!(out.breaks, 1);
    assert!(out.q[6].is_nan() && (out.q[12] - 0.1).abs() < 1e-15);
}

#[test]
fn a_dearer_bundle_with_more_live_shifts_is_kept() {
    // Joint 1 limited to [−4, 4] (a range over 2π). Two starts: 2.2 (only shift 0
    // is inside the limits: 2.2 − 2π < −4) and 3.0 (shifts −1 and 0). Both reach
    // 2.3 at layer 1 with the same key; the first is cheaper (0.1 vs 0.7) but has
    // fewer live shifts. The joint then climbs to 4.3, reachable only with shift
    // −1, so only the dearer history gets through without a break.
    let t = 2.0 * PI;
    let (q, v, k) = one_joint(&[
        &[2.2, 3.0],
        &[2.3],
        &[2.8],
        &[3.3 - t],
        &[3.8 - t],
        &[4.3 - t],
    ]);
    let mut lower = [-INF; 6];
    let mut upper = [INF; 6];
    lower[0] = -4.0;
    upper[0] = 4.0;
    let b = [0.75; 30];
    let out = follow(
        Layers {
            q: &q,
            valid: &v,
            k,
        },
        params(&b, lower, upper, None),
    )
    .unwrap();
    assert_eq!(out.breaks, 0);
    assert_eq!(out.slot[0], 1);
    assert!((out.cost - 2.7).abs() < 1e-12, "{}", out.cost);
    assert!((out.q[0] - (3.0 - t)).abs() < 1e-12 && (out.q[30] - (4.3 - t)).abs() < 1e-12);
    assert!(out.peak_states >= 2);
}

#[test]
fn fast_rounding_matches_the_library() {
    for &x in &[
        0.0f64, 0.4, 0.5, 1.5, 2.5, -0.5, -1.5, -2.4999, 3.7, -3.7, 1e15, -1e15, 7e15,
    ] {
        let even = if (x - x.trunc()).abs() == 0.5 {
            2.0 * (x / 2.0).round()
        } else {
            x.round()
        };
        assert_eq!(round(x), even, "{x}");
        assert_eq!(floor(x), x.floor(), "{x}");
        assert_eq!(ceil(x), x.ceil(), "{x}");
    }
}

#[test]
fn bad_inputs_are_errors() {
    let (q, v, k) = one_joint(&[&[0.0], &[0.1]]);
    let p = params(&[0.3; 5], [-INF; 6], [INF; 6], None);
    assert!(follow(
        Layers {
            q: &q,
            valid: &v,
            k
        },
        p
    )
    .is_err());
    let p = params(&[4.0; 6], [-INF; 6], [INF; 6], None);
    assert!(follow(
        Layers {
            q: &q,
            valid: &v,
            k
        },
        p
    )
    .is_err());
    let p = params(&[0.3; 6], [-INF; 6], [INF; 6], Some([1.0; 6]));
    assert!(follow(
        Layers {
            q: &q,
            valid: &v,
            k
        },
        p
    )
    .is_err());
    let mut nan = q.clone();
    nan[7] = f64::NAN;
    let p = params(&[0.3; 6], [-INF; 6], [INF; 6], None);
    let r = follow(
        Layers {
            q: &nan,
            valid: &v,
            k,
        },
        p,
    );
    assert!(matches!(r, Err(Error::NonFinite { index: 1, .. })), "{r:?}");
    let out = follow(
        Layers {
            q: &[],
            valid: &[],
            k: 8,
        },
        params(&[], [-INF; 6], [INF; 6], None),
    )
    .unwrap();
    assert!(out.q.is_empty() && out.gap.is_empty());
}
