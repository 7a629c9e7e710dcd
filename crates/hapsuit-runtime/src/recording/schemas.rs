//! The `ros1msg` definitions of the recorded messages: the message's own fields, then each type it
//! uses after a line of 80 `=` and `MSG: package/Type` (the layout of ROS 1's full message
//! text, which rosbag and Foxglove read).

/// A message type and its full definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageSchema {
    pub name: &'static str,
    pub definition: &'static str,
}

macro_rules! sep {
    ($name:literal) => {
        concat!("\n================================================================================\nMSG: ", $name, "\n")
    };
}

macro_rules! header {
    () => {
        "uint32 seq\ntime stamp\nstring frame_id"
    };
}
macro_rules! vector3 {
    () => {
        "float64 x\nfloat64 y\nfloat64 z"
    };
}
macro_rules! quaternion {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w"
    };
}

pub const STRING: MessageSchema = MessageSchema {
    name: "std_msgs/String",
    definition: "string data",
};

pub const JOINT_STATE: MessageSchema = MessageSchema {
    name: "sensor_msgs/JointState",
    definition: concat!(
        "Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort",
        sep!("std_msgs/Header"),
        header!()
    ),
};

pub const IMU: MessageSchema = MessageSchema {
    name: "sensor_msgs/Imu",
    definition: concat!(
        "Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n",
        "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n",
        "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance",
        sep!("std_msgs/Header"),
        header!(),
        sep!("geometry_msgs/Quaternion"),
        quaternion!(),
        sep!("geometry_msgs/Vector3"),
        vector3!()
    ),
};

pub const MAGNETIC_FIELD: MessageSchema = MessageSchema {
    name: "sensor_msgs/MagneticField",
    definition: concat!(
        "Header header\ngeometry_msgs/Vector3 magnetic_field\nfloat64[9] magnetic_field_covariance",
        sep!("std_msgs/Header"),
        header!(),
        sep!("geometry_msgs/Vector3"),
        vector3!()
    ),
};

pub const TF_MESSAGE: MessageSchema = MessageSchema {
    name: "tf2_msgs/TFMessage",
    definition: concat!(
        "geometry_msgs/TransformStamped[] transforms",
        sep!("geometry_msgs/TransformStamped"),
        "Header header\nstring child_frame_id\nTransform transform",
        sep!("std_msgs/Header"),
        header!(),
        sep!("geometry_msgs/Transform"),
        "Vector3 translation\nQuaternion rotation",
        sep!("geometry_msgs/Vector3"),
        vector3!(),
        sep!("geometry_msgs/Quaternion"),
        quaternion!()
    ),
};

pub const HAPTIC_FORCE: MessageSchema = MessageSchema {
    name: "hapsuit_msgs/HapticForce",
    definition: concat!(
        "# One pinch device: the force on the fingers [N], positive pushing them apart,\n",
        "# the index-thumb distance x_f [m] and the gripper opening set-point x_g [m].\n",
        "Header header\nstring side\nfloat64 force_n\nfloat64 x_f_m\nfloat64 x_g_m",
        sep!("std_msgs/Header"),
        header!()
    ),
};

pub const RAW_PACKET: MessageSchema = MessageSchema {
    name: "hapsuit_msgs/RawPacket",
    definition: concat!(
        "# A datagram as received, before authentication: header.stamp is its arrival on the\n",
        "# pipeline clock, source the sender's address.\n",
        "Header header\nstring source\nuint8[] data",
        sep!("std_msgs/Header"),
        header!()
    ),
};

pub const POINT_STAMPED: MessageSchema = MessageSchema {
    name: "geometry_msgs/PointStamped",
    definition: concat!(
        "Header header\ngeometry_msgs/Point point",
        sep!("std_msgs/Header"),
        header!(),
        sep!("geometry_msgs/Point"),
        vector3!()
    ),
};

pub const TICK: MessageSchema = MessageSchema {
    name: "hapsuit_msgs/Tick",
    definition: concat!(
        "# One tick of the live pipeline at header.stamp (the body solver's instant): its index\n",
        "# since the recording began, and why the robot held at it (empty when it did not).\n",
        "Header header\nuint64 index\nstring hold",
        sep!("std_msgs/Header"),
        header!()
    ),
};

/// Every schema, for listing and tests.
pub const ALL: [MessageSchema; 9] = [
    STRING,
    JOINT_STATE,
    IMU,
    MAGNETIC_FIELD,
    TF_MESSAGE,
    HAPTIC_FORCE,
    RAW_PACKET,
    POINT_STAMPED,
    TICK,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_dependency_is_defined_once_and_headers_match() {
        for schema in ALL {
            let parts: Vec<&str> = schema
                .definition
                .split(&format!("\n{}\n", "=".repeat(80)))
                .collect();
            let mut defined = std::collections::HashSet::new();
            for part in &parts[1..] {
                let name = part
                    .lines()
                    .next()
                    .unwrap()
                    .strip_prefix("MSG: ")
                    .expect("MSG: line");
                assert!(defined.insert(name), "{} defines {name} twice", schema.name);
                if name == "std_msgs/Header" {
                    assert_eq!(part.split_once('\n').unwrap().1, header!());
                }
            }
            // Every non-builtin field type is one of the definitions.
            for line in parts
                .iter()
                .flat_map(|p| p.lines())
                .filter(|l| !l.starts_with('#') && !l.starts_with("MSG:"))
            {
                let ty = line
                    .split_whitespace()
                    .next()
                    .unwrap()
                    .trim_end_matches("[]")
                    .trim_end_matches("[9]");
                let builtin = ["uint8", "uint32", "uint64", "float64", "string", "time"].contains(&ty);
                let known = defined
                    .iter()
                    .any(|d| *d == ty || d.ends_with(&format!("/{ty}")));
                assert!(
                    builtin || known,
                    "{}: type {ty} is not defined",
                    schema.name
                );
            }
        }
    }
}
