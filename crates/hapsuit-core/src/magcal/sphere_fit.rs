//! The hard-iron offset from a whole recording at once (offline, ours): the least-squares sphere
//! through every magnetometer reading, ‖m − c‖² = R_B² (the sphere of the paper's eq. (10)),
//! solved in one step instead of recursively, so the first sample already has the offset the
//! whole session teaches.
//!
//! In coordinates centred on the readings' mean m̄ (u = m − m̄, c' = c − m̄) the sphere is linear
//! in (c', d), d = R_B² − ‖c'‖²: 2u·c' + d = ‖u‖². Readings far off the fitted sphere (a sensor
//! near iron for a moment) are dropped and the fit is redone.
//!
//! How much of the sphere the readings cover is the eigenvalues of their scatter over R_B² (1/3
//! each for a whole sphere), each occupied cell of a grid of `coverage_cell` × R_B counted once:
//! the coverage, not the time spent at each direction. (Weighted by time, a torso that turned
//! round in the warm-up and faced forward for the rest of a session covered too little of its
//! circle to be trusted, and the online calibration, started from nothing, left its heading
//! 10–60° off through the poses on the MuJoCo subjects; the fit itself was right to 0.2 µT.)
//! A sensor that turned about one axis only (a torso turning
//! round, which never tips over) leaves one eigenvalue near 0: its readings lie on a circle, whose
//! centre fixes the offset across that axis u but not along it. A weak prior (weight `ridge` of
//! the data's) then holds the offset's component along u to 0. That error does not turn the
//! heading: the sensor's u kept to one direction v in the earth frame, so an offset error δ along
//! u adds the constant δ·v to the field there, which changes its dip, not its horizontal
//! direction. So the fit is trusted when the readings span two dimensions (the middle eigenvalue
//! ≥ `min_spread`) and, where they span three, when the radius is a geomagnetic field's;
//! otherwise the caller keeps the method's online calibration.

use std::collections::HashMap;

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// The fit's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereFitParams {
    /// Readings whose distance from the centre differs from R_B by more than this many RMS
    /// residuals (and at least 2 % of R_B) are dropped in the refit. Default 3.
    pub outlier_rms: f64,
    /// Smallest spread of the readings over the sphere (module docs) that counts as turned.
    /// Default 0.02: some tens of degrees.
    pub min_spread: f64,
    /// Weight of the prior holding the offset to 0 along directions the readings do not span,
    /// relative to the data's mean weight per direction. Default 1e-3: it acts where the spread
    /// is below about that, and moves a well-turned sensor's offset by a few tenths of a µT.
    pub ridge: f64,
    /// The range of field strengths R_B a trusted fit may give [µT]: the geomagnetic field's,
    /// 22–67 µT, as the online calibrations use.
    pub field_min_ut: f64,
    pub field_max_ut: f64,
    /// The grid's cell for the coverage, relative to R_B. Default 0.05 (2–3 µT, ten times the
    /// readings' noise: a sensor held still occupies a few cells).
    pub coverage_cell: f64,
}

impl SphereFitParams {
    pub const DEFAULT: Self = Self { outlier_rms: 3.0, min_spread: 0.02, ridge: 1e-3, field_min_ut: 22.0, field_max_ut: 67.0, coverage_cell: 0.05 };
}

impl Default for SphereFitParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A fitted sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereFit {
    /// The hard-iron offset c [µT], sensor frame.
    pub offset_ut: Vector3<f64>,
    /// The field strength R_B [µT].
    pub field_strength_ut: f64,
    /// RMS of ‖m − c‖ − R_B over the readings kept [µT].
    pub rms_ut: f64,
    /// The readings kept, and all of them.
    pub used: usize,
    pub total: usize,
    /// The readings' spread over the sphere: the smallest and the middle eigenvalue (module docs).
    pub spread: f64,
    pub spread_middle: f64,
    /// Spread and field strength are within the limits: the offset can be used.
    pub trusted: bool,
}

