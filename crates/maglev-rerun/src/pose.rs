//! Vertical exaggeration of poses for the 3D view.
//!
//! Gaps are millimetres on bodies metres long; drawn true to scale nothing
//! seems to move. The 3D view therefore draws every body lowered by
//! `(scale - 1) * gap`, where `gap` is the body's own gap (a magnet), the mean
//! gap of its module (a beam) or of the vehicle (the car body): drawn gaps are
//! `scale` times the true ones, and a magnet that touches the rail is drawn
//! touching it. Tilts (pitch and roll, the rotation about the horizontal
//! axes, relative to the body's first pose) are multiplied by `scale` too, so
//! a pitched beam stays lined up with its exaggerated magnets; the rotation
//! about the vertical axis is kept. The track is drawn as it is.

/// Which world axis points up in the simulator's poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UpAxis {
    /// +Y up (rapier's usual convention).
    Y,
    /// +Z up.
    #[default]
    Z,
}

impl UpAxis {
    /// The unit vector.
    pub fn vector(self) -> [f64; 3] {
        match self {
            UpAxis::Y => [0.0, 1.0, 0.0],
            UpAxis::Z => [0.0, 0.0, 1.0],
        }
    }
}

pub(crate) type Quat = [f64; 4]; // x, y, z, w

pub(crate) fn quat_mul(a: Quat, b: Quat) -> Quat {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

pub(crate) fn quat_conj(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], q[3]]
}

pub(crate) fn quat_normalize(q: Quat) -> Option<Quat> {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n.is_finite() && n > 1e-12 {
        Some([q[0] / n, q[1] / n, q[2] / n, q[3] / n])
    } else {
        None
    }
}

/// Rotation vector (axis times angle) of a unit quaternion.
pub(crate) fn quat_to_rotvec(q: Quat) -> [f64; 3] {
    let q = if q[3] < 0.0 {
        [-q[0], -q[1], -q[2], -q[3]]
    } else {
        q
    };
    let s2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    if s2 < 1e-6 {
        // Small angle (the usual case here): angle/s = 2 atan(s/w)/s
        // = (2/w)(1 - x/3 + x²/5 - ...), x = s²/w²; no square root or trigonometry.
        let x = s2 / (q[3] * q[3]);
        let k = 2.0 / q[3] * (1.0 - x / 3.0 + x * x / 5.0);
        return [k * q[0], k * q[1], k * q[2]];
    }
    let s = s2.sqrt();
    let angle = 2.0 * s.atan2(q[3]);
    [q[0] / s * angle, q[1] / s * angle, q[2] / s * angle]
}

pub(crate) fn rotvec_to_quat(v: [f64; 3]) -> Quat {
    let a2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if a2 < 2.5e-3 {
        // |angle| < 0.05 rad (the usual case here): Taylor series of
        // sin(a/2)/a and cos(a/2), exact to better than 1e-13.
        let a4 = a2 * a2;
        let k = 0.5 - a2 / 48.0 + a4 / 3840.0;
        let w = 1.0 - a2 / 8.0 + a4 / 384.0 - a4 * a2 / 46080.0;
        return [k * v[0], k * v[1], k * v[2], w];
    }
    let angle = a2.sqrt();
    let (s, c) = (angle / 2.0).sin_cos();
    [v[0] / angle * s, v[1] / angle * s, v[2] / angle * s, c]
}

