//! Two recordings' estimates side by side: each sensor's orientation after each sample
//! (`/imu/<segment>`), the operator's joint angles and wrist positions at each tick
//! (`/human/<side>/joint_states`, `/human/<side>/wrist`) and the joint commands sent to the robot
//! (`/robot/<side>/command`), matched by topic and time stamp. Per kind: how many matched, how many
//! only one recording has, and the largest and RMS difference over every matched component (a
//! quaternion's sign is free: q and −q are the same rotation, so the nearer of the two counts).

use std::collections::BTreeMap;

use crate::pipeline::record::{HUMAN_TOPICS, IMU_TOPICS, ROBOT_COMMAND_TOPICS, WRIST_TOPICS};
use crate::recording::{decode, Recording};

/// What is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    SensorQuaternion,
    JointAngles,
    WristPosition,
    RobotCommand,
}

impl Kind {
    pub const ALL: [Kind; 4] = [Kind::SensorQuaternion, Kind::JointAngles, Kind::WristPosition, Kind::RobotCommand];

    pub fn name(self) -> &'static str {
        match self {
            Kind::SensorQuaternion => "sensor_quaternions",
            Kind::JointAngles => "joint_angles_rad",
            Kind::WristPosition => "wrist_positions_m",
            Kind::RobotCommand => "robot_commands_rad",
        }
    }

    fn of(topic: &str) -> Option<Kind> {
        let is = |topics: &[&str]| topics.contains(&topic);
        if is(&IMU_TOPICS) {
            Some(Kind::SensorQuaternion)
        } else if is(&HUMAN_TOPICS) {
            Some(Kind::JointAngles)
        } else if is(&WRIST_TOPICS) {
            Some(Kind::WristPosition)
        } else if is(&ROBOT_COMMAND_TOPICS) {
            Some(Kind::RobotCommand)
        } else {
            None
        }
    }
}

/// A recording's estimates: (kind, topic, stamp) → the values of each message with that key, in
/// file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimates(BTreeMap<(Kind, String, i64), Vec<Vec<f64>>>);

impl Estimates {
    pub fn from_recording(rec: &Recording) -> Result<Self, String> {
        let mut out = BTreeMap::new();
        for (i, m) in rec.messages.iter().enumerate() {
            let Some(kind) = Kind::of(&m.topic) else { continue };
            let at = |e: decode::DecodeError| format!("message {i} on {}: {e}", m.topic);
            let (t_us, values) = match kind {
                Kind::SensorQuaternion => {
                    let imu = decode::imu(&m.data).map_err(at)?;
                    let Some(q) = imu.q_earth_sensor_wxyz else { continue };
                    (imu.t_us, q.to_vec())
                }
                Kind::JointAngles | Kind::RobotCommand => {
                    let js = decode::joint_state(&m.data).map_err(at)?;
                    (js.t_us, js.position)
                }
                Kind::WristPosition => {
                    let (t, p) = decode::point_stamped(&m.data).map_err(at)?;
                    (t, p.to_vec())
                }
            };
            out.entry((kind, m.topic.clone(), t_us)).or_insert_with(Vec::new).push(values);
        }
        Ok(Self(out))
    }

    /// Only the estimates before `t_us` (a cut recording's ticks left out are not replayed).
    pub fn before(mut self, t_us: i64) -> Self {
        self.0.retain(|(_, _, t), _| *t < t_us);
        self
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.0.iter().filter(|((k, _, _), _)| *k == kind).map(|(_, v)| v.len()).sum()
    }
}

/// One kind's comparison.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct KindDiff {
    pub matched: usize,
    /// Estimates only the recorded run has (a replay must reproduce every one).
    pub only_recorded: usize,
    /// Estimates only the replay has.
    pub only_replayed: usize,
    /// Largest difference of one component [the kind's unit].
    pub max_abs: f64,
    pub rms: f64,
    /// Quaternions only: the largest rotation between two matched orientations [deg].
    pub max_angle_deg: f64,
}

/// All four kinds.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub kinds: Vec<(Kind, KindDiff)>,
}

impl Comparison {
    /// The largest difference of any kind.
    pub fn max_abs(&self) -> f64 {
        self.kinds.iter().map(|(_, d)| d.max_abs).fold(0.0, f64::max)
    }

    pub fn get(&self, kind: Kind) -> &KindDiff {
        &self.kinds.iter().find(|(k, _)| *k == kind).expect("every kind is compared").1
    }
}