/// One least-squares solve over the readings `keep` selects, with the prior of `ridge` holding
/// c to 0; `None` when they are too few or do not define a sphere.
fn solve(mag_ut: &[Vector3<f64>], keep: &[bool], ridge: f64) -> Option<(Vector3<f64>, f64)> {
    let n = keep.iter().filter(|k| **k).count();
    if n < 10 {
        return None;
    }
    let mean = mag_ut.iter().zip(keep).filter(|(_, k)| **k).map(|(m, _)| m).sum::<Vector3<f64>>() / n as f64;
    let (mut a, mut b) = (Matrix4::zeros(), Vector4::zeros());
    for (m, _) in mag_ut.iter().zip(keep).filter(|(_, k)| **k) {
        let u = m - mean;
        let h = Vector4::new(2.0 * u.x, 2.0 * u.y, 2.0 * u.z, 1.0);
        a += h * h.transpose();
        b += h * u.norm_squared();
    }
    // λ‖c' + m̄‖² added: λ(c' + m̄) in the gradient, with λ a fraction of A's mean diagonal on c.
    let lambda = ridge * (a[(0, 0)] + a[(1, 1)] + a[(2, 2)]) / 3.0;
    for i in 0..3 {
        a[(i, i)] += lambda;
        b[i] -= lambda * mean[i];
    }
    let x = a.cholesky()?.solve(&b);
    let c = Vector3::new(x[0], x[1], x[2]);
    let r2 = x[3] + c.norm_squared();
    (r2 > 0.0).then(|| (c + mean, r2.sqrt()))
}

/// The scatter of the readings `keep` selects, one point per occupied cell of the grid of `cell`
/// [µT] (the mean of the cell's readings), about the points' mean.
fn coverage(mag_ut: &[Vector3<f64>], keep: &[bool], cell: f64) -> Matrix3<f64> {
    let mut cells: HashMap<[i64; 3], (Vector3<f64>, usize)> = HashMap::new();
    for (m, _) in mag_ut.iter().zip(keep).filter(|(_, k)| **k) {
        let key = [0, 1, 2].map(|i| (m[i] / cell).floor() as i64);
        let e = cells.entry(key).or_insert((Vector3::zeros(), 0));
        e.0 += m;
        e.1 += 1;
    }
    let points: Vec<Vector3<f64>> = cells.values().map(|(s, n)| s / *n as f64).collect();
    let mean = points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64;
    points.iter().fold(Matrix3::zeros(), |s, p| s + (p - mean) * (p - mean).transpose()) / points.len().max(1) as f64
}

