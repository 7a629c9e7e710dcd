//! A simulated robot world's table and objects as `visualization_msgs/MarkerArray` on
//! [`SCENE_TOPIC`] (ROS 1), which Foxglove's 3-D panel draws beside the robot from
//! `/robot_description`: the table a cube, each object a sphere or an upright cylinder at its
//! centre in the robot's base frame, drawn brighter while a gripper holds it. The shapes are the
//! caller's ([`SceneShapes`], e.g. the MuJoCo world's, as the dashboard's `robot.table` and
//! `robot.objects`); the positions are the world's at the instant written.

use serde::Deserialize;

use super::ros1::{header, quaternion, string, u32_, vector3};
use super::schemas::MessageSchema;
use super::writer::{Recorder, RecordingError};

/// The topic of the scene's markers.
pub const SCENE_TOPIC: &str = "/scene/markers";
/// The frame the markers are in: the URDF's root link (Baxter's `base`).
pub const BASE_FRAME: &str = "base";

/// `visualization_msgs/Marker`'s type values used here.
const CUBE: u32 = 1;
const SPHERE: u32 = 2;
const CYLINDER: u32 = 3;
/// The table's marker id; objects take 1, 2, … in the order given.
const TABLE_ID: u32 = 0;
/// Colours (r, g, b, a): the table wood-brown, the objects light, brighter while held.
const TABLE_RGBA: [f32; 4] = [0.55, 0.4, 0.25, 1.0];
const OBJECT_RGBA: [f32; 4] = [0.8, 0.85, 0.3, 0.9];
const HELD_RGBA: [f32; 4] = [1.0, 0.6, 0.1, 1.0];

pub const MARKER_ARRAY: MessageSchema = MessageSchema {
    name: "visualization_msgs/MarkerArray",
    definition: concat!(
        "visualization_msgs/Marker[] markers",
        sep!("visualization_msgs/Marker"),
        "uint8 ARROW=0\nuint8 CUBE=1\nuint8 SPHERE=2\nuint8 CYLINDER=3\nuint8 ADD=0\nuint8 DELETE=2\n",
        "Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n",
        "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nduration lifetime\nbool frame_locked\n",
        "geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\n",
        "bool mesh_use_embedded_materials",
        sep!("std_msgs/Header"),
        header!(),
        sep!("geometry_msgs/Pose"),
        "Point position\nQuaternion orientation",
        sep!("geometry_msgs/Point"),
        vector3!(),
        sep!("geometry_msgs/Quaternion"),
        quaternion!(),
        sep!("geometry_msgs/Vector3"),
        vector3!(),
        sep!("std_msgs/ColorRGBA"),
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a"
    ),
};

/// The table: its top's height, centre and half sizes in the base frame [m].
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TableShape {
    pub top_z_m: f64,
    pub centre_xy_m: [f64; 2],
    pub half_xy_m: [f64; 2],
    pub thickness_m: f64,
}

/// An object's shape: `sphere` (of `radius_m`) or an upright `cylinder`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Sphere,
    Cylinder,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct ObjectShape {
    pub name: String,
    pub shape: Shape,
    pub radius_m: f64,
    pub height_m: f64,
}

/// What the markers draw (the dashboard's `scene_objects` layout: `table`, `objects`; other
/// fields are ignored).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SceneShapes {
    pub table: Option<TableShape>,
    pub objects: Vec<ObjectShape>,
}

/// One marker: `id`, `type`, centre [m], scale (the full sizes) [m], colour.
fn marker(out: &mut Vec<u8>, t_us: i64, id: u32, kind: u32, p_m: [f64; 3], scale_m: [f64; 3], rgba: [f32; 4]) {
    header(out, t_us, BASE_FRAME);
    string(out, "scene");
    u32_(out, id);
    u32_(out, kind);
    u32_(out, 0); // ADD
    vector3(out, p_m);
    quaternion(out, [1.0, 0.0, 0.0, 0.0]);
    vector3(out, scale_m);
    rgba.iter().for_each(|c| out.extend_from_slice(&c.to_le_bytes()));
    u32_(out, 0); // lifetime 0 s 0 ns: until replaced
    u32_(out, 0);
    out.push(0); // frame_locked
    u32_(out, 0); // points
    u32_(out, 0); // colors
    string(out, "");
    string(out, "");
    out.push(0);
}

