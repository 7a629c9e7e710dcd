//! `imu.csv` of a `hapsuit-session/1` folder: `t_us,sensor,gx,gy,gz,ax,ay,az,mx,my,mz`, rows in time
//! order, a group of three fields empty when that reading is absent. Parsed from bytes in one pass
//! (a 10-minute, 7-sensor, 100 Hz file is about 40 MB) into one series per sensor.

use std::fmt::Write;

use super::error::SessionError;
use super::csv_table::{CsvRow, CsvTable};
use super::number::write_fixed;
use super::meta::SessionMeta;

const FILE: &str = "imu.csv";
pub const COLUMNS: [&str; 11] = ["t_us", "sensor", "gx", "gy", "gz", "ax", "ay", "az", "mx", "my", "mz"];

/// One sensor's samples; an absent reading is NaN in all three of its axes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImuSeries {
    pub name: String,
    pub t_us: Vec<i64>,
    pub gyr_rad_s: Vec<[f64; 3]>,
    pub acc_m_s2: Vec<[f64; 3]>,
    pub mag_ut: Vec<[f64; 3]>,
}

impl ImuSeries {
    pub fn new(name: &str) -> Self {
        ImuSeries { name: name.to_string(), ..Default::default() }
    }

    pub fn len(&self) -> usize {
        self.t_us.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_us.is_empty()
    }

    pub fn push(&mut self, t_us: i64, gyr: [f64; 3], acc: [f64; 3], mag: [f64; 3]) {
        self.t_us.push(t_us);
        self.gyr_rad_s.push(gyr);
        self.acc_m_s2.push(acc);
        self.mag_ut.push(mag);
    }
}

/// The three fields from column `first` on: a reading, or NaN in all three when all are empty.
fn parse_group(r: &CsvRow<'_, '_, 11>, first: usize) -> Result<[f64; 3], SessionError> {
    if (first..first + 3).all(|k| r.get(k).is_empty()) {
        return Ok([f64::NAN; 3]);
    }
    let mut out = [0.0; 3];
    for (j, v) in out.iter_mut().enumerate() {
        let k = first + j;
        if r.get(k).is_empty() {
            return Err(r.error(COLUMNS[k], "empty, but the other fields of its group are not (a group of three is given whole or left empty)"));
        }
        *v = r.finite(k)?;
    }
    Ok(out)
}

/// Parses `imu.csv` into one series per sensor of `meta`, in `meta.sensors`' order.
pub fn parse_imu_csv(bytes: &[u8], meta: &SessionMeta) -> Result<Vec<ImuSeries>, SessionError> {
    // Columns are picked by name; the order of SPEC.md is the usual one.
    let table = CsvTable::new(bytes, FILE, &COLUMNS)?;
    let mut out: Vec<ImuSeries> = meta.sensors.iter().map(|s| ImuSeries::new(&s.name)).collect();
    let mut last_t = i64::MIN;
    table.for_each_row(|r| {
        let t_us = r.parsed::<i64>(0, "an integer [µs]")?;
        if t_us < last_t {
            return Err(r.error("t_us", format!("rows out of time order: {t_us} after {last_t}")));
        }
        last_t = t_us;
        let sensor = r.get(1);
        let Some(s) = out.iter_mut().find(|s| s.name == sensor) else {
            let known: Vec<&str> = meta.sensors.iter().map(|s| s.name.as_str()).collect();
            return Err(r.error("sensor", format!("unknown sensor \"{sensor}\" (session.toml lists {})", known.join(", "))));
        };
        let (gyr, acc, mag) = (parse_group(r, 2)?, parse_group(r, 5)?, parse_group(r, 8)?);
        s.push(t_us, gyr, acc, mag);
        Ok(())
    })?;
    Ok(out)
}

fn write_group(out: &mut String, v: &[f64; 3], decimals: usize) {
    for x in v {
        if x.is_nan() {
            out.push(',');
        } else {
            out.push(',');
            write_fixed(out, *x, decimals);
        }
    }
}

