//! A calibration as spec/session.md's `calibration.json` ([`CalibrationFile`]): the one form in
//! which a calibration is written and read, in files (`hapsuit process`, the dashboard's saved
//! calibrations, `hapsuit export`), in a recording (`/hapsuit/calibration`'s `done`,
//! `/hapsuit/events`' `load_calibration`) and as a Python dict (`hapsuit._core`, through serde).
//!
//! Every number is written as held, the quaternions too (not sign-flipped), and read back
//! exactly, so a replay loads the very calibration the live run held. A quaternion not of unit
//! norm (written by hand) is normalised when read. Keys this version does not know (`sensors`,
//! `method`, added by the writers beside it) are ignored, as spec/session.md asks.

use std::fmt;
use std::marker::PhantomData;

use nalgebra::{Quaternion, UnitQuaternion};
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::arm::{Calibration, Segment, SensorResidual};

pub const CALIBRATION_FORMAT: &str = "hapsuit-calibration/1";

/// `calibration.json` (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// [`CALIBRATION_FORMAT`].
    pub format: String,
    /// ψ: the torso frame's heading at calibration [rad].
    pub heading_rad: f64,
    /// Segment name → q_segment_sensor `[w, x, y, z]`.
    #[serde(with = "ordered_map")]
    pub mountings: Vec<(String, Numbers<4>)>,
    /// Segment name → the fit's residuals (none for a saved or N-pose calibration).
    #[serde(default, with = "ordered_map")]
    pub residuals: Vec<(String, ResidualFile)>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResidualFile {
    /// Per pose N, T, F [deg].
    pub pose_deg: Numbers<3>,
    pub leave_one_out_deg: Numbers<3>,
    /// RMS of `pose_deg` [deg], for the reader; not read back (it follows from `pose_deg`).
    #[serde(default)]
    pub rms_deg: f64,
}

/// N numbers written as a list (also to Python: a list, not a tuple).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numbers<const N: usize>(pub [f64; N]);

impl<const N: usize> Serialize for Numbers<N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter())
    }
}

impl<'de, const N: usize> Deserialize<'de> for Numbers<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        let n = v.len();
        v.try_into().map(Numbers).map_err(|_| serde::de::Error::custom(format!("expected {N} numbers, found {n}")))
    }
}

/// `Vec<(String, T)>` as a map in its order; a key twice is refused.
mod ordered_map {
    use super::*;

    pub fn serialize<S: Serializer, T: Serialize>(pairs: &[(String, T)], s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(pairs.len()))?;
        for (k, v) in pairs {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Vec<(String, T)>, D::Error> {
        struct Pairs<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for Pairs<T> {
            type Value = Vec<(String, T)>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of segment name = value")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(String, T)> = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, T>()? {
                    if out.iter().any(|(o, _)| *o == k) {
                        return Err(serde::de::Error::custom(format!("{k} is listed twice")));
                    }
                    out.push((k, v));
                }
                Ok(out)
            }
        }
        d.deserialize_map(Pairs(PhantomData))
    }
}

fn segment(name: &str, what: &str) -> Result<Segment, String> {
    Segment::from_name(name).ok_or_else(|| format!("{what}: unknown segment '{name}'"))
}

impl CalibrationFile {
    /// `c` as held.
    pub fn new(c: &Calibration) -> CalibrationFile {
        let Calibration { heading_rad, mountings, residuals } = c;
        CalibrationFile {
            format: CALIBRATION_FORMAT.to_string(),
            heading_rad: *heading_rad,
            mountings: mountings.iter().map(|(s, q)| (s.name(), Numbers([q.w, q.i, q.j, q.k]))).collect(),
            residuals: residuals
                .iter()
                .map(|r| {
                    let SensorResidual { segment, pose_deg, leave_one_out_deg } = r;
                    (segment.name(), ResidualFile { pose_deg: Numbers(*pose_deg), leave_one_out_deg: Numbers(*leave_one_out_deg), rms_deg: r.rms_deg() })
                })
                .collect(),
        }
    }