/// The scene's `MarkerArray` at `t_us`: the table (if given) and each object of `shapes` found in
/// `objects` (name, centre in the base frame [m], held by a gripper), in `shapes`' order.
pub fn marker_array(out: &mut Vec<u8>, t_us: i64, shapes: &SceneShapes, objects: &[(String, [f64; 3], bool)]) {
    let placed: Vec<_> = shapes
        .objects
        .iter()
        .enumerate()
        .filter_map(|(k, s)| objects.iter().find(|o| o.0 == s.name).map(|o| (k, s, o)))
        .collect();
    u32_(out, (placed.len() + usize::from(shapes.table.is_some())) as u32);
    if let Some(t) = &shapes.table {
        let centre = [t.centre_xy_m[0], t.centre_xy_m[1], t.top_z_m - t.thickness_m / 2.0];
        let scale = [2.0 * t.half_xy_m[0], 2.0 * t.half_xy_m[1], t.thickness_m];
        marker(out, t_us, TABLE_ID, CUBE, centre, scale, TABLE_RGBA);
    }
    for (k, s, (_, p_m, held)) in placed {
        let d = 2.0 * s.radius_m;
        let (kind, scale) = match s.shape {
            Shape::Sphere => (SPHERE, [d, d, d]),
            Shape::Cylinder => (CYLINDER, [d, d, s.height_m]),
        };
        marker(out, t_us, k as u32 + 1, kind, *p_m, scale, if *held { HELD_RGBA } else { OBJECT_RGBA });
    }
}

/// Writes the scene's markers on [`SCENE_TOPIC`] at `t_us`.
pub fn write_scene(rec: &mut Recorder, t_us: i64, shapes: &SceneShapes, objects: &[(String, [f64; 3], bool)]) -> Result<(), RecordingError> {
    let mut data = Vec::with_capacity(128 * (1 + shapes.objects.len()));
    marker_array(&mut data, t_us, shapes, objects);
    rec.write_ros1(SCENE_TOPIC, MARKER_ARRAY, t_us, &data)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shapes() -> SceneShapes {
        serde_json::from_str(
            r#"{"table": {"top_z_m": -0.25, "centre_xy_m": [0.75, 0.0], "half_xy_m": [0.45, 0.9], "thickness_m": 0.04},
                "objects": [{"name": "tennis_ball", "shape": "sphere", "radius_m": 0.0335, "height_m": 0.067, "p_m": [0, 0, 0]},
                            {"name": "glass", "shape": "cylinder", "radius_m": 0.035, "height_m": 0.1}]}"#,
        )
        .unwrap()
    }

    #[test]
    fn each_marker_has_its_fixed_length_and_the_objects_place() {
        let mut out = Vec::new();
        let ball = [0.62, -0.70, -0.2165];
        marker_array(&mut out, 1_000_000, &shapes(), &[("tennis_ball".into(), ball, true)]);
        // Count, then per marker: header (4 + 8 + 4 + 4 "base"), ns (4 + 5), id, type, action
        // (12), pose (56), scale (24), colour (16), lifetime (8), frame_locked (1), two empty
        // arrays (8), two empty strings (8), one bool (1).
        let one = 20 + 9 + 12 + 56 + 24 + 16 + 8 + 1 + 8 + 8 + 1;
        assert_eq!(u32::from_le_bytes(out[..4].try_into().unwrap()), 2, "the table and the one object placed");
        assert_eq!(out.len(), 4 + 2 * one);
        // The ball's marker: id 1, a sphere, at its centre, 67 mm across, the held colour.
        let m = &out[4 + one..];
        let word = |at: usize| u32::from_le_bytes(m[at..at + 4].try_into().unwrap());
        let float = |at: usize| f64::from_le_bytes(m[at..at + 8].try_into().unwrap());
        assert_eq!((word(29), word(33), word(37)), (1, SPHERE, 0));
        assert_eq!([float(41), float(49), float(57)], ball);
        assert!((float(97) - 0.067).abs() < 1e-12);
        assert_eq!(f32::from_le_bytes(m[121..125].try_into().unwrap()), HELD_RGBA[0]);
    }
}
