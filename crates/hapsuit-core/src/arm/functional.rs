//! The functional calibration of the arm's geometry: each segment's vector between its joint
//! centres, learnt from the warm-up's motion (every arm joint moves), instead of SPEC's straight
//! segments of the subject's stated lengths on the three-pose mountings.
//!
//! Per arm, the chain torso – upper arm – forearm – hand is fitted at once (`joint_centre`, Seel et
//! al. 2014's joint positions from accelerations, with the estimated orientations): the shoulder,
//! elbow and wrist centres in the sensors' frames. The upper arm's vector is then elbow − shoulder
//! in its sensor's frame, the forearm's wrist − elbow in its sensor's, which holds what SPEC's model
//! lacks: the carrying angle, the pronation axis off the wrist centre, the straps' offsets, and the
//! poses' errors (the vectors do not depend on the mountings, so a pose held a few degrees off no
//! longer moves the wrist). The mountings still give the segment frames for the joint angles and
//! the torso frame's heading and tilt.

use nalgebra::{UnitQuaternion, Vector3};

use super::body_solver::{slerp_shortest, SensorTrack};
use super::calibration::Calibration;
use super::joint_centre::{fit_chain, ChainFit, JointCentreParams, MovingCentre, SensorOnGrid, MOVING_TERMS};
use super::segment::{Link, Segment, Side};
use super::wrist::ArmGeometry;
use super::girdle::GirdleRhythm;
use crate::session::imu_csv::ImuSeries;
use crate::session::meta::SessionMeta;

/// How the arms' segment vectors are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryMethod {
    /// The paper's: SPEC's straight segments of the stated lengths on the three-pose mountings,
    /// the shoulder centre fixed in the torso.
    Poses,
    /// Ours: the segment vectors from the warm-up's motion (`fit_arm_vectors`) and the girdle's
    /// rhythm.
    Functional,
}

impl GeometryMethod {
    pub const ALL: [GeometryMethod; 2] = [GeometryMethod::Poses, GeometryMethod::Functional];
    /// `hapsuit process`'s default. The functional geometry is better on the MuJoCo subjects but
    /// worse on `hapsuit simulate`'s sessions (docs/offline-processing.md), so not yet the default.
    pub const OFFLINE_DEFAULT: GeometryMethod = GeometryMethod::Poses;

    pub fn name(self) -> &'static str {
        match self {
            GeometryMethod::Poses => "poses",
            GeometryMethod::Functional => "functional",
        }
    }
}

impl std::str::FromStr for GeometryMethod {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        GeometryMethod::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| format!("unknown arm geometry '{s}' (expected poses or functional)"))
    }
}

/// How the shoulder centre moves in the functional geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GirdleModel {
    /// Fixed in the torso (SPEC.md).
    Fixed,
    /// The given rhythm (`GirdleRhythm::literature`).
    Rhythm(GirdleRhythm),
    /// The rhythm's clavicle with its three gains fitted to the subject's warm-up, with the
    /// shoulder centre moving by them in the fit of the joint centres.
    Fitted(GirdleRhythm),
}

/// The functional calibration's settings.
#[derive(Clone, Copy, Debug)]
pub struct FunctionalParams {
    pub joint_centre: JointCentreParams,
    /// The uniform grid the sensors are resampled onto [Hz].
    pub rate_hz: f64,
    /// A sample interval longer than this many grid periods is a gap: no equation across it.
    pub max_gap_periods: f64,
    pub girdle: GirdleModel,
    /// Scale each fitted segment vector to the session's stated length (`[subject]` in
    /// session.toml), its direction kept (`stated_lengths`).
    pub stated_lengths: bool,
}

impl Default for FunctionalParams {
    fn default() -> Self {
        FunctionalParams {
            joint_centre: JointCentreParams::default(),
            rate_hz: 100.0,
            max_gap_periods: 2.5,
            girdle: GirdleModel::Fitted(GirdleRhythm::literature()),
            stated_lengths: true,
        }
    }
}

/// One arm's segment vectors in its sensors' frames, and the fit they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmVectors {
    pub side: Side,
    /// Shoulder centre to elbow centre, upper-arm sensor's frame [m].
    pub upperarm_sensor_m: Vector3<f64>,
    /// Elbow centre to wrist centre, forearm sensor's frame [m].
    pub forearm_sensor_m: Vector3<f64>,
    /// The shoulder centre's rhythm (fitted, or as given), `None` when fixed.
    pub girdle: Option<GirdleRhythm>,
    pub fit: ChainFit,
}

impl ArmVectors {
    /// The arm's geometry in its segment frames, through the calibration's mountings
    /// (v_segment = q_segment_sensor ⊗ v_sensor).
    pub fn geometry(&self, calibration: &Calibration) -> Option<ArmGeometry> {
        let x_ua = calibration.mounting(Segment::Arm(self.side, Link::UpperArm))?;
        let x_fa = calibration.mounting(Segment::Arm(self.side, Link::Forearm))?;
        Some(ArmGeometry { upperarm_m: x_ua * self.upperarm_sensor_m, forearm_m: x_fa * self.forearm_sensor_m, girdle: self.girdle })
    }
}

