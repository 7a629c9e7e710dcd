//! `session.toml` of a `hapsuit-session/1` folder (SPEC.md): the subject, which sensor is on which
//! segment, the calibration protocol's phases and the device settings. Read and written through
//! serde ([`SessionFile`], the toml crate: names and strings escaped as TOML needs). Unknown tables
//! and keys are ignored, as SPEC.md asks (so no `deny_unknown_fields` here).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::device::DeviceSettings;
use super::error::SessionError;
use crate::arm::model::ArmModel;
use crate::arm::segment::{Segment, Side};

const FILE: &str = "session.toml";
pub const FORMAT: &str = "hapsuit-session/1";

/// The subject's segment lengths [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subject {
    pub upperarm_length_m: f64,
    pub forearm_length_m: f64,
    pub hand_length_m: f64,
    pub shoulder_width_m: f64,
}

impl Subject {
    pub fn arm(&self, side: Side) -> ArmModel {
        ArmModel {
            side,
            upperarm_length_m: self.upperarm_length_m,
            forearm_length_m: self.forearm_length_m,
            hand_length_m: self.hand_length_m,
            shoulder_width_m: self.shoulder_width_m,
        }
    }
}

/// One sensor: its name in `imu.csv`, its segment, its device settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorInfo {
    pub name: String,
    pub segment: Segment,
    pub device: DeviceSettings,
}

/// A window of the protocol: `still | warmup | N | T | F | task`, in the session's clock [µs].
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    pub name: String,
    pub start_us: i64,
    pub end_us: i64,
}

pub const PHASE_NAMES: [&str; 6] = ["still", "warmup", "N", "T", "F", "task"];

#[derive(Clone, Debug, PartialEq)]
pub struct SessionMeta {
    pub subject: Subject,
    pub sensors: Vec<SensorInfo>,
    pub phases: Vec<Phase>,
}

