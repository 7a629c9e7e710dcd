//! `LivePipeline.snapshot()`'s dict (read by `hapsuit/commands/run.py` and the dashboard) as serde
//! view structs, turned into Python by the one conversion ([`crate::convert::to_py`]). Fixed-size
//! arrays are held as `Vec`s: serde writes `[T; N]` as a tuple, and the dict has always had lists
//! there; the latency figures stay tuples.

use hapsuit_core::arm::{Segment, Side};
use hapsuit_core::frames::quat_to_wxyz;
use hapsuit_runtime::pipeline::body::solve_arm;
use hapsuit_runtime::pipeline::prompt::step_name;
use hapsuit_runtime::pipeline::Pipeline;
use hapsuit_runtime::stats::Stage;
use hapsuit_sim::objects::pick_and_place_success;
use nalgebra::Vector3;
use serde::Serialize;

use crate::convert::Keyed;

/// An object the simulated robot's table started with, and where it is to go.
pub struct Placement {
    pub name: String,
    pub start_m: [f64; 3],
    pub target_xy_m: Option<[f64; 2]>,
}

/// `f(k, side)` keyed by the side's name, left then right.
fn per_side<V>(mut f: impl FnMut(usize, Side) -> V) -> Keyed<V> {
    Keyed(Side::BOTH.into_iter().enumerate().map(|(k, side)| (side.name(), f(k, side))).collect())
}

#[derive(Serialize)]
pub struct Snapshot {
    t_s: f64,
    ticks: u64,
    /// The newest tick's time; each board's clock then is `board_us_at_tick` (the simulation's
    /// truth is on the boards' clocks).
    tick_t_us: i64,
    hold: Option<String>,
    hold_ticks: u64,
    estop: bool,
    teleop: Teleop,
    robot: Robot,
    boards: Vec<Board>,
    sensors: Vec<Sensor>,
    calibration: Calibration,
    prompt: Prompt,
    latency_us: Keyed<(u64, u64, u64, u64)>,
    arms: Keyed<Arm>,
    safety_shortened: u64,
    objects: Vec<Object>,
}

/// Per arm: engaged, and why it holds (None while driven).
#[derive(Serialize)]
struct Teleop {
    engaged: Keyed<bool>,
    hold: Keyed<Option<String>>,
    estop: bool,
}

#[derive(Serialize)]
struct Robot {
    enabled: bool,
    error: Option<String>,
}

#[derive(Serialize)]
struct Board {
    id: u8,
    state: String,
    rate_hz: f64,
    accepted: u64,
    lost: u64,
    duplicated: u64,
    late: u64,
    stale: u64,
    rejected: u64,
    sessions: u32,
    battery_v: Option<f32>,
    last_seen_s: Option<f64>,
    clock_synced: bool,
    board_us_at_tick: Option<u64>,
    /// The clock map's error bound from the shortest round trip.
    clock_bound_us: Option<f64>,
    clock_drift_ppm: Option<f64>,
}

#[derive(Serialize)]
struct Sensor {
    segment: String,
    samples: u64,
    q_earth_sensor: Option<Vec<f64>>,
    age_s: Option<f64>,
    mag_disturbed: bool,
    mag_norm_ut: Option<f64>,
    magcal_progress: Option<f64>,
    q_torso_sensor: Option<Vec<f64>>,
}

#[derive(Serialize)]
struct Calibration {
    stage: &'static str,
    countdown_s: f64,
    progress: f64,
    message: Option<String>,
    attempt: u32,
    residual_rms_deg: Vec<(String, f64)>,
}

/// What the operator is asked for (spec/protocol.md, "Prompt"): the console prints it.
#[derive(Serialize)]
struct Prompt {
    step: &'static str,
    attempt: u8,
    sides: Vec<&'static str>,
}

/// An arm; `q_rad` and the gripper's figures are left out while the robot is in error (it reads
/// nothing: `robot.error` says why).
#[derive(Serialize)]
struct Arm {
    engaged: bool,
    wrist_torso_m: Option<Vec<f64>>,
    q_human_rad: Option<Vec<f64>>,
    /// The operator's arm now, held or not (the dashboard draws it whenever there is a
    /// calibration; `q_human_rad` is the teleoperation tick's, only while driving).
    q_human_live_rad: Option<Vec<f64>>,
    target_base_m: Option<Vec<f64>>,
    target_base_wxyz: Option<Vec<f64>>,
    q_cmd_rad: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    q_rad: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gripper_opening_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gripper_force_n: Option<f64>,
    pinch_x_f_m: Option<f64>,
    pinch_force_n: f64,
    setpoints_sent: u64,
    limit_hits: u64,
}

/// An object on the table; `start_m` for one placed at the start, and the placement figures for
/// one with a target.
#[derive(Serialize)]
struct Object {
    name: String,
    position_m: Vec<f64>,
    held_by: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    start_m: Option<Vec<f64>>,
    #[serde(flatten)]
    placement: Option<PlacementResult>,
}

#[derive(Serialize)]
struct PlacementResult {
    target_m: Vec<f64>,
    placement_error_m: f64,
    moved_m: f64,
    success: bool,
}

fn wxyz(q: &nalgebra::UnitQuaternion<f64>) -> Vec<f64> {
    quat_to_wxyz(q).to_vec()
}

