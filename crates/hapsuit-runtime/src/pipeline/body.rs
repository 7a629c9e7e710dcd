//! The online body solver: both arms at one output instant from each sensor's newest estimates.
//! A sensor's orientation at the instant is the slerp between its two newest estimates when the
//! instant lies between them, else its newest (never extrapolated); through the calibration it
//! becomes its segment's, and the core's [`arm_row`] gives the wrist and the joint angles (the
//! same code as the batch [`hapsuit_core::arm::BodySolver`]).

use hapsuit_core::arm::segment::Link;
use hapsuit_core::arm::{arm_row, slerp_shortest, ArmModel, Calibration, Segment, Side};
use hapsuit_core::session::arms_csv::ArmRow;
use nalgebra::UnitQuaternion;

use super::sensor::SensorFilter;

/// A sensor's orientation at `t_us`, or `None` before its first estimate.
pub fn orientation_at(sensor: &SensorFilter, t_us: i64) -> Option<UnitQuaternion<f64>> {
    let newest = sensor.newest?;
    match sensor.previous {
        Some(prev) if prev.t_us <= t_us && t_us < newest.t_us => {
            let frac = (t_us - prev.t_us) as f64 / (newest.t_us - prev.t_us) as f64;
            Some(slerp_shortest(&prev.q_earth_sensor, &newest.q_earth_sensor, frac))
        }
        _ => Some(newest.q_earth_sensor),
    }
}

/// The four segments of one side's arm chain, torso first.
pub fn chain(side: Side) -> [Segment; 4] {
    [Segment::Torso, Segment::Arm(side, Link::UpperArm), Segment::Arm(side, Link::Forearm), Segment::Arm(side, Link::Hand)]
}

/// One arm at `t_us` from the sensors (indexed as [`Segment::ALL`]), or `None` when a sensor of
/// its chain has no estimate or no mounting.
pub fn solve_arm(arm: &ArmModel, calibration: &Calibration, sensors: &[SensorFilter; 7], t_us: i64) -> Option<ArmRow> {
    let mut q_seg = [UnitQuaternion::identity(); 4];
    for (k, seg) in chain(arm.side).into_iter().enumerate() {
        let q_es = orientation_at(&sensors[seg.index()], t_us)?;
        q_seg[k] = calibration.q_earth_segment(seg, &q_es)?;
    }
    Some(arm_row(arm, t_us, &q_seg, 0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use hapsuit_core::arm::BodySolverParams;
    use hapsuit_core::arm::{BodySolver, SensorTrack};
    use hapsuit_core::orientation::{build, Method, Params};
    use crate::pipeline::calibrate::LiveCalibrationParams;
    use hapsuit_proto::ImuSample;
    use nalgebra::Vector3;

    fn arm() -> ArmModel {
        ArmModel { side: Side::Left, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 }
    }

    /// The online solve of an instant between two estimates equals the batch solver's.
    #[test]
    fn agrees_with_the_batch_solver() {
        let mut sensors: [SensorFilter; 7] =
            std::array::from_fn(|_| SensorFilter::new(build(Method::Hapsuit, &Params::new()).unwrap(), &LiveCalibrationParams::still_default()));
        let segs = chain(Side::Left);
        let cal = Calibration {
            heading_rad: 0.3,
            mountings: segs.iter().enumerate().map(|(k, s)| (*s, UnitQuaternion::from_euler_angles(0.1 * k as f64, 0.2, -0.3))).collect(),
            residuals: vec![],
        };
        let mut ts: Vec<Vec<i64>> = vec![Vec::new(); 4];
        let mut qs: Vec<Vec<UnitQuaternion<f64>>> = vec![Vec::new(); 4];
        for i in 0..6u64 {
            for (k, seg) in segs.iter().enumerate() {
                let s = &mut sensors[seg.index()];
                let w = [0.4 * k as f64, -0.7, 1.1 + k as f64];
                let sample = ImuSample { t_us: 10_000 * (i + 1), gyr_rad_s: w, acc_m_s2: [0.1, 0.2, 9.8], mag_ut: None, temp_c: 0.0, mag_overflow: false };
                let t_host = 7_000 + 10_000 * i as i64 + k as i64 * 100;
                assert!(s.feed(&sample, t_host));
                ts[k].push(t_host);
                qs[k].push(s.newest.unwrap().q_earth_sensor);
            }
        }
        let t_us = 7_000 + 45_000;
        let online = solve_arm(&arm(), &cal, &sensors, t_us).unwrap();
        let tracks: Vec<SensorTrack> =
            (0..4).map(|k| SensorTrack { segment: segs[k], t_us: &ts[k], q_earth_sensor: &qs[k], saturated: &[] }).collect();
        let batch = BodySolver::new(vec![arm()], cal.clone(), BodySolverParams::default()).solve(&tracks, t_us, t_us);
        assert_eq!(batch.len(), 1);
        for i in 0..7 {
            assert!((online.q_rad[i] - batch[0].q_rad[i]).abs() < 1e-12);
        }
        assert!((Vector3::from(online.wrist_torso_m) - Vector3::from(batch[0].wrist_torso_m)).norm() < 1e-12);
        // Past the newest estimate: the newest, not an extrapolation.
        let late = orientation_at(&sensors[0], 1_000_000).unwrap();
        assert_eq!(late, sensors[0].newest.unwrap().q_earth_sensor);
        // No mounting for the right arm.
        let right = ArmModel { side: Side::Right, ..arm() };
        assert!(solve_arm(&right, &cal, &sensors, t_us).is_none());
    }
}
