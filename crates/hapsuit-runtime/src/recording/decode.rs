//! Reading back the ROS 1 messages [`super::ros1`] writes, for replay and export: the layout is
//! the same (little-endian, u32-prefixed strings and variable arrays, `time` as u32 s + u32 ns),
//! and a message too short for its fields is an error naming the field.

/// Why a message could not be read: which field, at which byte.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message} ({schema}, field {field}, byte {at})")]
pub struct DecodeError {
    pub schema: &'static str,
    pub field: &'static str,
    pub at: usize,
    pub message: String,
}

struct Cursor<'a> {
    data: &'a [u8],
    at: usize,
    schema: &'static str,
}

impl<'a> Cursor<'a> {
    fn new(data: &'a [u8], schema: &'static str) -> Self {
        Self { data, at: 0, schema }
    }

    fn err(&self, field: &'static str, message: impl Into<String>) -> DecodeError {
        DecodeError { schema: self.schema, field, at: self.at, message: message.into() }
    }

    fn bytes(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], DecodeError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.data.len());
        let Some(end) = end else {
            return Err(self.err(field, format!("message ends after {} bytes, {n} more needed", self.data.len())));
        };
        let out = &self.data[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.bytes(4, field)?.try_into().expect("4 bytes")))
    }

    fn u64(&mut self, field: &'static str) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.bytes(8, field)?.try_into().expect("8 bytes")))
    }

    fn f64(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        Ok(f64::from_le_bytes(self.bytes(8, field)?.try_into().expect("8 bytes")))
    }

    fn vector3(&mut self, field: &'static str) -> Result<[f64; 3], DecodeError> {
        Ok([self.f64(field)?, self.f64(field)?, self.f64(field)?])
    }

    fn string(&mut self, field: &'static str) -> Result<String, DecodeError> {
        let n = self.u32(field)? as usize;
        let b = self.bytes(n, field)?;
        String::from_utf8(b.to_vec()).map_err(|_| self.err(field, "not UTF-8"))
    }

    fn f64_array(&mut self, field: &'static str) -> Result<Vec<f64>, DecodeError> {
        let n = self.u32(field)? as usize;
        if n > self.data.len() / 8 {
            return Err(self.err(field, format!("array of {n} numbers is longer than the message")));
        }
        (0..n).map(|_| self.f64(field)).collect()
    }

    /// `std_msgs/Header`: the stamp as pipeline µs, and the frame id.
    fn header(&mut self) -> Result<(i64, String), DecodeError> {
        self.u32("header.seq")?;
        let sec = self.u32("header.stamp")?;
        let nsec = self.u32("header.stamp")?;
        let frame = self.string("header.frame_id")?;
        Ok((i64::from(sec) * 1_000_000 + i64::from(nsec / 1000), frame))
    }

    fn skip(&mut self, n: usize, field: &'static str) -> Result<(), DecodeError> {
        self.bytes(n, field).map(drop)
    }
}

/// `std_msgs/String`.
pub fn string_msg(data: &[u8]) -> Result<String, DecodeError> {
    Cursor::new(data, "std_msgs/String").string("data")
}

/// A `sensor_msgs/Imu` as [`super::ros1::imu`] writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuMsg {
    pub t_us: i64,
    pub frame_id: String,
    /// `[w, x, y, z]`; `None` when the message says "no orientation" (covariance −1).
    pub q_earth_sensor_wxyz: Option<[f64; 4]>,
    pub gyr_rad_s: [f64; 3],
    pub acc_m_s2: [f64; 3],
}

pub fn imu(data: &[u8]) -> Result<ImuMsg, DecodeError> {
    let mut c = Cursor::new(data, "sensor_msgs/Imu");
    let (t_us, frame_id) = c.header()?;
    let [x, y, z] = c.vector3("orientation")?;
    let w = c.f64("orientation")?;
    let known = c.f64("orientation_covariance")? != -1.0;
    c.skip(8 * 8, "orientation_covariance")?;
    let gyr_rad_s = c.vector3("angular_velocity")?;
    c.skip(9 * 8, "angular_velocity_covariance")?;
    let acc_m_s2 = c.vector3("linear_acceleration")?;
    Ok(ImuMsg { t_us, frame_id, q_earth_sensor_wxyz: known.then_some([w, x, y, z]), gyr_rad_s, acc_m_s2 })
}

/// `sensor_msgs/MagneticField`: (stamp [µs], field [µT]).
pub fn magnetic_field(data: &[u8]) -> Result<(i64, [f64; 3]), DecodeError> {
    let mut c = Cursor::new(data, "sensor_msgs/MagneticField");
    let (t_us, _) = c.header()?;
    Ok((t_us, c.vector3("magnetic_field")?.map(|b| b * 1e6)))
}