/// Why the functional calibration could not be done.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FunctionalError {
    /// The session lists no warm-up phase.
    #[error("session.toml: no warmup phase ([[phase]] name = \"warmup\"), which the functional calibration learns the arms from (or use the three-pose calibration)")]
    NoWarmup,
    /// No arm has sensors on all four of torso, upper arm, forearm and hand.
    #[error("functional calibration: no arm with sensors on the torso, upper arm, forearm and hand")]
    NoArm,
    /// An arm's warm-up has no stretch of valid samples in every sensor.
    #[error("functional calibration: the {} arm's warm-up has no stretch of samples without gaps or clipping in all four sensors", .0.name())]
    NoMotion(Side),
}


/// Where `t` falls in the sorted `times`: the index before it and the fraction to the next, if
/// the two are at most `max_span` apart.
fn bracket(times: &[i64], t: i64, max_span: i64) -> Option<(usize, f64)> {
    let i = times.partition_point(|x| *x <= t).checked_sub(1)?;
    if times[i] == t {
        return Some((i, 0.0));
    }
    let next = *times.get(i + 1)?;
    (next - times[i] <= max_span).then(|| (i, (t - times[i]) as f64 / (next - times[i]) as f64))
}

/// One sensor resampled onto the grid, and whether each grid sample is good.
struct Resampled {
    q: Vec<UnitQuaternion<f64>>,
    gyr: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    good: Vec<bool>,
}

fn resample(track: &SensorTrack, imu: &ImuSeries, meta: &SessionMeta, grid: &[i64], max_span_us: i64) -> Resampled {
    let device = meta.sensors.iter().find(|s| s.name == imu.name).map(|s| s.device).unwrap_or_else(crate::session::device::DeviceSettings::paper);
    let bias = super::process::still_bias(imu, meta);
    let n = grid.len();
    let mut r = Resampled { q: Vec::with_capacity(n), gyr: Vec::with_capacity(n), acc: Vec::with_capacity(n), good: Vec::with_capacity(n) };
    let ok = |i: usize| {
        let (g, a) = (imu.gyr_rad_s[i], imu.acc_m_s2[i]);
        g[0].is_finite() && a[0].is_finite() && !device.gyro_saturated(&g) && !device.accel_saturated(&a)
    };
    for &t in grid {
        let q = bracket(track.t_us, t, max_span_us).map(|(i, f)| {
            if f == 0.0 { track.q_earth_sensor[i] } else { slerp_shortest(&track.q_earth_sensor[i], &track.q_earth_sensor[i + 1], f) }
        });
        let reading = bracket(&imu.t_us, t, max_span_us).filter(|(i, f)| ok(*i) && (*f == 0.0 || ok(i + 1))).map(|(i, f)| {
            let j = if f == 0.0 { i } else { i + 1 };
            let lerp = |v: &[[f64; 3]]| Vector3::from(v[i]) * (1.0 - f) + Vector3::from(v[j]) * f;
            (lerp(&imu.gyr_rad_s) - bias, lerp(&imu.acc_m_s2))
        });
        match (q, reading) {
            (Some(q), Some((g, a))) => {
                r.q.push(q);
                r.gyr.push(g);
                r.acc.push(a);
                r.good.push(true);
            }
            _ => {
                r.q.push(UnitQuaternion::identity());
                r.gyr.push(Vector3::zeros());
                r.acc.push(Vector3::zeros());
                r.good.push(false);
            }
        }
    }
    r
}

/// `v` scaled to `length_m`, its direction kept (`v` itself if it has none). The fit's lengths
/// scatter by 0.6–0.8 cm (sd) about the true ones on the MuJoCo tuning subjects with the boards'
/// true orientations (the gyroscopes' scale errors enter Γ squared), and the length error made
/// 93–95 % of the along-segment part of each vector's error (`bench/arms_geometry_floor.py`,
/// docs/offline-processing.md); the direction, which holds the carrying angle and the pronation
/// axis' offset, is what the fit alone can give.
fn with_length(v: &Vector3<f64>, length_m: f64) -> Vector3<f64> {
    let norm = v.norm();
    if norm > 1e-9 && length_m > 0.0 { v * (length_m / norm) } else { *v }
}

/// The girdle's displacements βᵢ(t) of the shoulder centre in the torso sensor's frame, for the
/// humerus along `upperarm_sensor_m` (torso sensor 0, upper-arm sensor 1 of `sampled`).
fn girdle_basis(rhythm: &GirdleRhythm, side: Side, sampled: &[Resampled], upperarm_sensor_m: &Vector3<f64>, x_torso: &UnitQuaternion<f64>) -> Vec<[Vector3<f64>; MOVING_TERMS]> {
    let dir = upperarm_sensor_m.normalize();
    (0..sampled[0].q.len())
        .map(|k| {
            let u_torso = x_torso * (sampled[0].q[k].inverse() * sampled[1].q[k] * dir);
            rhythm.shift_parts_torso_m(side, &u_torso).map(|p| x_torso.inverse() * p)
        })
        .collect()
}

