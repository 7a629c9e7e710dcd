//! Accuracy of a processed session against a reference (`truth.csv`, or any `arms.csv`): the
//! reference is interpolated linearly to each estimated instant (angles the short way round);
//! per arm the wrist error's RMS, 95th percentile and maximum, and per joint the RMSE, leaving
//! out instants where the reference has |θ2| > 80° (θ1 and θ3 are not unique there, SPEC.md).

use super::joint_angles::wrap_pi;
use super::segment::Side;
use crate::session::arms_csv::ArmRow;

/// |θ2| beyond which joint angles are not compared [rad].
pub const THETA2_LIMIT_RAD: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// One arm's figures.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmAccuracy {
    pub side: Side,
    /// Instants compared.
    pub samples: usize,
    pub wrist_rms_m: f64,
    pub wrist_p95_m: f64,
    pub wrist_max_m: f64,
    /// RMSE of θ1..θ7 [rad] over the instants with |θ2_ref| ≤ 80°.
    pub joint_rmse_rad: [f64; 7],
    pub joint_samples: usize,
    /// Per compared instant: t_us, then the reference and estimated wrist [m].
    pub trace: Vec<(i64, [f64; 3], [f64; 3])>,
}

/// The summary of an error series (any unit): RMS, median, 95th percentile and maximum; the
/// percentiles by nearest rank, the sorted value at index round(q·(n − 1)).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    pub samples: usize,
    pub rms: f64,
    pub median: f64,
    pub p95: f64,
    pub max: f64,
}

/// [`ErrorStats`] of `errors`, None when there are none.
pub fn error_stats(errors: &[f64]) -> Option<ErrorStats> {
    let n = errors.len();
    if n == 0 {
        return None;
    }
    let mut sorted = errors.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = |q: f64| sorted[((q * (n - 1) as f64).round() as usize).min(n - 1)];
    Some(ErrorStats {
        samples: n,
        rms: (errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt(),
        median: rank(0.5),
        p95: rank(0.95),
        max: sorted[n - 1],
    })
}

/// The reference row interpolated to `t_us` from the rows of one side sorted by time.
fn interpolate(reference: &[ArmRow], t_us: i64) -> Option<ArmRow> {
    let i = reference.partition_point(|r| r.t_us <= t_us);
    if i == 0 {
        return None;
    }
    let a = &reference[i - 1];
    if a.t_us == t_us {
        return Some(*a);
    }
    let b = reference.get(i)?;
    let u = (t_us - a.t_us) as f64 / (b.t_us - a.t_us) as f64;
    let mut out = *a;
    out.t_us = t_us;
    for k in 0..3 {
        out.wrist_torso_m[k] = a.wrist_torso_m[k] + u * (b.wrist_torso_m[k] - a.wrist_torso_m[k]);
    }
    for k in 0..7 {
        out.q_rad[k] = wrap_pi(a.q_rad[k] + u * wrap_pi(b.q_rad[k] - a.q_rad[k]));
    }
    Some(out)
}

/// Compares `estimate` with `reference` over [start_us, end_us], per side present in both.
pub fn compare(estimate: &[ArmRow], reference: &[ArmRow], start_us: i64, end_us: i64) -> Vec<ArmAccuracy> {
    let mut out = Vec::new();
    for side in Side::BOTH {
        let mut refs: Vec<ArmRow> = reference.iter().filter(|r| r.side == side).copied().collect();
        refs.sort_by_key(|r| r.t_us);
        let mut errs = Vec::new();
        let mut sq = [0.0; 7];
        let mut n_joint = 0;
        let mut trace = Vec::new();
        for e in estimate.iter().filter(|e| e.side == side && e.t_us >= start_us && e.t_us <= end_us) {
            let Some(r) = interpolate(&refs, e.t_us) else { continue };
            let d: f64 = (0..3).map(|k| (e.wrist_torso_m[k] - r.wrist_torso_m[k]).powi(2)).sum::<f64>().sqrt();
            errs.push(d);
            trace.push((e.t_us, r.wrist_torso_m, e.wrist_torso_m));
            if r.q_rad[1].abs() <= THETA2_LIMIT_RAD {
                n_joint += 1;
                for k in 0..7 {
                    sq[k] += wrap_pi(e.q_rad[k] - r.q_rad[k]).powi(2);
                }
            }
        }
        let Some(stats) = error_stats(&errs) else { continue };
        out.push(ArmAccuracy {
            side,
            samples: stats.samples,
            wrist_rms_m: stats.rms,
            wrist_p95_m: stats.p95,
            wrist_max_m: stats.max,
            joint_rmse_rad: sq.map(|s| if n_joint > 0 { (s / n_joint as f64).sqrt() } else { f64::NAN }),
            joint_samples: n_joint,
            trace,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t_us: i64, x: f64, q2: f64) -> ArmRow {
        ArmRow { t_us, side: Side::Left, wrist_torso_m: [x, 0.0, 0.0], q_rad: [3.1, q2, 0.0, 0.0, 0.0, 0.0, 0.0], flags: 0 }
    }

    #[test]
    fn interpolates_the_reference_and_leaves_out_singular_instants() {
        let reference = vec![row(0, 0.0, 0.0), row(20, 0.2, 0.0), row(40, 0.2, 1.5)];
        let mut e1 = row(10, 0.1, 0.0);
        e1.q_rad[0] = -3.1; // 0.083 rad the short way round from 3.1
        let e2 = row(20, 0.23, 0.0);
        let e3 = row(40, 0.2, 0.0);
        let a = &compare(&[e1, e2, e3], &reference, 0, 100)[0];
        assert_eq!(a.samples, 3);
        assert!((a.wrist_max_m - 0.03).abs() < 1e-12);
        assert!((a.wrist_rms_m - (0.03f64.powi(2) / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(a.joint_samples, 2);
        let d = 2.0 * std::f64::consts::PI - 6.2;
        assert!((a.joint_rmse_rad[0] - (d * d / 2.0).sqrt()).abs() < 1e-9);
        assert!(compare(&[e1], &reference, 50, 100).is_empty());
    }

    #[test]
    fn error_stats_by_nearest_rank() {
        assert_eq!(error_stats(&[]), None);
        // 21 values 0..20 shuffled: ranks 10 and 19 (round(0.95·20) = 19).
        let errs: Vec<f64> = (0..21).map(|i| ((i * 8) % 21) as f64).collect();
        let s = error_stats(&errs).unwrap();
        assert_eq!((s.samples, s.median, s.p95, s.max), (21, 10.0, 19.0, 20.0));
        assert!((s.rms - (errs.iter().map(|e| e * e).sum::<f64>() / 21.0).sqrt()).abs() < 1e-12);
        let one = error_stats(&[3.0]).unwrap();
        assert_eq!((one.median, one.p95, one.max, one.rms), (3.0, 3.0, 3.0, 3.0));
    }
}