/// The whole state at `now_us`.
pub fn snapshot(p: &mut Pipeline, now_us: i64, placements: &[Placement]) -> Snapshot {
    let tick_us = p.view.t_us;
    let ids: Vec<u8> = p.receiver.boards().keys().copied().collect();
    let boards = ids
        .into_iter()
        .map(|id| {
            let b = p.receiver.board_mut(id).unwrap();
            let s = b.stats.snapshot(now_us);
            let map = b.clock.map();
            Board {
                id,
                state: format!("{:?}", b.link.state()).to_lowercase(),
                rate_hz: s.rate_hz,
                accepted: s.accepted,
                lost: s.lost,
                duplicated: s.duplicated,
                late: s.late,
                stale: s.stale,
                rejected: s.rejected.total(),
                sessions: b.link.sessions(),
                battery_v: s.battery_v,
                last_seen_s: s.last_seen_us.map(|t| t as f64 * 1e-6),
                clock_synced: map.is_some(),
                board_us_at_tick: map.map(|m| m.host_to_board_us(tick_us)),
                clock_bound_us: map.map(|m| m.asymmetry_bound_us),
                clock_drift_ppm: map.map(|m| m.board_drift_ppm()),
            }
        })
        .collect();
    let q_torso_sensor = p.calibration.q_torso_sensor(&p.sensors);
    let magcal = p.calibration.magcal();
    let sensors = p
        .sensors
        .iter()
        .enumerate()
        .map(|(k, s)| Sensor {
            segment: Segment::ALL[k].name(),
            samples: s.samples,
            q_earth_sensor: s.newest.map(|n| wxyz(&n.q_earth_sensor)),
            age_s: s.newest.map(|n| (now_us - n.t_us) as f64 * 1e-6),
            mag_disturbed: s.mag_disturbed,
            mag_norm_ut: s.mag_norm_ut,
            magcal_progress: magcal[k],
            q_torso_sensor: q_torso_sensor[k].map(|q| wxyz(&q)),
        })
        .collect();
    let v = p.calibration.view();
    let calibration = Calibration {
        stage: v.stage,
        countdown_s: v.countdown_s,
        progress: v.progress,
        message: v.message,
        attempt: v.attempt,
        residual_rms_deg: v.residual_rms_deg.iter().map(|(s, r)| (s.name(), *r)).collect(),
    };
    let prompt = p.current_prompt();
    let prompt = Prompt {
        step: step_name(prompt.step),
        attempt: prompt.attempt,
        sides: Side::BOTH.into_iter().enumerate().filter(|(k, _)| prompt.sides & (1 << k) != 0).map(|(_, s)| s.name()).collect(),
    };
    let latency_us = Keyed(
        Stage::ALL
            .into_iter()
            .map(|stage| {
                let s = p.latency.summary(stage);
                (stage.name(), (s.count, s.p50_us, s.p99_us, s.max_us))
            })
            .collect(),
    );
    let state = p.backend.read_state().ok();
    let arms = per_side(|k, side| {
        let a = &p.teleop.arms[k];
        let read = state.as_ref().and_then(|s| s.arm(side));
        Arm {
            engaged: a.mapper.engaged,
            wrist_torso_m: p.view.wrist_torso_m[k].map(|w| w.to_vec()),
            q_human_rad: p.view.q_human_rad[k].map(|q| q.to_vec()),
            q_human_live_rad: p.calibration.result.as_ref().and_then(|c| solve_arm(&p.params.human[k], c, &p.sensors, now_us)).map(|r| r.q_rad.to_vec()),
            target_base_m: p.view.target_base_m[k].map(|t| t.to_vec()),
            target_base_wxyz: a.target_base.map(|t| wxyz(&t.rotation)),
            q_cmd_rad: a.q_cmd_rad.clone(),
            q_rad: read.map(|r| r.q_rad.clone()),
            gripper_opening_m: read.map(|r| r.gripper_opening_m),
            gripper_force_n: read.map(|r| r.gripper_force_n),
            pinch_x_f_m: p.pinch[k].x_f_m,
            pinch_force_n: p.pinch[k].force_cmd_n,
            setpoints_sent: p.pinch[k].setpoints_sent,
            limit_hits: a.limit_hits,
        }
    });
    let objects = p.backend.objects().into_iter().map(|(name, pos, held)| object(name, pos, held, placements)).collect();
    Snapshot {
        t_s: now_us as f64 * 1e-6,
        ticks: p.view.ticks,
        tick_t_us: tick_us,
        hold: p.view.hold.map(|h| h.describe()),
        hold_ticks: p.view.hold_ticks,
        estop: p.estop(),
        teleop: Teleop {
            engaged: per_side(|_, side| p.engagement.engaged(side)),
            hold: per_side(|_, side| p.engagement.hold(side).map(|h| h.describe())),
            estop: p.estop(),
        },
        robot: Robot { enabled: p.view.robot_enabled, error: p.engagement.robot_error().map(str::to_string) },
        boards,
        sensors,
        calibration,
        prompt,
        latency_us,
        arms,
        safety_shortened: p.teleop.safety_shortened,
        objects,
    }
}

/// An object at `pos` (held by `held`), with its placement's figures if it was placed.
fn object(name: String, pos: [f64; 3], held: Option<Side>, placements: &[Placement]) -> Object {
    let placed = placements.iter().find(|pl| pl.name == name);
    let placement = placed.and_then(|pl| {
        let [tx, ty] = pl.target_xy_m?;
        let (end, start) = (Vector3::from(pos), Vector3::from(pl.start_m));
        let target = Vector3::new(tx, ty, end.z);
        Some(PlacementResult {
            target_m: vec![tx, ty],
            placement_error_m: (end.xy() - target.xy()).norm(),
            moved_m: (end.xy() - start.xy()).norm(),
            success: held.is_none() && pick_and_place_success(&start, &end, &target),
        })
    });
    Object { name, position_m: pos.to_vec(), held_by: held.map(|s| s.name()), start_m: placed.map(|pl| pl.start_m.to_vec()), placement }
}