/// The drawn pose of a body: translation lowered by `(scale-1)*gap` along
/// `up`, tilt relative to `q0` multiplied by `scale`.
pub(crate) fn exaggerate(
    translation: [f64; 3],
    rotation: Quat,
    q0: Quat,
    gap: f64,
    scale: f64,
    up: [f64; 3],
) -> Option<([f32; 3], [f32; 4])> {
    if !translation.iter().all(|v| v.is_finite()) {
        return None;
    }
    let n2 = rotation.iter().map(|c| c * c).sum::<f64>();
    let q = if (n2 - 1.0).abs() < 1e-9 {
        rotation
    } else {
        quat_normalize(rotation)?
    };
    let gap = if gap.is_finite() { gap } else { 0.0 };
    let shift = (scale - 1.0) * gap;
    let t = [
        translation[0] - shift * up[0],
        translation[1] - shift * up[1],
        translation[2] - shift * up[2],
    ];
    let q_drawn = if (scale - 1.0).abs() < 1e-12 || q == q0 {
        q
    } else {
        let rel = quat_mul(q, quat_conj(q0));
        let w = quat_to_rotvec(rel);
        let along = w[0] * up[0] + w[1] * up[1] + w[2] * up[2];
        let mut w2 = [
            along * up[0] + scale * (w[0] - along * up[0]),
            along * up[1] + scale * (w[1] - along * up[1]),
            along * up[2] + scale * (w[2] - along * up[2]),
        ];
        let n = (w2[0] * w2[0] + w2[1] * w2[1] + w2[2] * w2[2]).sqrt();
        if n > std::f64::consts::PI {
            let k = std::f64::consts::PI / n;
            w2 = [w2[0] * k, w2[1] * k, w2[2] * k];
        }
        quat_mul(rotvec_to_quat(w2), q0)
    };
    Some((
        [t[0] as f32, t[1] as f32, t[2] as f32],
        [
            q_drawn[0] as f32,
            q_drawn[1] as f32,
            q_drawn[2] as f32,
            q_drawn[3] as f32,
        ],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotvec_round_trip() {
        for v in [
            [0.1, -0.2, 0.3],
            [0.0, 0.0, 1e-9],
            [2.0, 1.0, -0.5],
            [3e-5, -2e-5, 1e-5],
            [1.5e-4, 0.0, 0.0],
            [0.0, 0.049, 0.0],
            [0.03, 0.0, -0.039],
            [0.0, 0.0021, 0.0],
        ] {
            let q = rotvec_to_quat(v);
            let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-12, "{v:?}: |q| = {n}");
            let back = quat_to_rotvec(q);
            for i in 0..3 {
                assert!((back[i] - v[i]).abs() < 1e-12, "{v:?} -> {back:?}");
            }
            // Against the closed forms.
            let a = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if a > 0.0 {
                let exact_w = (a / 2.0).cos();
                assert!((q[3] - exact_w).abs() < 1e-14, "{v:?}");
                for i in 0..3 {
                    let exact = v[i] / a * (a / 2.0).sin();
                    assert!((q[i] - exact).abs() < 1e-14, "{v:?}");
                }
            }
        }
    }

    #[test]
    fn lowers_by_scaled_gap_and_scales_pitch() {
        let q0 = [0.0, 0.0, 0.0, 1.0];
        // Pitch about the y axis (horizontal for Z up) by 1 mrad.
        let q = rotvec_to_quat([0.0, 1e-3, 0.0]);
        let (t, r) = exaggerate([1.0, 2.0, 0.5], q, q0, 0.008, 20.0, [0.0, 0.0, 1.0]).unwrap();
        assert!((t[2] as f64 - (0.5 - 19.0 * 0.008)).abs() < 1e-6);
        assert_eq!([t[0], t[1]], [1.0, 2.0]);
        let w = quat_to_rotvec([r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64]);
        assert!((w[1] - 20e-3).abs() < 1e-6, "{w:?}");
        // Yaw (about the vertical) is kept.
        let q = rotvec_to_quat([0.0, 0.0, 1e-3]);
        let (_, r) = exaggerate([0.0; 3], q, q0, 0.0, 20.0, [0.0, 0.0, 1.0]).unwrap();
        let w = quat_to_rotvec([r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64]);
        assert!((w[2] - 1e-3).abs() < 1e-7, "{w:?}");
    }

    #[test]
    fn non_finite_pose_is_skipped() {
        let q0 = [0.0, 0.0, 0.0, 1.0];
        assert!(exaggerate([f64::NAN, 0.0, 0.0], q0, q0, 0.0, 20.0, [0.0, 0.0, 1.0]).is_none());
        assert!(exaggerate([0.0; 3], [0.0; 4], q0, 0.0, 20.0, [0.0, 0.0, 1.0]).is_none());
    }
}
