//! The body solver: from each sensor's orientation track to both arms' poses at a fixed output
//! rate. At every output instant each sensor's orientation is interpolated (slerp between the two
//! samples around the instant), turned into its segment's orientation by the calibration, and the
//! segments give the wrist position and the joint angles. Gaps from lost samples are bridged by
//! the same slerp and flagged; a gap longer than the limit is not bridged (the instant is left out,
//! never written as NaN). Instants near clipped readings are flagged too.

use nalgebra::UnitQuaternion;

use super::calibration::Calibration;
use super::joint_angles::joint_angles;
use super::model::ArmModel;
use super::segment::{Link, Segment, Side};
use super::wrist::ArmGeometry;
use crate::session::arms_csv::ArmRow;

/// A bridged gap: a sensor's two samples around the instant are further apart than
/// `gap_factor` × its median sample interval.
pub const FLAG_GAP_BRIDGED: u32 = 1;
/// A sensor of the arm gave a reading at full scale within `saturation_hold_s` before the instant.
pub const FLAG_SATURATED: u32 = 2;

/// The body solver's settings.
#[derive(Clone, Copy, Debug)]
pub struct BodySolverParams {
    /// Output rate [Hz].
    pub rate_hz: f64,
    /// An interval between samples longer than this many median sample intervals is a gap.
    pub gap_factor: f64,
    /// Gaps longer than this are not bridged [s].
    pub max_bridge_s: f64,
    /// How long after a clipped reading the instants stay flagged: the attitude estimate needs
    /// that long to recover from the rotation the clipped gyroscope missed [s].
    pub saturation_hold_s: f64,
}

impl Default for BodySolverParams {
    fn default() -> Self {
        BodySolverParams { rate_hz: 100.0, gap_factor: 1.5, max_bridge_s: 0.5, saturation_hold_s: 1.0 }
    }
}

/// One sensor's orientation estimates over time.
#[derive(Clone, Copy, Debug)]
pub struct SensorTrack<'a> {
    pub segment: Segment,
    pub t_us: &'a [i64],
    pub q_earth_sensor: &'a [UnitQuaternion<f64>],
    /// Whether each sample had a reading at full scale (empty: none had).
    pub saturated: &'a [bool],
}

/// A track with what the solver derives from it once.
struct Prepared<'a> {
    track: SensorTrack<'a>,
    gap_us: i64,
    /// The time of the last saturated sample at or before each index (i64::MIN if none).
    last_saturated_us: Vec<i64>,
    cursor: usize,
}

impl<'a> Prepared<'a> {
    fn new(track: SensorTrack<'a>, gap_factor: f64) -> Self {
        let mut dts: Vec<i64> = track.t_us.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0).collect();
        dts.sort_unstable();
        let median = dts.get(dts.len() / 2).copied().unwrap_or(i64::MAX / 4);
        let mut last = i64::MIN;
        let last_saturated_us = (0..track.t_us.len())
            .map(|i| {
                if track.saturated.get(i).copied().unwrap_or(false) {
                    last = track.t_us[i];
                }
                last
            })
            .collect();
        Prepared { track, gap_us: (median as f64 * gap_factor) as i64, last_saturated_us, cursor: 0 }
    }

    /// The orientation at `t_us` and this sensor's flags, or `None` outside the track or in a
    /// gap too long to bridge. Instants must come in increasing order.
    fn at(&mut self, t_us: i64, max_bridge_us: i64, hold_us: i64) -> Option<(UnitQuaternion<f64>, u32)> {
        let t = self.track.t_us;
        if t.is_empty() || t_us < t[0] || t_us > *t.last().unwrap() {
            return None;
        }
        while self.cursor + 1 < t.len() && t[self.cursor + 1] <= t_us {
            self.cursor += 1;
        }
        let i = self.cursor;
        let q = &self.track.q_earth_sensor;
        let mut flags = 0;
        if t_us.saturating_sub(self.last_saturated_us[i]) <= hold_us {
            flags |= FLAG_SATURATED;
        }
        if t[i] == t_us || i + 1 == t.len() {
            return Some((q[i], flags));
        }
        let span = t[i + 1] - t[i];
        if span > max_bridge_us {
            return None;
        }
        if span > self.gap_us {
            flags |= FLAG_GAP_BRIDGED;
        }
        let frac = (t_us - t[i]) as f64 / span as f64;
        Some((slerp_shortest(&q[i], &q[i + 1], frac), flags))
    }
}

/// Slerp along the shorter way (q and −q are the same rotation).
pub fn slerp_shortest(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, frac: f64) -> UnitQuaternion<f64> {
    let b = if a.coords.dot(&b.coords) < 0.0 { UnitQuaternion::new_unchecked(-b.into_inner()) } else { *b };
    a.try_slerp(&b, frac, 1e-12).unwrap_or_else(|| a.nlerp(&b, frac))
}