/// The component-wise differences of two matched estimates (for quaternions, of the nearer sign),
/// and for quaternions the angle between them [deg].
fn difference(kind: Kind, a: &[f64], b: &[f64]) -> (Vec<f64>, f64) {
    if kind == Kind::SensorQuaternion {
        let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - sign * y).collect();
        // |a − b| = 2 sin(θ/4) for unit quaternions θ apart: exact near 0, where acos(dot) is not.
        let chord = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        (d, 4.0 * (chord / 2.0).min(1.0).asin().to_degrees())
    } else {
        (a.iter().zip(b).map(|(x, y)| x - y).collect(), 0.0)
    }
}

/// `replayed` against `recorded`.
pub fn compare(recorded: &Estimates, replayed: &Estimates) -> Comparison {
    let mut kinds: BTreeMap<Kind, (KindDiff, f64, usize)> = Kind::ALL.iter().map(|k| (*k, Default::default())).collect();
    for (key, rec) in &recorded.0 {
        let (d, sum_sq, n) = kinds.get_mut(&key.0).expect("every kind");
        let rep = replayed.0.get(key).map_or(&[][..], Vec::as_slice);
        for (i, a) in rec.iter().enumerate() {
            let Some(b) = rep.get(i) else {
                d.only_recorded += 1;
                continue;
            };
            d.matched += 1;
            let (diffs, angle) = difference(key.0, a, b);
            if a.len() != b.len() {
                d.max_abs = f64::INFINITY;
            }
            for x in diffs {
                d.max_abs = d.max_abs.max(x.abs());
                *sum_sq += x * x;
                *n += 1;
            }
            d.max_angle_deg = d.max_angle_deg.max(angle);
        }
        d.only_replayed += rep.len().saturating_sub(rec.len());
    }
    for (key, rep) in &replayed.0 {
        if !recorded.0.contains_key(key) {
            kinds.get_mut(&key.0).expect("every kind").0.only_replayed += rep.len();
        }
    }
    let kinds = kinds
        .into_iter()
        .map(|(k, (mut d, sum_sq, n))| {
            d.rms = if n > 0 { (sum_sq / n as f64).sqrt() } else { 0.0 };
            (k, d)
        })
        .collect();
    Comparison { kinds }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(entries: &[(Kind, &str, i64, Vec<f64>)]) -> Estimates {
        let mut m = BTreeMap::new();
        for (k, t, ts, v) in entries {
            m.entry((*k, t.to_string(), *ts)).or_insert_with(Vec::new).push(v.clone());
        }
        Estimates(m)
    }

    #[test]
    fn matches_by_topic_and_time_and_ignores_the_quaternion_sign() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let a = est(&[
            (Kind::SensorQuaternion, "/imu/torso", 10, vec![h, h, 0.0, 0.0]),
            (Kind::JointAngles, "/human/left/joint_states", 10, vec![0.1, 0.2]),
            (Kind::JointAngles, "/human/left/joint_states", 20, vec![0.3, 0.4]),
            (Kind::RobotCommand, "/robot/left/command", 20, vec![1.0]),
        ]);
        let b = est(&[
            (Kind::SensorQuaternion, "/imu/torso", 10, vec![-h, -h, 0.0, 0.0]),
            (Kind::JointAngles, "/human/left/joint_states", 10, vec![0.1, 0.25]),
            (Kind::JointAngles, "/human/left/joint_states", 30, vec![0.3, 0.4]),
            (Kind::RobotCommand, "/robot/left/command", 20, vec![1.0]),
        ]);
        let c = compare(&a, &b);
        let q = c.get(Kind::SensorQuaternion);
        assert_eq!((q.matched, q.max_abs), (1, 0.0));
        assert!(q.max_angle_deg < 1e-6);
        let j = c.get(Kind::JointAngles);
        assert_eq!((j.matched, j.only_recorded, j.only_replayed), (1, 1, 1));
        assert!((j.max_abs - 0.05).abs() < 1e-15);
        assert!((j.rms - (0.05f64 * 0.05 / 2.0).sqrt()).abs() < 1e-15);
        assert_eq!(c.get(Kind::RobotCommand).matched, 1);
        assert_eq!(c.get(Kind::WristPosition).matched, 0);
        assert!((c.max_abs() - 0.05).abs() < 1e-15);
        // A quarter turn apart.
        let d = compare(&a, &est(&[(Kind::SensorQuaternion, "/imu/torso", 10, vec![1.0, 0.0, 0.0, 0.0])]));
        assert!((d.get(Kind::SensorQuaternion).max_angle_deg - 90.0).abs() < 1e-9);
    }
}