/// `session.toml` as written and read; each value read keeps where it stood, for the errors
/// found after parsing (an unknown segment, a phase that ends before it starts).
#[derive(Debug, Serialize, Deserialize)]
pub struct SessionFile {
    pub format: Spanned<String>,
    pub subject: SubjectFile,
    /// Sensor name in `imu.csv` → segment name.
    pub sensors: BTreeMap<String, Spanned<String>>,
    /// Sensor name → its device settings (each absent one: the paper's).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub device: BTreeMap<String, DeviceFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase: Vec<PhaseFile>,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct SubjectFile {
    pub upperarm_length_m: Spanned<f64>,
    pub forearm_length_m: Spanned<f64>,
    pub hand_length_m: Spanned<f64>,
    pub shoulder_width_m: Spanned<f64>,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct DeviceFile {
    pub gyro_range_rad_s: Option<Spanned<f64>>,
    pub accel_range_m_s2: Option<Spanned<f64>>,
    #[serde(rename = "mag_lsb_uT")]
    pub mag_lsb_ut: Option<Spanned<f64>>,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct PhaseFile {
    pub name: Spanned<String>,
    pub start_us: i64,
    pub end_us: Spanned<i64>,
}

/// A value to write (no place in a file yet).
fn unplaced<T>(value: T) -> Spanned<T> {
    Spanned::new(0..0, value)
}

/// The error at `span` of `text`, its 1-based line.
fn err_at(text: &str, span: std::ops::Range<usize>, key: &str, msg: impl Into<String>) -> SessionError {
    let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
    SessionError::new(FILE, Some(line), Some(key), msg)
}

/// A length or a range: finite and positive.
fn positive(text: &str, v: &Spanned<f64>, key: &str) -> Result<f64, SessionError> {
    let x = *v.get_ref();
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(err_at(text, v.span(), key, format!("expected a positive number, found {x}")))
    }
}

impl SessionMeta {
    /// Parses `session.toml`.
    pub fn parse(text: &str) -> Result<SessionMeta, SessionError> {
        let line_of = |e: &toml::de::Error| e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let de = toml::Deserializer::parse(text).map_err(|e| SessionError::new(FILE, line_of(&e), None, e.message()))?;
        let file: SessionFile = serde_path_to_error::deserialize(de).map_err(|e| {
            // A value's place (`Spanned`) is a struct of serde's: not a field of the file.
            let field = e.path().to_string().replace(".$__serde_spanned_private_value", "");
            SessionError::new(FILE, line_of(e.inner()), (field != ".").then_some(field.as_str()), e.inner().message())
        })?;
        if file.format.get_ref() != FORMAT {
            return Err(err_at(text, file.format.span(), "format", format!("expected \"{FORMAT}\", found {:?}", file.format.get_ref())));
        }
        let s = &file.subject;
        let subject = Subject {
            upperarm_length_m: positive(text, &s.upperarm_length_m, "subject.upperarm_length_m")?,
            forearm_length_m: positive(text, &s.forearm_length_m, "subject.forearm_length_m")?,
            hand_length_m: positive(text, &s.hand_length_m, "subject.hand_length_m")?,
            shoulder_width_m: positive(text, &s.shoulder_width_m, "subject.shoulder_width_m")?,
        };
        let mut sensors: Vec<SensorInfo> = Vec::new();
        for (name, seg_name) in &file.sensors {
            let key = format!("sensors.{name}");
            let segment = Segment::from_name(seg_name.get_ref()).ok_or_else(|| {
                let msg = format!("unknown segment \"{}\" (expected torso, left_upperarm, left_forearm, left_hand or the same with right_)", seg_name.get_ref());
                err_at(text, seg_name.span(), &key, msg)
            })?;
            if let Some(other) = sensors.iter().find(|o| o.segment == segment) {
                return Err(err_at(text, seg_name.span(), &key, format!("segment {segment} already carries sensor {}", other.name)));
            }
            let mut device = DeviceSettings::paper();
            if let Some(d) = file.device.get(name) {
                let ctx = |k: &str| format!("device.{name}.{k}");
                if let Some(v) = &d.gyro_range_rad_s {
                    device.gyro_range_rad_s = positive(text, v, &ctx("gyro_range_rad_s"))?;
                }
                if let Some(v) = &d.accel_range_m_s2 {
                    device.accel_range_m_s2 = positive(text, v, &ctx("accel_range_m_s2"))?;
                }
                if let Some(v) = &d.mag_lsb_ut {
                    device.mag_lsb_ut = positive(text, v, &ctx("mag_lsb_uT"))?;
                }
            }
            sensors.push(SensorInfo { name: name.clone(), segment, device });
        }
        if sensors.is_empty() {
            let line = text.lines().position(|l| l.trim_start().starts_with("[sensors]")).map(|i| i + 1);
            return Err(SessionError::new(FILE, line, Some("sensors"), "no sensor listed"));
        }
        let mut phases = Vec::new();
        for (i, p) in file.phase.iter().enumerate() {
            let name = p.name.get_ref();
            if !PHASE_NAMES.contains(&name.as_str()) {
                return Err(err_at(text, p.name.span(), &format!("phase[{i}].name"), format!("expected one of {PHASE_NAMES:?}, found {name:?}")));
            }
            let (start_us, end_us) = (p.start_us, *p.end_us.get_ref());
            if end_us <= start_us {
                return Err(err_at(text, p.end_us.span(), &format!("phase[{i}].end_us"), format!("phase {name} ends ({end_us}) before it starts ({start_us})")));
            }
            phases.push(Phase { name: name.clone(), start_us, end_us });
        }
        Ok(SessionMeta { subject, sensors, phases })
    }

    /// The first phase of that name.
    pub fn phase(&self, name: &str) -> Option<&Phase> {
        self.phases.iter().find(|p| p.name == name)
    }

    /// The sensor on a segment.
    pub fn sensor_on(&self, segment: Segment) -> Option<&SensorInfo> {
        self.sensors.iter().find(|s| s.segment == segment)
    }