/// One arm at one instant from its four segments' earth orientations (torso, upper arm, forearm,
/// hand, each already through the calibration): the wrist position and the joint angles in the
/// torso frame, in SPEC's model. The batch solver and the live pipeline's online solver both use it.
pub fn arm_row(arm: &ArmModel, t_us: i64, q_earth_segment: &[UnitQuaternion<f64>; 4], flags: u32) -> ArmRow {
    arm_row_with(arm, &ArmGeometry::spec(arm), t_us, q_earth_segment, flags)
}

/// [`arm_row`] with the arm's geometry given (e.g. learnt by the functional calibration).
pub fn arm_row_with(arm: &ArmModel, geometry: &ArmGeometry, t_us: i64, q_earth_segment: &[UnitQuaternion<f64>; 4], flags: u32) -> ArmRow {
    let q_e_torso_inv = q_earth_segment[0].inverse();
    let (q_ua, q_fa, q_ha) =
        (q_e_torso_inv * q_earth_segment[1], q_e_torso_inv * q_earth_segment[2], q_e_torso_inv * q_earth_segment[3]);
    let w = geometry.wrist_torso_m(arm.side, &q_ua, &q_fa);
    ArmRow { t_us, side: arm.side, wrist_torso_m: [w.x, w.y, w.z], q_rad: joint_angles(&q_ua, &q_fa, &q_ha), flags }
}

/// The solver's constant parts: the subject's arms, the calibration, and each arm's geometry
/// where it is not SPEC's (`with_geometry`).
pub struct BodySolver {
    pub arms: Vec<ArmModel>,
    pub calibration: Calibration,
    pub params: BodySolverParams,
    pub geometry: Vec<(Side, ArmGeometry)>,
}

impl BodySolver {
    pub fn new(arms: Vec<ArmModel>, calibration: Calibration, params: BodySolverParams) -> Self {
        BodySolver { arms, calibration, params, geometry: Vec::new() }
    }

    /// The solver with these arms' geometries in place of SPEC's.
    pub fn with_geometry(mut self, geometry: Vec<(Side, ArmGeometry)>) -> Self {
        self.geometry = geometry;
        self
    }

    fn geometry_of(&self, arm: &ArmModel) -> ArmGeometry {
        self.geometry.iter().find(|(s, _)| *s == arm.side).map(|(_, g)| *g).unwrap_or_else(|| ArmGeometry::spec(arm))
    }

    /// The sides that can be solved: an arm model, and a track and a mounting for the torso and
    /// for each of the arm's three segments.
    fn solvable(&self, tracks: &[SensorTrack]) -> Vec<(ArmModel, [usize; 4])> {
        let find = |seg: Segment| -> Option<usize> {
            self.calibration.mounting(seg)?;
            tracks.iter().position(|t| t.segment == seg)
        };
        self.arms
            .iter()
            .filter_map(|arm| {
                let idx = [
                    find(Segment::Torso)?,
                    find(Segment::Arm(arm.side, Link::UpperArm))?,
                    find(Segment::Arm(arm.side, Link::Forearm))?,
                    find(Segment::Arm(arm.side, Link::Hand))?,
                ];
                Some((*arm, idx))
            })
            .collect()
    }