/// The sphere through `mag_ut` [µT] (module docs); `None` with fewer than 10 readings or
/// readings that do not define a sphere.
pub fn fit_sphere(mag_ut: &[Vector3<f64>], params: &SphereFitParams) -> Option<SphereFit> {
    let mut keep = vec![true; mag_ut.len()];
    let (mut c, mut r) = solve(mag_ut, &keep, params.ridge)?;
    let residual = |c: &Vector3<f64>, r: f64, m: &Vector3<f64>| (m - c).norm() - r;
    let rms = |c: &Vector3<f64>, r: f64, keep: &[bool]| {
        let (s, n) = mag_ut.iter().zip(keep).filter(|(_, k)| **k).fold((0.0, 0usize), |(s, n), (m, _)| (s + residual(c, r, m).powi(2), n + 1));
        (s / n.max(1) as f64).sqrt()
    };
    for _ in 0..2 {
        let limit = (params.outlier_rms * rms(&c, r, &keep)).max(0.02 * r);
        for (k, m) in keep.iter_mut().zip(mag_ut) {
            *k = residual(&c, r, m).abs() <= limit;
        }
        (c, r) = solve(mag_ut, &keep, params.ridge)?;
    }
    let used = keep.iter().filter(|k| **k).count();
    let mut e = coverage(mag_ut, &keep, params.coverage_cell * r).symmetric_eigenvalues() / (r * r);
    e.as_mut_slice().sort_by(f64::total_cmp);
    let (spread, spread_middle) = (e[0], e[1]);
    let trusted = spread_middle >= params.min_spread && (spread < params.min_spread || (params.field_min_ut..=params.field_max_ut).contains(&r));
    Some(SphereFit { offset_ut: c, field_strength_ut: r, rms_ut: rms(&c, r, &keep), used, total: mag_ut.len(), spread, spread_middle, trusted })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// Readings of a 48 µT field plus `offset` while a sensor turns about `axes` (rad/s, a
    /// wandering rate), with ±0.3 µT pseudo-noise.
    fn readings(offset: Vector3<f64>, rate: impl Fn(f64) -> Vector3<f64>, seconds: f64) -> Vec<Vector3<f64>> {
        let b_earth = Vector3::new(21.0, 0.0, -43.2);
        let mut q = UnitQuaternion::identity();
        let mut seed: u64 = 99;
        let mut noise = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6
        };
        (0..(seconds * 100.0) as usize)
            .map(|i| {
                q *= UnitQuaternion::from_scaled_axis(rate(i as f64 * 0.01) * 0.01);
                q.inverse() * b_earth + offset + Vector3::new(noise(), noise(), noise())
            })
            .collect()
    }

    #[test]
    fn finds_the_offset_of_a_sensor_turned_about_all_axes_despite_a_disturbance() {
        let offset = Vector3::new(-35.0, 12.0, 41.0);
        let mut m = readings(offset, |t| Vector3::new(2.0 * (0.7 * t).sin(), 1.5 * (0.3 * t).cos(), 1.0), 40.0);
        // Two seconds beside a steel table: 30 µT more along x.
        for r in &mut m[1000..1200] {
            r.x += 30.0;
        }
        let fit = fit_sphere(&m, &SphereFitParams::default()).unwrap();
        assert!((fit.offset_ut - offset).norm() < 0.2, "{}", fit.offset_ut - offset);
        assert!((fit.field_strength_ut - 48.05).abs() < 0.2, "{}", fit.field_strength_ut);
        assert!(fit.trusted && fit.spread > 0.1, "{fit:?}");
        assert!(fit.used < fit.total - 150 && fit.rms_ut < 0.3, "{fit:?}");
    }

    #[test]
    fn a_sensor_turned_about_one_axis_gets_the_offset_across_it_and_a_sensor_that_kept_still_none() {
        // Turning about z only: the readings lie on a circle; the offset across z is found, along
        // z the prior holds it to 0, and the fit is trusted (the error is in the field's dip).
        let offset = Vector3::new(10.0, 5.0, -20.0);
        let m = readings(offset, |_| Vector3::new(0.0, 0.0, 1.0), 30.0);
        let fit = fit_sphere(&m, &SphereFitParams::default()).unwrap();
        assert!(fit.trusted && fit.spread < 0.01 && fit.spread_middle > 0.05, "{fit:?}");
        // Along z the readings' noise alone would place the centre anywhere (100 µT away without
        // the prior); held towards 0, it stays within the offset's own size.
        assert!((fit.offset_ut.xy() - offset.xy()).norm() < 0.3 && fit.offset_ut.z.abs() < 15.0, "{}", fit.offset_ut);
        // Hardly turning: not trusted.
        let still = readings(offset, |t| Vector3::new(0.02 * t.sin(), 0.0, 0.01), 30.0);
        assert!(fit_sphere(&still, &SphereFitParams::default()).is_none_or(|f| !f.trusted));
        assert!(fit_sphere(&m[..5], &SphereFitParams::default()).is_none());
    }

    #[test]
    fn a_sensor_that_turned_round_once_and_then_kept_still_is_trusted_by_its_coverage() {
        // 6 s turning about z (a trunk turn in a warm-up), then 90 s facing one way: weighted by
        // time the readings hardly leave one point, but they covered the circle once.
        let offset = Vector3::new(-6.0, -23.0, 20.0);
        let mut m = readings(offset, |t| Vector3::new(0.02 * t.sin(), 0.0, if t < 6.0 { 1.2 } else { 0.0 }), 96.0);
        let fit = fit_sphere(&m, &SphereFitParams::default()).unwrap();
        assert!(fit.trusted && fit.spread_middle > 0.05, "{fit:?}");
        assert!((fit.offset_ut.xy() - offset.xy()).norm() < 0.5, "{}", fit.offset_ut);
        // The same 96 s without the turn: not trusted.
        m = readings(offset, |t| Vector3::new(0.02 * t.sin(), 0.0, 0.0), 96.0);
        assert!(fit_sphere(&m, &SphereFitParams::default()).is_none_or(|f| !f.trusted));
    }
}
