//! [`Walked::on_curve`] on a bent curve: the calibrated IRB 2400 with the wrist centre
//! nearest axis 1 (`singular_tests::calibrated_irb2400_wrist_centre_near_axis1_keeps_q_branch`),
//! whose near-solutions lie on a curve along θ1 (θ4, θ6 following). Expected: a
//! point of the walked curve between two of its recorded points is on it (where
//! the tangent lines of the recorded points miss it by more than [`ON_WALKED`]),
//! a point 1e-3 rad off it is not, and a second walk from the curve walks nothing.

use super::*;
use crate::ik::wrap::wrap;

fn irb2400_near_axis1() -> (Robot, Frame, Joints) {
    let robot = crate::ik::general::singular_tests::calibrated_irb2400();
    let q = [
        0.6916988557620573,
        2.6990469967342423,
        -0.39974922458315176,
        1.30253518171192,
        1.3219978450207535,
        -0.6038249947528908,
    ];
    let t = fk::forward(&robot, &q);
    (robot, t, q)
}

/// The distance (rad) of `p` from the tangent line of the recorded point `k`.
fn off_tangent(w: &Walked, k: usize, p: &Joints) -> f64 {
    let d = Vector6::from_fn(|i, _| wrap(p[i] - w.dense_q[k][i]));
    (d - w.dense_n[k] * w.dense_n[k].dot(&d)).norm()
}

#[test]
fn a_start_on_a_bent_walked_curve_is_on_it() {
    let (robot, t, q) = irb2400_near_axis1();
    let mut visited = Walked::default();
    let mut out = Candidates::default();
    assert!(walk(&robot, &t, &q, &mut visited, &mut out));
    let recorded = visited.dense_q.len();
    assert!(recorded > 40, "{recorded} points recorded");
    // Half a step past each recorded point of the walk's middle, corrected onto the
    // curve: on it; the same point moved 1e-3 rad across the curve: not on it.
    let mut bent = 0;
    for k in 10..30 {
        let (q0, n0) = (visited.dense_q[k], visited.dense_n[k]);
        let mid: Joints = std::array::from_fn(|i| q0[i] + 0.5 * STEP * n0[i]);
        let p = settle(&robot, &t, mid, None, ALONG, f64::INFINITY).unwrap();
        assert!(p.r <= OFF_CURVE * robot.scale(), "point {k} off the curve");
        let tangent_miss = (0..recorded)
            .filter(|&j| within(&visited.dense_q[j], &p.q, 2.0 * STEP))
            .all(|j| off_tangent(&visited, j, &p.q) > ON_WALKED);
        bent += usize::from(tangent_miss);
        assert!(
            visited.on_curve(&robot, &t, &p),
            "point {k}: not on the walked curve"
        );
        // Across: a unit vector orthogonal to the tangent (Gram–Schmidt on e_1..).
        let across = (0..6)
            .map(|i| {
                let e = Vector6::from_fn(|j, _| f64::from(u8::from(i == j)));
                e - p.n * p.n.dot(&e)
            })
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap()
            .normalize();
        let mut off = p;
        off.q = std::array::from_fn(|i| p.q[i] + 1e-3 * across[i]);
        assert!(
            !visited.on_curve(&robot, &t, &off),
            "point {k} + 1e-3 across: on it"
        );
    }
    assert!(
        bent > 0,
        "every middle point on a recorded tangent line: not bent"
    );
    // A second walk from a recorded point of the curve (on its own tangent line):
    // recognised, nothing walked or recorded.
    let (n0, start) = (out.n, visited.q[5]);
    assert!(walk(&robot, &t, &start, &mut visited, &mut out));
    assert_eq!((visited.dense_q.len(), out.n), (recorded, n0));
}