    /// Solves every output instant in [start_us, end_us], in time order and left before right.
    pub fn solve(&self, tracks: &[SensorTrack], start_us: i64, end_us: i64) -> Vec<ArmRow> {
        let mut sides = self.solvable(tracks);
        sides.sort_by_key(|(a, _)| a.side);
        let mut prepared: Vec<Prepared> = tracks.iter().map(|t| Prepared::new(*t, self.params.gap_factor)).collect();
        let period_us = (1e6 / self.params.rate_hz).round() as i64;
        let max_bridge_us = (self.params.max_bridge_s * 1e6) as i64;
        let hold_us = (self.params.saturation_hold_s * 1e6) as i64;
        let geometry: Vec<ArmGeometry> = sides.iter().map(|(arm, _)| self.geometry_of(arm)).collect();
        let mut out = Vec::new();
        let mut t_us = start_us;
        while t_us <= end_us {
            let mut cache: Vec<Option<Option<(UnitQuaternion<f64>, u32)>>> = vec![None; prepared.len()];
            for ((arm, idx), geometry) in sides.iter().zip(&geometry) {
                let mut q_seg = [UnitQuaternion::identity(); 4];
                let mut flags = 0;
                let mut ok = true;
                for (k, &ti) in idx.iter().enumerate() {
                    let v = *cache[ti].get_or_insert_with(|| prepared[ti].at(t_us, max_bridge_us, hold_us));
                    let Some((q_es, f)) = v else {
                        ok = false;
                        break;
                    };
                    flags |= f;
                    q_seg[k] = self.calibration.q_earth_segment(tracks[ti].segment, &q_es).expect("mounting checked");
                }
                if !ok {
                    continue;
                }
                out.push(arm_row_with(arm, geometry, t_us, &q_seg, flags));
            }
            t_us += period_us;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::calibration::Calibration;
    use nalgebra::Vector3;

    fn arm(side: Side) -> ArmModel {
        ArmModel { side, upperarm_length_m: 0.3, forearm_length_m: 0.25, hand_length_m: 0.18, shoulder_width_m: 0.38 }
    }

    /// Tracks of the left arm moving θ4 = t (rad, t in s) from a torso facing ψ, with mountings.
    fn scene(lost: &[usize]) -> (Calibration, Vec<Vec<i64>>, Vec<Vec<UnitQuaternion<f64>>>, Vec<Segment>) {
        let m = arm(Side::Left);
        let psi = 0.8;
        let q_et = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi);
        let segs: Vec<Segment> = [Segment::Torso].into_iter().chain(Link::ALL.iter().map(|l| Segment::Arm(Side::Left, *l))).collect();
        let x: Vec<_> = (0..4).map(|k| UnitQuaternion::from_euler_angles(0.3 * k as f64, 1.0 - k as f64, 0.5)).collect();
        let cal = Calibration { heading_rad: psi, mountings: segs.iter().copied().zip(x.iter().copied()).collect(), residuals: vec![] };
        let mut ts = vec![Vec::new(); 4];
        let mut qs = vec![Vec::new(); 4];
        for i in 0..=100 {
            let t_us = i as i64 * 10_000;
            let mut q = [0.0; 7];
            q[3] = t_us as f64 * 1e-6;
            for (k, seg) in segs.iter().enumerate() {
                if k == 2 && lost.contains(&i) {
                    continue;
                }
                let q_ts = match seg {
                    Segment::Torso => UnitQuaternion::identity(),
                    Segment::Arm(_, l) => m.q_torso_segment(*l, &q),
                };
                ts[k].push(t_us);
                qs[k].push(q_et * q_ts * x[k]);
            }
        }
        (cal, ts, qs, segs)
    }

    #[test]
    fn solves_a_known_motion_and_flags_bridged_gaps() {
        let lost: Vec<usize> = (40..45).collect();
        let (cal, ts, qs, segs) = scene(&lost);
        let tracks: Vec<SensorTrack> = (0..4).map(|k| SensorTrack { segment: segs[k], t_us: &ts[k], q_earth_sensor: &qs[k], saturated: &[] }).collect();
        let solver = BodySolver::new(vec![arm(Side::Left)], cal, BodySolverParams { rate_hz: 200.0, ..Default::default() });
        let rows = solver.solve(&tracks, 0, 1_000_000);
        assert_eq!(rows.len(), 201);
        for r in &rows {
            let theta4 = r.t_us as f64 * 1e-6;
            let mut q = [0.0; 7];
            q[3] = theta4;
            // Slerp across a gap of a rotation about one axis at constant rate is exact.
            let w = arm(Side::Left).wrist_torso_m(&q);
            assert!((Vector3::from(r.wrist_torso_m) - w).norm() < 1e-9, "t {}", r.t_us);
            assert!((r.q_rad[3] - theta4).abs() < 1e-9);
            let in_gap = r.t_us > 390_000 && r.t_us < 450_000;
            assert_eq!(r.flags & FLAG_GAP_BRIDGED != 0, in_gap, "t {}", r.t_us);
        }
    }

    #[test]
    fn long_gaps_are_left_out_and_saturation_is_flagged() {
        let lost: Vec<usize> = (20..80).collect();
        let (cal, ts, qs, segs) = scene(&lost);
        let mut sat = vec![false; ts[1].len()];
        sat[90] = true;
        let tracks: Vec<SensorTrack> = (0..4)
            .map(|k| SensorTrack { segment: segs[k], t_us: &ts[k], q_earth_sensor: &qs[k], saturated: if k == 1 { &sat } else { &[] } })
            .collect();
        let params = BodySolverParams { saturation_hold_s: 0.05, ..Default::default() };
        let rows = BodySolver::new(vec![arm(Side::Left), arm(Side::Right)], cal, params).solve(&tracks, 0, 1_000_000);
        // The right arm has no sensors; the 0.61 s gap is not bridged.
        assert!(rows.iter().all(|r| r.side == Side::Left));
        assert!(!rows.iter().any(|r| r.t_us > 190_000 && r.t_us < 800_000));
        let flagged: Vec<i64> = rows.iter().filter(|r| r.flags & FLAG_SATURATED != 0).map(|r| r.t_us).collect();
        assert_eq!(flagged, vec![900_000, 910_000, 920_000, 930_000, 940_000, 950_000]);
    }
}