    /// The calibration it holds, mountings and residuals in segment order ([`Segment::ALL`]: a
    /// map's order is not kept by every JSON reader); errors name the field.
    pub fn to_calibration(&self) -> Result<Calibration, String> {
        if self.format != CALIBRATION_FORMAT {
            return Err(format!("format is {:?}, expected {CALIBRATION_FORMAT:?}", self.format));
        }
        let mut mountings = Vec::new();
        for (name, Numbers([w, x, y, z])) in &self.mountings {
            let what = format!("mountings.{name}");
            let q = Quaternion::new(*w, *x, *y, *z);
            let n = q.norm();
            if !n.is_finite() || n < 1e-6 {
                return Err(format!("{what}: not a rotation quaternion"));
            }
            // As held when unit (as written by hapsuit); a hand-written one normalised.
            let q = if (n - 1.0).abs() <= 1e-12 { UnitQuaternion::new_unchecked(q) } else { UnitQuaternion::new_normalize(q) };
            mountings.push((segment(name, &what)?, q));
        }
        let mut residuals = self
            .residuals
            .iter()
            .map(|(name, r)| Ok(SensorResidual { segment: segment(name, &format!("residuals.{name}"))?, pose_deg: r.pose_deg.0, leave_one_out_deg: r.leave_one_out_deg.0 }))
            .collect::<Result<Vec<_>, String>>()?;
        mountings.sort_by_key(|(s, _)| s.index());
        residuals.sort_by_key(|r| r.segment.index());
        Ok(Calibration { heading_rad: self.heading_rad, mountings, residuals })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::segment::{Link, Side};

    fn calibration() -> Calibration {
        // Held as they are: w < 0, not exactly of unit norm.
        let q = UnitQuaternion::new_normalize(Quaternion::new(-0.1 - 0.2, 0.3, 0.5_f64.sqrt(), 0.4));
        let residual = SensorResidual { segment: Segment::Arm(Side::Left, Link::Hand), pose_deg: [0.1, 0.2 / 3.0, 1e-300], leave_one_out_deg: [1.5, 2.5, 3.5] };
        Calibration { heading_rad: 0.1 + 0.2, mountings: vec![(Segment::Torso, UnitQuaternion::identity()), (Segment::Arm(Side::Right, Link::Forearm), q)], residuals: vec![residual] }
    }

    #[test]
    fn a_calibration_round_trips_bit_for_bit_in_segment_order() {
        let c = calibration();
        let mut file = CalibrationFile::new(&c);
        file.mountings.reverse();
        let back = file.to_calibration().unwrap();
        assert_eq!(back, c);
        let (w, w_back) = (c.mountings[1].1.w, back.mountings[1].1.w);
        assert!(w < 0.0 && w.to_bits() == w_back.to_bits());
        assert_eq!(file.residuals[0].1.rms_deg, c.residuals[0].rms_deg());
    }

    #[test]
    fn a_hand_written_quaternion_is_normalised_and_bad_ones_are_named() {
        let mut file = CalibrationFile::new(&calibration());
        file.mountings[0].1 = Numbers([2.0, 0.0, 0.0, 0.0]);
        assert_eq!(file.to_calibration().unwrap().mountings[0].1, UnitQuaternion::identity());
        file.mountings[0].1 = Numbers([0.0; 4]);
        assert_eq!(file.to_calibration().unwrap_err(), "mountings.torso: not a rotation quaternion");
        file.mountings[0] = ("elbow".into(), Numbers([1.0, 0.0, 0.0, 0.0]));
        assert_eq!(file.to_calibration().unwrap_err(), "mountings.elbow: unknown segment 'elbow'");
        file.format = "hapsuit-calibration/0".into();
        assert!(file.to_calibration().unwrap_err().starts_with("format is \"hapsuit-calibration/0\""));
    }
}
