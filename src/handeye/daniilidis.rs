//! Daniilidis: K. Daniilidis, "Hand-eye calibration using dual quaternions", The International
//! Journal of Robotics Research 18(3), 286–298, 1999. Each motion as a dual quaternion
//! (q, q′ = ½ (0, t) q); with a, a′, b, b′ their vector parts, the 6 × 8 block
//! [a − b, [a + b]×, 0, 0; a′ − b′, [a′ + b′]×, a − b, [a + b]×] of eq. 31 for each motion; the
//! solution λ₁ v₇ + λ₂ v₈ in the span of the two right singular vectors of the smallest singular
//! values, λ fixed by the unit and orthogonality constraints (eqs. 34–35).

use super::algebra::{isometry, quaternion, rot, rotation_of, skew, Motion};
use nalgebra::{DMatrix, Isometry3, Quaternion, SVector, Vector3, Vector4};

/// Quaternion product of (w, x, y, z) vectors.
fn mul(p: &Vector4<f64>, q: &Vector4<f64>) -> Vector4<f64> {
    let r = Quaternion::new(p[0], p[1], p[2], p[3]) * Quaternion::new(q[0], q[1], q[2], q[3]);
    Vector4::new(r.w, r.i, r.j, r.k)
}

/// The dual quaternion (q, q′) of `x`, q with w ≥ 0.
fn dual(x: &Isometry3<f64>) -> (Vector4<f64>, Vector4<f64>) {
    let q = quaternion(&rot(x));
    let t = x.translation.vector;
    (q, 0.5 * mul(&Vector4::new(0.0, t.x, t.y, t.z), &q))
}

/// X of A X = X B over `motions`; `None` when the null space does not give a unit dual
/// quaternion (fewer than two motions with different axes).
pub fn solve(motions: &[Motion]) -> Option<Isometry3<f64>> {
    let k = motions.len();
    if k < 2 {
        return None;
    }
    let mut t = DMatrix::zeros(6 * k, 8);
    for (m, mo) in motions.iter().enumerate() {
        let ((qa, qa2), (qb, qb2)) = (dual(&mo.a), dual(&mo.b));
        let v = |q: &Vector4<f64>| Vector3::new(q[1], q[2], q[3]);
        let (a, a2, b, b2) = (v(&qa), v(&qa2), v(&qb), v(&qb2));
        let r0 = 6 * m;
        t.view_mut((r0, 0), (3, 1)).copy_from(&(a - b));
        t.view_mut((r0, 1), (3, 3)).copy_from(&skew(&(a + b)));
        t.view_mut((r0 + 3, 0), (3, 1)).copy_from(&(a2 - b2));
        t.view_mut((r0 + 3, 1), (3, 3)).copy_from(&skew(&(a2 + b2)));
        t.view_mut((r0 + 3, 4), (3, 1)).copy_from(&(a - b));
        t.view_mut((r0 + 3, 5), (3, 3)).copy_from(&skew(&(a + b)));
    }
    let svd = t.svd(false, true);
    let vt = svd.v_t?;
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    if order.len() < 8 {
        return None;
    }
    let row =
        |i: usize| -> SVector<f64, 8> { vt.row(order[i]).transpose().fixed_rows::<8>(0).into() };
    let (v7, v8) = (row(6), row(7));
    let (u1, w1) = (v7.fixed_rows::<4>(0), v7.fixed_rows::<4>(4));
    let (u2, w2) = (v8.fixed_rows::<4>(0), v8.fixed_rows::<4>(4));
    // (λ₁, λ₂) with λ₁² u₁ᵀv₁ + λ₁λ₂ (u₁ᵀv₂ + u₂ᵀv₁) + λ₂² u₂ᵀv₂ = 0 (orthogonality of the real
    // and dual parts): the two root directions by the cancellation-free formula (one of them is
    // the spurious (0, q), whose real part vanishes), then the one whose real part is largest,
    // scaled to unit length (eq. 35).
    let (qa, qb, qc) = (u1.dot(&w1), u1.dot(&w2) + u2.dot(&w1), u2.dot(&w2));
    let disc = qb * qb - 4.0 * qa * qc;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let q = -0.5 * (qb + if qb < 0.0 { -1.0 } else { 1.0 } * disc.sqrt());
    let real_norm =
        |(x, y): (f64, f64)| x * x * u1.dot(&u1) + 2.0 * x * y * u1.dot(&u2) + y * y * u2.dot(&u2);
    let best = [(q, qa), (qc, q)]
        .into_iter()
        .filter(|(x, y)| x.hypot(*y) > 0.0)
        .map(|(x, y)| {
            let h = x.hypot(y);
            (x / h, y / h)
        })
        .max_by(|a, b| real_norm(*a).total_cmp(&real_norm(*b)))?;
    let val = real_norm(best);
    if !(val > 0.0 && val.is_finite()) {
        return None;
    }
    let scale = 1.0 / val.sqrt();
    let dq = v7 * (best.0 * scale) + v8 * (best.1 * scale);
    let q = Vector4::new(dq[0], dq[1], dq[2], dq[3]);
    let q2 = Vector4::new(dq[4], dq[5], dq[6], dq[7]);
    let conj = Vector4::new(q[0], -q[1], -q[2], -q[3]);
    let tq = 2.0 * mul(&q2, &conj);
    Some(isometry(
        &rotation_of(&q),
        &Vector3::new(tq[1], tq[2], tq[3]),
    ))
}
