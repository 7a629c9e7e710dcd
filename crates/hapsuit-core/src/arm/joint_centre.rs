//! Joint centres from the sensors' accelerations: the joint-position estimation of Seel, Raisch &
//! Schauer 2014 (Sensors 14:6891, sec. 3.2), with the segments' orientations known.
//!
//! A joint centre is a point fixed in both of the segments it joins, at r_p in the proximal
//! sensor's frame and r_d in the distal one's. Its acceleration, written from either sensor, is the
//! same: a_s + Γ_s(r) with a_s the sensor's specific force and Γ_s(r) = ω×(ω×r) + ω̇×r (their
//! eq. (4) writes a_s − Γ_s(o) with o the sensor's position from the joint, o = −r).
//! Seel et al. compare the two only in norm, as the sensors' relative orientation is unknown to
//! them; here each sensor's orientation q_earth_sensor is known (the estimator's), so the two are
//! compared as vectors in the earth frame, where gravity cancels:
//!   R_p (f_p − b_p + Γ_p(r_p)) = R_d (f_d − b_d + Γ_d(r_d)),
//! linear in the centres and in each sensor's accelerometer bias b. A chain of segments (torso,
//! upper arm, forearm, hand) is fitted at once, as the middle segments take part in two joints and
//! share their bias. The equations hold at every instant, so any linear filter of them holds too:
//! a moving average over `window_s` takes out the soft tissue's wobble and the noise of ω̇ (a
//! central difference) before the least squares.

use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};

/// One segment's sensor on the fit's uniform time grid.
#[derive(Clone, Copy, Debug)]
pub struct SensorOnGrid<'a> {
    pub q_earth_sensor: &'a [UnitQuaternion<f64>],
    /// Angular rate, bias removed [rad/s], sensor frame.
    pub gyr_rad_s: &'a [Vector3<f64>],
    /// Specific force [m/s²], sensor frame.
    pub acc_m_s2: &'a [Vector3<f64>],
}

/// A joint whose centre moves in its proximal sensor's frame, by unknown multiples of known
/// displacements: r_p(t) = r_p + Σᵢ αᵢ βᵢ(t) (the shoulder centre carried by the girdle). Its
/// acceleration then gains Σᵢ αᵢ (Γ βᵢ + 2ω×β̇ᵢ + β̈ᵢ), still linear in the unknowns.
#[derive(Clone, Copy, Debug)]
pub struct MovingCentre<'a> {
    pub joint: usize,
    /// βᵢ(t) on the grid, proximal sensor's frame [m per unit of αᵢ].
    pub basis_m: &'a [[Vector3<f64>; MOVING_TERMS]],
}

/// The number of displacements a moving centre is fitted with.
pub const MOVING_TERMS: usize = 3;

/// The fit's settings.
#[derive(Clone, Copy, Debug)]
pub struct JointCentreParams {
    /// Length of the moving average applied to the equations [s] (and the stride between the
    /// averaged equations kept: half of it).
    pub window_s: f64,
    /// Ridge weight on every unknown, relative to the mean diagonal of the normal equations: keeps
    /// a centre finite when the motion does not determine it.
    pub ridge: f64,
}

impl Default for JointCentreParams {
    fn default() -> Self {
        JointCentreParams { window_s: 0.1, ridge: 1e-6 }
    }
}

/// The fitted chain: for joint j (between sensor j and sensor j + 1) its centre in the proximal
/// and in the distal sensor's frame [m], each sensor's accelerometer bias [m/s²], and the RMS of
/// the averaged equations' residual [m/s²].
#[derive(Clone, Debug, PartialEq)]
pub struct ChainFit {
    pub proximal_m: Vec<Vector3<f64>>,
    pub distal_m: Vec<Vector3<f64>>,
    pub acc_bias_m_s2: Vec<Vector3<f64>>,
    /// The moving centre's αᵢ (empty without one).
    pub moving: Vec<f64>,
    pub residual_rms_m_s2: f64,
    /// Averaged equations used (three rows each per joint).
    pub windows: usize,
}

/// The skew-symmetric matrix of v: [v]× u = v × u.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Γ at sample k (0 < k < n − 1): r ↦ ω×(ω×r) + ω̇×r, ω̇ by a central difference.
fn gamma(s: &SensorOnGrid, k: usize, dt_s: f64) -> Matrix3<f64> {
    let w = s.gyr_rad_s[k];
    let w_dot = (s.gyr_rad_s[k + 1] - s.gyr_rad_s[k - 1]) / (2.0 * dt_s);
    skew(&w) * skew(&w) + skew(&w_dot)
}