/// Writes `imu.csv`: the rows of all series merged in time order (ties in series order).
/// Decimals: gyroscope 6 (1e-6 rad/s, below the 16-bit LSB of any range), accelerometer 5, field 3.
pub fn write_imu_csv(series: &[ImuSeries]) -> String {
    let mut order: Vec<(i64, usize, usize)> =
        series.iter().enumerate().flat_map(|(k, s)| s.t_us.iter().enumerate().map(move |(i, t)| (*t, k, i))).collect();
    order.sort_unstable();
    let mut out = String::with_capacity(order.len() * 96 + 64);
    out.push_str(&COLUMNS.join(","));
    out.push('\n');
    for (t, k, i) in order {
        let s = &series[k];
        let _ = write!(out, "{t},{}", s.name);
        write_group(&mut out, &s.gyr_rad_s[i], 6);
        write_group(&mut out, &s.acc_m_s2[i], 5);
        write_group(&mut out, &s.mag_ut[i], 3);
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::segment::Segment;
    use crate::session::device::DeviceSettings;
    use crate::session::meta::{SensorInfo, Subject};

    fn meta() -> SessionMeta {
        let sensor = |name: &str, segment| SensorInfo { name: name.into(), segment, device: DeviceSettings::paper() };
        SessionMeta {
            subject: Subject { upperarm_length_m: 0.3, forearm_length_m: 0.26, hand_length_m: 0.18, shoulder_width_m: 0.36 },
            sensors: vec![sensor("torso", Segment::Torso), sensor("lua", Segment::from_name("left_upperarm").unwrap())],
            phases: vec![],
        }
    }

    #[test]
    fn round_trips_with_empty_groups() {
        let mut a = ImuSeries::new("torso");
        a.push(0, [0.1, -0.2, 0.3], [0.0, 0.0, 9.81], [20.0, 1.5, -40.2]);
        a.push(10_000, [0.1, -0.2, 0.3], [0.0, 0.0, 9.81], [f64::NAN; 3]);
        let mut b = ImuSeries::new("lua");
        b.push(5_000, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]);
        let text = write_imu_csv(&[a.clone(), b.clone()]);
        assert!(text.lines().nth(2).unwrap().starts_with("5000,lua,"));
        assert!(text.lines().nth(3).unwrap().ends_with(",9.81000,,,"));
        let back = parse_imu_csv(text.as_bytes(), &meta()).unwrap();
        assert_eq!(back[0].t_us, a.t_us);
        assert!(back[0].mag_ut[1][0].is_nan());
        assert_eq!(back[1], b);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let head = "t_us,sensor,gx,gy,gz,ax,ay,az,mx,my,mz\n";
        let cases = [
            ("0,torso,0,0,0,0,0,9.8,1,2,3\n10,torso,0,x,0,0,0,9.8,1,2,3\n", "imu.csv line 3, field gy: expected a number, found \"x\""),
            ("10,torso,0,0,0,0,0,9.8,1,2,3\n5,torso,0,0,0,0,0,9.8,1,2,3\n", "imu.csv line 3, field t_us: rows out of time order"),
            ("0,rfa,0,0,0,0,0,9.8,1,2,3\n", "imu.csv line 2, field sensor: unknown sensor \"rfa\""),
            ("0,torso,0,0,0,0,0,9.8,1,,3\n", "imu.csv line 2, field my: empty"),
            ("0,torso,0,0,0,0,0,9.8\n", "imu.csv line 2: expected 11 fields, found 8"),
        ];
        for (body, want) in cases {
            let e = parse_imu_csv(format!("{head}{body}").as_bytes(), &meta()).unwrap_err();
            assert!(e.to_string().starts_with(want), "{e}");
        }
        let e = parse_imu_csv(b"t_us,sensor,gx\n", &meta()).unwrap_err();
        assert_eq!((e.line, e.field.as_deref()), (Some(1), Some("gy")));
    }
}