    /// Writes `session.toml`.
    pub fn to_toml(&self) -> String {
        let s = &self.subject;
        let file = SessionFile {
            format: unplaced(FORMAT.to_string()),
            subject: SubjectFile {
                upperarm_length_m: unplaced(s.upperarm_length_m),
                forearm_length_m: unplaced(s.forearm_length_m),
                hand_length_m: unplaced(s.hand_length_m),
                shoulder_width_m: unplaced(s.shoulder_width_m),
            },
            sensors: self.sensors.iter().map(|x| (x.name.clone(), unplaced(x.segment.to_string()))).collect(),
            device: self
                .sensors
                .iter()
                .map(|x| {
                    let d = &x.device;
                    let device = DeviceFile {
                        gyro_range_rad_s: Some(unplaced(d.gyro_range_rad_s)),
                        accel_range_m_s2: Some(unplaced(d.accel_range_m_s2)),
                        mag_lsb_ut: Some(unplaced(d.mag_lsb_ut)),
                    };
                    (x.name.clone(), device)
                })
                .collect(),
            phase: self.phases.iter().map(|p| PhaseFile { name: unplaced(p.name.clone()), start_us: p.start_us, end_us: unplaced(p.end_us) }).collect(),
        };
        toml::to_string(&file).expect("a session's metadata serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"format = "hapsuit-session/1"

[subject]
upperarm_length_m = 0.30
forearm_length_m = 0.26
hand_length_m = 0.18
shoulder_width_m = 0.36

[sensors]              # sensor name in imu.csv -> segment
torso = "torso"
lua = "left_upperarm"

[device.lua]
gyro_range_rad_s = 4.363
accel_range_m_s2 = 19.61
mag_lsb_uT = 0.6

[extra]
ignored = true

[[phase]]
name = "still"
start_us = 0
end_us = 2000000
"#;

    #[test]
    fn parses_the_spec_example_and_round_trips() {
        let m = SessionMeta::parse(EXAMPLE).unwrap();
        assert_eq!(m.subject.forearm_length_m, 0.26);
        assert_eq!(m.sensors.len(), 2);
        assert_eq!(m.sensor_on(Segment::Torso).unwrap().name, "torso");
        assert_eq!(m.sensor_on(Segment::Torso).unwrap().device, DeviceSettings::paper());
        assert_eq!(m.sensors.iter().find(|s| s.name == "lua").unwrap().device.gyro_range_rad_s, 4.363);
        assert_eq!(m.phase("still").unwrap().end_us, 2_000_000);
        assert_eq!(SessionMeta::parse(&m.to_toml()).unwrap(), m);
    }

    /// Names that TOML must quote or escape are written so that they read back.
    #[test]
    fn names_needing_quotes_round_trip() {
        let mut m = SessionMeta::parse(EXAMPLE).unwrap();
        m.sensors[0].name = "left \"A\" = 1\n[x]".into();
        m.sensors[1].name = "ünïcode.dotted".into();
        m.sensors.sort_by(|a, b| a.name.cmp(&b.name));
        let text = m.to_toml();
        assert_eq!(SessionMeta::parse(&text).unwrap(), m, "{text}");
    }

    #[test]
    fn errors_name_the_line_and_field() {
        let bad = EXAMPLE.replace("forearm_length_m = 0.26", "forearm_length_m = \"long\"");
        let e = SessionMeta::parse(&bad).unwrap_err();
        assert_eq!((e.line, e.field.as_deref()), (Some(5), Some("subject.forearm_length_m")), "{e}");
        let bad = EXAMPLE.replace("\"left_upperarm\"", "\"left_foot\"");
        let e = SessionMeta::parse(&bad).unwrap_err();
        assert!(e.to_string().starts_with("session.toml line 11, field sensors.lua: unknown segment \"left_foot\""), "{e}");
        let e = SessionMeta::parse(&EXAMPLE.replace("hand_length_m = 0.18\n", "")).unwrap_err();
        assert_eq!((e.field.as_deref(), e.message.as_str()), (Some("subject"), "missing field `hand_length_m`"), "{e}");
        let e = SessionMeta::parse("format = \"hapsuit-session/1\"\n[subject\n").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        let e = SessionMeta::parse(&EXAMPLE.replace("end_us = 2000000", "end_us = -5")).unwrap_err();
        assert!(e.to_string().contains("phase still ends"), "{e}");
    }
}