/// Fits the chain's joint centres from samples `dt_s` apart; `valid[k]` is false where any sensor's
/// sample is missing or clipped. `None` with fewer than two sensors, unequal lengths, or no
/// window of valid samples.
pub fn fit_chain(
    sensors: &[SensorOnGrid],
    moving: Option<MovingCentre>,
    valid: &[bool],
    dt_s: f64,
    params: &JointCentreParams,
) -> Option<ChainFit> {
    let n = valid.len();
    let joints = sensors.len().checked_sub(1).filter(|j| *j > 0)?;
    if sensors.iter().any(|s| s.q_earth_sensor.len() != n || s.gyr_rad_s.len() != n || s.acc_m_s2.len() != n) {
        return None;
    }
    if moving.is_some_and(|m| m.joint >= joints || m.basis_m.len() != n) {
        return None;
    }
    let moving_terms = if moving.is_some() { MOVING_TERMS } else { 0 };
    let unknowns = 6 * joints + 3 * sensors.len() + moving_terms;
    let bias_col = |s: usize| 6 * joints + 3 * s;
    let moving_col = 6 * joints + 3 * sensors.len();
    let rows = 3 * joints;
    // Per sample k (1..n−1), the rows [A | y] of every joint; then their moving average.
    let mut a = vec![DMatrix::<f64>::zeros(rows, unknowns + 1); n];
    for (k, m) in a.iter_mut().enumerate().take(n.saturating_sub(1)).skip(1) {
        for (j, pair) in sensors.windows(2).enumerate() {
            for (side, s) in pair.iter().enumerate() {
                let r = s.q_earth_sensor[k].to_rotation_matrix().into_inner();
                let gamma = gamma(s, k, dt_s);
                // Proximal: R_p f_p − R_p b_p + R_p Γ_p r_p; distal with the opposite sign; the
                // specific forces go to the right-hand side.
                let sign = if side == 0 { 1.0 } else { -1.0 };
                m.view_mut((3 * j, 6 * j + 3 * side), (3, 3)).copy_from(&(sign * r * gamma));
                m.view_mut((3 * j, bias_col(j + side)), (3, 3)).copy_from(&(-sign * r));
                let y = -sign * r * s.acc_m_s2[k];
                let mut col = m.view_mut((3 * j, unknowns), (3, 1));
                col += y;
            }
        }
        if let Some(c) = moving {
            let s = &sensors[c.joint];
            let r = s.q_earth_sensor[k].to_rotation_matrix().into_inner();
            let (w, gamma) = (s.gyr_rad_s[k], gamma(s, k, dt_s));
            for i in 0..MOVING_TERMS {
                let (b0, b1, b2) = (c.basis_m[k - 1][i], c.basis_m[k][i], c.basis_m[k + 1][i]);
                let (b_dot, b_ddot) = ((b2 - b0) / (2.0 * dt_s), (b2 - 2.0 * b1 + b0) / (dt_s * dt_s));
                let col = r * (gamma * b1 + 2.0 * w.cross(&b_dot) + b_ddot);
                m.view_mut((3 * c.joint, moving_col + i), (3, 1)).copy_from(&col);
            }
        }
    }
    let w = ((params.window_s / dt_s).round() as usize).max(1);
    let stride = (w / 2).max(1);
    let mut normal = DMatrix::<f64>::zeros(unknowns + 1, unknowns + 1);
    let mut windows = 0;
    let mut start = 1;
    while start + w < n {
        if valid[start - 1..=start + w].iter().all(|v| *v) {
            let mut sum = DMatrix::<f64>::zeros(rows, unknowns + 1);
            for m in &a[start..start + w] {
                sum += m;
            }
            sum /= w as f64;
            normal += sum.transpose() * &sum;
            windows += 1;
        }
        start += stride;
    }
    if windows == 0 {
        return None;
    }
    let ata = normal.view((0, 0), (unknowns, unknowns)).into_owned();
    let aty = normal.view((0, unknowns), (unknowns, 1)).into_owned();
    let yty = normal[(unknowns, unknowns)];
    let ridge = params.ridge * ata.trace() / unknowns as f64;
    let x: DVector<f64> = (ata.clone() + DMatrix::identity(unknowns, unknowns) * ridge).cholesky()?.solve(&aty).column(0).into_owned();
    let sse = (yty - 2.0 * x.dot(&aty.column(0)) + (x.transpose() * &ata * &x)[(0, 0)]).max(0.0);
    let v = |c: usize| Vector3::new(x[c], x[c + 1], x[c + 2]);
    Some(ChainFit {
        proximal_m: (0..joints).map(|j| v(6 * j)).collect(),
        distal_m: (0..joints).map(|j| v(6 * j + 3)).collect(),
        acc_bias_m_s2: (0..sensors.len()).map(|s| v(bias_col(s))).collect(),
        moving: (0..moving_terms).map(|i| x[moving_col + i]).collect(),
        residual_rms_m_s2: (sse / (windows * rows) as f64).sqrt(),
        windows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::GRAVITY_M_S2;

    /// A three-segment chain (two spherical joints) moved through smooth rotations: each segment's
    /// orientation, and its sensor's rate and specific force from the exact kinematics.
    struct Chain {
        q: Vec<Vec<UnitQuaternion<f64>>>,
        gyr: Vec<Vec<Vector3<f64>>>,
        acc: Vec<Vec<Vector3<f64>>>,
    }

    /// The displacements of joint 0's proximal centre in sensor 0's frame, and their weights.
    fn basis(t: f64) -> [Vector3<f64>; MOVING_TERMS] {
        [Vector3::new(0.02 * t.sin(), 0.0, 0.0), Vector3::new(0.0, 0.02 * (0.5 * t).cos(), 0.0), Vector3::new(0.0, 0.01, 0.02 * (1.3 * t).sin())]
    }

    fn chain(n: usize, dt: f64, centres: &[(Vector3<f64>, Vector3<f64>)], bias: &[Vector3<f64>], moving: [f64; MOVING_TERMS]) -> Chain {
        // Orientation of segment s at time t: a smooth rotation vector (sums of sinusoids).
        let rot = |s: usize, t: f64| {
            let f = s as f64 + 1.0;
            UnitQuaternion::from_scaled_axis(Vector3::new(
                1.1 * (0.9 * f * t).sin() + 0.3 * s as f64,
                0.8 * (1.3 * t + f).cos(),
                0.9 * (0.7 * t * f + 0.5).sin(),
            ))
        };
        // Sensor 0's position: a swaying base; joint j at p_j + R_j r_pj, sensor j+1 at the joint
        // minus R_{j+1} r_dj.
        let pos = |s: usize, t: f64| {
            let mut p = Vector3::new(0.1 * (0.5 * t).sin(), 0.05 * (0.8 * t).cos(), 0.02 * t.sin());
            for (j, (rp, rd)) in centres.iter().enumerate().take(s) {
                let shift: Vector3<f64> = if j == 0 { basis(t).iter().zip(moving).map(|(b, a)| b * a).sum() } else { Vector3::zeros() };
                p += rot(j, t) * (rp + shift) - rot(j + 1, t) * rd;
            }
            p
        };
        let h = 1e-4;
        let mut out = Chain { q: vec![Vec::new(); 3], gyr: vec![Vec::new(); 3], acc: vec![Vec::new(); 3] };
        for k in 0..n {
            let t = k as f64 * dt;
            for s in 0..3 {
                let q = rot(s, t);
                let w_body = (rot(s, t).inverse() * rot(s, t + h)).scaled_axis() / h;
                let w_body = (w_body + (rot(s, t - h).inverse() * rot(s, t)).scaled_axis() / h) / 2.0;
                let a_earth = (pos(s, t + h) - 2.0 * pos(s, t) + pos(s, t - h)) / (h * h);
                out.q[s].push(q);
                out.gyr[s].push(w_body);
                out.acc[s].push(q.inverse() * (a_earth + Vector3::new(0.0, 0.0, GRAVITY_M_S2)) + bias[s]);
            }
        }
        out
    }

    fn fit(c: &Chain, dt: f64) -> ChainFit {
        let sensors: Vec<SensorOnGrid> =
            (0..3).map(|s| SensorOnGrid { q_earth_sensor: &c.q[s], gyr_rad_s: &c.gyr[s], acc_m_s2: &c.acc[s] }).collect();
        fit_chain(&sensors, None, &vec![true; c.q[0].len()], dt, &JointCentreParams::default()).unwrap()
    }

    #[test]
    fn recovers_known_centres_and_biases() {
        let centres = [
            (Vector3::new(0.02, 0.18, 0.05), Vector3::new(-0.04, 0.01, 0.15)),
            (Vector3::new(0.03, -0.02, -0.12), Vector3::new(0.01, 0.02, 0.14)),
        ];
        let bias = [Vector3::new(0.05, -0.03, 0.02), Vector3::new(-0.04, 0.0, 0.06), Vector3::new(0.02, 0.05, -0.05)];
        let dt = 0.01;
        let c = chain(2000, dt, &centres, &bias, [0.0; MOVING_TERMS]);
        let f = fit(&c, dt);
        for (j, (rp, rd)) in centres.iter().enumerate() {
            assert!((f.proximal_m[j] - rp).norm() < 2e-3, "joint {j} proximal {} vs {rp}", f.proximal_m[j]);
            assert!((f.distal_m[j] - rd).norm() < 2e-3, "joint {j} distal {} vs {rd}", f.distal_m[j]);
        }
        for (s, b) in bias.iter().enumerate() {
            assert!((f.acc_bias_m_s2[s] - b).norm() < 0.02, "bias {s}");
        }
        assert!(f.residual_rms_m_s2 < 0.05, "{}", f.residual_rms_m_s2);
    }

    #[test]
    fn a_moving_centre_and_its_weights_are_recovered_and_ignoring_it_costs_accuracy() {
        let centres = [
            (Vector3::new(0.02, 0.18, 0.05), Vector3::new(-0.04, 0.01, 0.15)),
            (Vector3::new(0.03, -0.02, -0.12), Vector3::new(0.01, 0.02, 0.14)),
        ];
        let alpha = [0.8, -0.5, 1.2];
        let dt = 0.01;
        let c = chain(2000, dt, &centres, &[Vector3::zeros(); 3], alpha);
        let b: Vec<_> = (0..2000).map(|k| basis(k as f64 * dt)).collect();
        let sensors: Vec<SensorOnGrid> =
            (0..3).map(|s| SensorOnGrid { q_earth_sensor: &c.q[s], gyr_rad_s: &c.gyr[s], acc_m_s2: &c.acc[s] }).collect();
        let valid = vec![true; 2000];
        let params = JointCentreParams::default();
        let f = fit_chain(&sensors, Some(MovingCentre { joint: 0, basis_m: &b }), &valid, dt, &params).unwrap();
        for (a, fitted) in alpha.iter().zip(&f.moving) {
            assert!((a - fitted).abs() < 0.05, "{alpha:?} {:?}", f.moving);
        }
        assert!((f.distal_m[0] - centres[0].1).norm() < 2e-3, "{}", f.distal_m[0]);
        let fixed = fit_chain(&sensors, None, &valid, dt, &params).unwrap();
        assert!((fixed.distal_m[0] - centres[0].1).norm() > 3.0 * (f.distal_m[0] - centres[0].1).norm());
        assert!(fit_chain(&sensors, Some(MovingCentre { joint: 2, basis_m: &b }), &valid, dt, &params).is_none());
    }

    #[test]
    fn a_wrong_orientation_shows_in_the_residual_and_bad_input_gives_none() {
        let centres = [(Vector3::new(0.0, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.2)); 2];
        let dt = 0.01;
        let mut c = chain(1000, dt, &centres, &[Vector3::zeros(); 3], [0.0; MOVING_TERMS]);
        let good = fit(&c, dt).residual_rms_m_s2;
        // Turn sensor 1's orientations by 20° about a changing axis: the equations no longer hold.
        for (k, q) in c.q[1].iter_mut().enumerate() {
            *q *= UnitQuaternion::from_scaled_axis(Vector3::new((k as f64 * 0.01).sin(), 0.5, 0.0).normalize() * 0.35);
        }
        assert!(fit(&c, dt).residual_rms_m_s2 > 20.0 * good.max(1e-3));
        let s = SensorOnGrid { q_earth_sensor: &c.q[0], gyr_rad_s: &c.gyr[0], acc_m_s2: &c.acc[0] };
        assert!(fit_chain(&[s], None, &vec![true; 1000], dt, &JointCentreParams::default()).is_none());
        assert!(fit_chain(&[s, s], None, &vec![false; 1000], dt, &JointCentreParams::default()).is_none());
    }
}
