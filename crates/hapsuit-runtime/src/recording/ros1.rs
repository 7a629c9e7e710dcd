//! ROS 1 serialisation (little-endian; strings and variable arrays prefixed by a u32 length,
//! fixed arrays not; `time` as u32 seconds and u32 nanoseconds) of the recorded messages. Each
//! function appends one message to `out`. Times are pipeline `t_us` (Unix µs on a real or scaled
//! clock).

/// One transform of a `tf2_msgs/TFMessage`: the pose of `child` in `parent`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTransform<'a> {
    pub parent: &'a str,
    pub child: &'a str,
    /// The child's origin in the parent frame [m].
    pub p_child_parent_m: [f64; 3],
    /// q_parent_child, `[w, x, y, z]` (it rotates child-frame vectors into the parent frame).
    pub q_parent_child_wxyz: [f64; 4],
}

/// One pinch device's haptic signals at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct HapticSample<'a> {
    pub side: &'a str,
    /// Force on the fingers [N], positive pushing them apart.
    pub force_n: f64,
    /// Index–thumb distance [m].
    pub x_f_m: f64,
    /// Gripper opening set-point [m].
    pub x_g_m: f64,
}

pub(super) fn u32_(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn f64_(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub(super) fn string(out: &mut Vec<u8>, s: &str) {
    u32_(out, s.len() as u32);
    out.extend_from_slice(s.as_bytes());
}

fn f64_array(out: &mut Vec<u8>, values: &[f64]) {
    u32_(out, values.len() as u32);
    values.iter().for_each(|&v| f64_(out, v));
}

/// ROS time of a pipeline time: seconds and nanoseconds (times before 1970 are clamped to 0).
pub fn ros_time(t_us: i64) -> (u32, u32) {
    let t_us = t_us.max(0);
    (
        (t_us / 1_000_000) as u32,
        ((t_us % 1_000_000) * 1000) as u32,
    )
}

/// `std_msgs/Header` (seq is left 0: MCAP messages carry their own sequence).
pub(super) fn header(out: &mut Vec<u8>, t_us: i64, frame_id: &str) {
    let (sec, nsec) = ros_time(t_us);
    u32_(out, 0);
    u32_(out, sec);
    u32_(out, nsec);
    string(out, frame_id);
}

pub(super) fn vector3(out: &mut Vec<u8>, v: [f64; 3]) {
    v.iter().for_each(|&c| f64_(out, c));
}

/// `geometry_msgs/Quaternion` is x, y, z, w: reordered from hapsuit's `[w, x, y, z]`.
pub(super) fn quaternion(out: &mut Vec<u8>, q_wxyz: [f64; 4]) {
    [q_wxyz[1], q_wxyz[2], q_wxyz[3], q_wxyz[0]]
        .iter()
        .for_each(|&c| f64_(out, c));
}

fn covariance(out: &mut Vec<u8>, first: f64) {
    f64_(out, first);
    (1..9).for_each(|_| f64_(out, 0.0));
}

/// `std_msgs/String`.
pub fn string_msg(out: &mut Vec<u8>, text: &str) {
    string(out, text);
}

/// `sensor_msgs/JointState`; `velocity` and `effort` may be empty (ROS's "not known").
pub fn joint_state(
    out: &mut Vec<u8>,
    t_us: i64,
    names: &[&str],
    position: &[f64],
    velocity: &[f64],
    effort: &[f64],
) {
    header(out, t_us, "");
    u32_(out, names.len() as u32);
    names.iter().for_each(|n| string(out, n));
    f64_array(out, position);
    f64_array(out, velocity);
    f64_array(out, effort);
}

/// `sensor_msgs/Imu` in the sensor's frame. Without an orientation estimate, the orientation's
/// covariance starts with −1 (ROS's "no orientation"); the other covariances are 0 ("unknown").
pub fn imu(
    out: &mut Vec<u8>,
    t_us: i64,
    frame_id: &str,
    q_earth_sensor_wxyz: Option<[f64; 4]>,
    gyr_rad_s: [f64; 3],
    acc_m_s2: [f64; 3],
) {
    header(out, t_us, frame_id);
    quaternion(out, q_earth_sensor_wxyz.unwrap_or([1.0, 0.0, 0.0, 0.0]));
    covariance(
        out,
        if q_earth_sensor_wxyz.is_some() {
            0.0
        } else {
            -1.0
        },
    );
    vector3(out, gyr_rad_s);
    covariance(out, 0.0);
    vector3(out, acc_m_s2);
    covariance(out, 0.0);
}

/// `sensor_msgs/MagneticField`, which is in tesla: µT × 1e-6.
pub fn magnetic_field(out: &mut Vec<u8>, t_us: i64, frame_id: &str, mag_ut: [f64; 3]) {
    header(out, t_us, frame_id);
    vector3(out, mag_ut.map(|b| b * 1e-6));
    covariance(out, 0.0);
}

/// `tf2_msgs/TFMessage`, every transform stamped `t_us`.
pub fn tf_message(out: &mut Vec<u8>, t_us: i64, transforms: &[FrameTransform]) {
    u32_(out, transforms.len() as u32);
    for t in transforms {
        header(out, t_us, t.parent);
        string(out, t.child);
        vector3(out, t.p_child_parent_m);
        quaternion(out, t.q_parent_child_wxyz);
    }
}

/// `hapsuit_msgs/HapticForce`.
pub fn haptic_force(out: &mut Vec<u8>, t_us: i64, h: &HapticSample) {
    header(out, t_us, "");
    string(out, h.side);
    f64_(out, h.force_n);
    f64_(out, h.x_f_m);
    f64_(out, h.x_g_m);
}

/// `geometry_msgs/PointStamped`.
pub fn point_stamped(out: &mut Vec<u8>, t_us: i64, frame_id: &str, p: [f64; 3]) {
    header(out, t_us, frame_id);
    vector3(out, p);
}

/// `hapsuit_msgs/Tick`: one tick of the pipeline, its index since the recording began and why the
/// robot held at it (empty: it did not).
pub fn tick(out: &mut Vec<u8>, t_us: i64, index: u64, hold: &str) {
    header(out, t_us, "");
    out.extend_from_slice(&index.to_le_bytes());
    string(out, hold);
}

/// `hapsuit_msgs/RawPacket`.
pub fn raw_packet(out: &mut Vec<u8>, arrival_us: i64, source: &str, data: &[u8]) {
    header(out, arrival_us, "");
    string(out, source);
    u32_(out, data.len() as u32);
    out.extend_from_slice(data);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn string_and_time_layout() {
        let mut out = Vec::new();
        string_msg(&mut out, "ab");
        assert_eq!(out, [2, 0, 0, 0, b'a', b'b']);
        assert_eq!(
            ros_time(1_700_000_000_123_456),
            (1_700_000_000, 123_456_000)
        );
        assert_eq!(ros_time(-5), (0, 0));
    }

    #[test]
    fn joint_state_byte_layout() {
        let mut out = Vec::new();
        joint_state(&mut out, 2_500_000, &["j"], &[1.0], &[], &[]);
        let mut expected = vec![0, 0, 0, 0, 2, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d, 0, 0, 0, 0]; // seq, 2 s, 5e8 ns, ""
        expected.extend([1, 0, 0, 0, 1, 0, 0, 0, b'j']);
        expected.extend([1, 0, 0, 0]);
        expected.extend(1.0f64.to_le_bytes());
        expected.extend([0; 8]); // two empty arrays
        assert_eq!(out, expected);
    }

    #[test]
    fn imu_and_tf_sizes_and_quaternion_order() {
        let mut out = Vec::new();
        imu(
            &mut out,
            0,
            "lua",
            Some([0.5, 0.1, 0.2, 0.3]),
            [0.0; 3],
            [0.0, 0.0, 9.81],
        );
        // header 12 + 4 + 3, quaternion 32, three covariances 216, two vectors 48.
        assert_eq!(out.len(), 19 + 32 + 216 + 48);
        let x = f64::from_le_bytes(out[19..27].try_into().unwrap());
        let w = f64::from_le_bytes(out[43..51].try_into().unwrap());
        assert_eq!((x, w), (0.1, 0.5));
        let mut out = Vec::new();
        let t = FrameTransform {
            parent: "torso",
            child: "lua",
            p_child_parent_m: [0.0, 0.18, 0.0],
            q_parent_child_wxyz: [1.0, 0.0, 0.0, 0.0],
        };
        tf_message(&mut out, 0, &[t.clone(), t]);
        assert_eq!(out.len(), 4 + 2 * ((12 + 4 + 5) + (4 + 3) + 24 + 32));
    }
}