/// Fits every arm that has all four sensors, from the warm-up phase. `tracks` are the sensors'
/// orientations (any estimator's), `imu` their readings (matched by the names in `meta`); the
/// calibration's torso mounting gives the torso frame in which the girdle moves.
pub fn fit_arm_vectors(
    meta: &SessionMeta,
    imu: &[ImuSeries],
    tracks: &[SensorTrack],
    calibration: &Calibration,
    params: &FunctionalParams,
) -> Result<Vec<ArmVectors>, FunctionalError> {
    let warmup = meta.phase("warmup").ok_or(FunctionalError::NoWarmup)?;
    let period_us = (1e6 / params.rate_hz).round() as i64;
    let grid: Vec<i64> = (warmup.start_us..=warmup.end_us).step_by(period_us as usize).collect();
    let max_span_us = (params.max_gap_periods * period_us as f64) as i64;
    let find = |segment: Segment| -> Option<(&SensorTrack, &ImuSeries)> {
        let track = tracks.iter().find(|t| t.segment == segment)?;
        let name = &meta.sensor_on(segment)?.name;
        Some((track, imu.iter().find(|s| &s.name == name)?))
    };
    let mut out = Vec::new();
    for side in Side::BOTH {
        let chain = [Segment::Torso, Segment::Arm(side, Link::UpperArm), Segment::Arm(side, Link::Forearm), Segment::Arm(side, Link::Hand)];
        let Some(found) = chain.iter().map(|s| find(*s)).collect::<Option<Vec<_>>>() else { continue };
        let sampled: Vec<Resampled> = found.iter().map(|(t, s)| resample(t, s, meta, &grid, max_span_us)).collect();
        let valid: Vec<bool> = (0..grid.len()).map(|k| sampled.iter().all(|r| r.good[k])).collect();
        let sensors: Vec<SensorOnGrid> =
            sampled.iter().map(|r| SensorOnGrid { q_earth_sensor: &r.q, gyr_rad_s: &r.gyr, acc_m_s2: &r.acc }).collect();
        let dt_s = 1.0 / params.rate_hz;
        let mut fit = fit_chain(&sensors, None, &valid, dt_s, &params.joint_centre).ok_or(FunctionalError::NoMotion(side))?;
        // Joint 0 the shoulder (torso – upper arm), 1 the elbow, 2 the wrist.
        let upperarm = |f: &ChainFit| f.proximal_m[1] - f.distal_m[0];
        let girdle = match params.girdle {
            GirdleModel::Fixed => None,
            GirdleModel::Rhythm(r) => Some(r),
            GirdleModel::Fitted(r) => {
                // The humerus' direction from the fit with a fixed shoulder centre, then the fit
                // again with the centre moving by the rhythm's parts.
                let x_torso = calibration.mounting(Segment::Torso).copied().unwrap_or_else(UnitQuaternion::identity);
                let basis = girdle_basis(&r, side, &sampled, &upperarm(&fit), &x_torso);
                let moving = MovingCentre { joint: 0, basis_m: &basis };
                fit = fit_chain(&sensors, Some(moving), &valid, dt_s, &params.joint_centre).ok_or(FunctionalError::NoMotion(side))?;
                Some(r.with_gains([fit.moving[0], fit.moving[1], fit.moving[2]]))
            }
        };
        let (mut upperarm_sensor_m, mut forearm_sensor_m) = (upperarm(&fit), fit.proximal_m[2] - fit.distal_m[1]);
        if params.stated_lengths {
            let arm = meta.subject.arm(side);
            upperarm_sensor_m = with_length(&upperarm_sensor_m, arm.upperarm_length_m);
            forearm_sensor_m = with_length(&forearm_sensor_m, arm.forearm_length_m);
        }
        out.push(ArmVectors { side, upperarm_sensor_m, forearm_sensor_m, girdle, fit });
    }
    if out.is_empty() {
        return Err(FunctionalError::NoArm);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stated_length_scales_the_vector_and_keeps_its_direction() {
        let v = Vector3::new(0.05, -0.24, 0.01);
        let w = with_length(&v, 0.253);
        assert!((w.norm() - 0.253).abs() < 1e-12);
        assert!(w.normalize().cross(&v.normalize()).norm() < 1e-12 && w.dot(&v) > 0.0);
        // Nothing to scale: no direction, or no length stated.
        assert_eq!(with_length(&Vector3::zeros(), 0.3), Vector3::zeros());
        assert_eq!(with_length(&v, 0.0), v);
    }
}