/// A `sensor_msgs/JointState`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointStateMsg {
    pub t_us: i64,
    pub names: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

pub fn joint_state(data: &[u8]) -> Result<JointStateMsg, DecodeError> {
    let mut c = Cursor::new(data, "sensor_msgs/JointState");
    let (t_us, _) = c.header()?;
    let n = c.u32("name")? as usize;
    if n > data.len() / 4 {
        return Err(c.err("name", format!("{n} names is more than the message holds")));
    }
    let names = (0..n).map(|_| c.string("name")).collect::<Result<_, _>>()?;
    Ok(JointStateMsg {
        t_us,
        names,
        position: c.f64_array("position")?,
        velocity: c.f64_array("velocity")?,
        effort: c.f64_array("effort")?,
    })
}

/// `geometry_msgs/PointStamped`: (stamp [µs], point).
pub fn point_stamped(data: &[u8]) -> Result<(i64, [f64; 3]), DecodeError> {
    let mut c = Cursor::new(data, "geometry_msgs/PointStamped");
    let (t_us, _) = c.header()?;
    Ok((t_us, c.vector3("point")?))
}

/// `hapsuit_msgs/RawPacket`: (arrival [µs], source address, the datagram).
pub fn raw_packet(data: &[u8]) -> Result<(i64, String, Vec<u8>), DecodeError> {
    let mut c = Cursor::new(data, "hapsuit_msgs/RawPacket");
    let (t_us, _) = c.header()?;
    let source = c.string("source")?;
    let n = c.u32("data")? as usize;
    Ok((t_us, source, c.bytes(n, "data")?.to_vec()))
}

/// `hapsuit_msgs/Tick`: (stamp [µs], index, hold reason or "").
pub fn tick(data: &[u8]) -> Result<(i64, u64, String), DecodeError> {
    let mut c = Cursor::new(data, "hapsuit_msgs/Tick");
    let (t_us, _) = c.header()?;
    Ok((t_us, c.u64("index")?, c.string("hold")?))
}

#[cfg(test)]
mod tests {
    use super::super::ros1;
    use super::*;

    /// Every message reads back as written, and a message cut short names its field.
    #[test]
    fn round_trips_what_ros1_writes() {
        let t = 1_765_000_000_123_456;
        let mut out = Vec::new();
        ros1::imu(&mut out, t, "lua", Some([0.5, 0.1, 0.2, 0.3]), [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]);
        let m = imu(&out).unwrap();
        assert_eq!((m.t_us, m.frame_id.as_str()), (t, "lua"));
        assert_eq!(m.q_earth_sensor_wxyz, Some([0.5, 0.1, 0.2, 0.3]));
        assert_eq!((m.gyr_rad_s, m.acc_m_s2), ([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]));
        out.clear();
        ros1::imu(&mut out, t, "lua", None, [0.0; 3], [0.0; 3]);
        assert_eq!(imu(&out).unwrap().q_earth_sensor_wxyz, None);
        let e = imu(&out[..out.len() - 80]).unwrap_err();
        assert_eq!(e.field, "linear_acceleration");
        assert!(e.to_string().contains("sensor_msgs/Imu"), "{e}");

        out.clear();
        ros1::joint_state(&mut out, t, &["a", "b"], &[0.1, -0.2], &[1.5, 2.5], &[]);
        let js = joint_state(&out).unwrap();
        assert_eq!((js.names, js.position, js.velocity, js.effort), (vec!["a".to_string(), "b".into()], vec![0.1, -0.2], vec![1.5, 2.5], vec![]));

        out.clear();
        ros1::magnetic_field(&mut out, t, "lua", [20.0, -3.0, 41.5]);
        let (tm, b) = magnetic_field(&out).unwrap();
        assert_eq!(tm, t);
        for (got, want) in b.iter().zip([20.0, -3.0, 41.5]) {
            assert!((got - want).abs() < 1e-12);
        }

        out.clear();
        ros1::point_stamped(&mut out, t, "torso", [0.1, 0.2, -0.3]);
        assert_eq!(point_stamped(&out).unwrap(), (t, [0.1, 0.2, -0.3]));
        out.clear();
        ros1::raw_packet(&mut out, t, "127.0.0.1:4000", &[9, 8, 7]);
        assert_eq!(raw_packet(&out).unwrap(), (t, "127.0.0.1:4000".to_string(), vec![9, 8, 7]));
        out.clear();
        ros1::tick(&mut out, t, 42, "emergency stop");
        assert_eq!(tick(&out).unwrap(), (t, 42, "emergency stop".to_string()));
        out.clear();
        ros1::string_msg(&mut out, "{}");
        assert_eq!(string_msg(&out).unwrap(), "{}");
        assert_eq!(string_msg(&[200, 0, 0, 0, b'x']).unwrap_err().field, "data");
    }
}
