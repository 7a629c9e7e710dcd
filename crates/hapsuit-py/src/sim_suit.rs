//! `hapsuit._core.sim_suit`: runs the simulated suit (hapsuit-sim's `suit`) on its own thread,
//! without the GIL, until its duration passes or Python is interrupted (Ctrl-C stops it cleanly).

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use hapsuit_sim::imu::mpu9250::ErrorModel;
use hapsuit_faultproxy::impair::Impairment;
use hapsuit_simsuit::scene::Scene;
use hapsuit_simsuit::sight::{RobotView, Window};
use hapsuit_simsuit::sim_board_clock::SimBoardClock;
use hapsuit_simsuit::world::WorldConfig;
use hapsuit_simsuit::{run, SuitConfig, SuitReport};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;

use crate::convert::to_py;
use crate::errors::value_error;

/// `sim_suit`'s dict: the run's account, each board's counts flattened (`offered` is what the
/// network was handed).
#[derive(Serialize)]
struct ReportView<'a> {
    duration_s: f64,
    task_ik_error_m: f64,
    grasps: &'a [(String, f64, f64)],
    start_us: i64,
    task_start_s: Option<f64>,
    clutch_presses_s: &'a [f64],
    task_done: bool,
    boards: Vec<BoardView<'a>>,
}

#[derive(Serialize)]
struct BoardView<'a> {
    name: &'a str,
    board_id: u8,
    local_addr: String,
    clock_offset_us: f64,
    clock_drift_ppm: f64,
    samples: u64,
    data_packets: u64,
    offered: u64,
    lost: u64,
    lost_in_bursts: u64,
    duplicated: u64,
    reordered: u64,
    connections: u64,
    rx_ok: u64,
    rx_rejected: u64,
    setpoints: u64,
}

fn report_dict<'py>(py: Python<'py>, r: &SuitReport) -> PyResult<Bound<'py, PyDict>> {
    let boards = r
        .boards
        .iter()
        .map(|b| BoardView {
            name: &b.name,
            board_id: b.board_id,
            local_addr: b.local_addr.to_string(),
            clock_offset_us: b.clock.offset_us,
            clock_drift_ppm: b.clock.drift_ppm,
            samples: b.samples,
            data_packets: b.data_packets,
            offered: b.net.received,
            lost: b.net.lost,
            lost_in_bursts: b.net.lost_in_bursts,
            duplicated: b.net.duplicated,
            reordered: b.net.reordered,
            connections: b.connections,
            rx_ok: b.rx_ok,
            rx_rejected: b.rx_rejected,
            setpoints: b.setpoints,
        })
        .collect();
    let view = ReportView {
        duration_s: r.duration_s,
        task_ik_error_m: r.task_ik_error_m,
        grasps: &r.grasps,
        start_us: r.start_us,
        task_start_s: r.task_start_s,
        clutch_presses_s: &r.clutch_presses_s,
        task_done: r.task_done,
        boards,
    };
    Ok(to_py(py, &view)?.cast_into::<PyDict>()?)
}

/// What the operator sees of the robot, read from standard input: one [`RobotView`] per line of
/// JSON (spec/sim-suit.md, "Sight"), on its own thread. A line that is not one ends the reading,
/// said on standard error (the operator goes on unseeing).
fn look_through_stdin() -> Window {
    let window = Window::default();
    let shown = window.clone();
    std::thread::spawn(move || {
        for (n, line) in std::io::stdin().lines().enumerate() {
            let Ok(line) = line else { return };
            match serde_json::from_str::<RobotView>(&line) {
                Ok(view) => shown.show(view),
                Err(e) => {
                    eprintln!("hapsuit sim-suit: standard input, line {}: not a view of the robot: {e}", n + 1);
                    return;
                }
            }
        }
    });
    window
}

/// Runs the simulated suit against the host at `host:port` and returns its report (a dict).
#[pyfunction]
#[pyo3(signature = (*, host, port, key, scene_toml, urdf_text, seed = 1, clock_scale = 1.0, duration_s = None,
    loss = 0.0, burst_per_s = 0.0, burst_ms = 50.0, jitter_ms = 0.0, reorder = 0.0, reorder_ms = 25.0, duplicate = 0.0,
    clock_offset_ms = 5000.0, drift_ppm = 50.0, errors = "paper", truth = None, see_stdin = false))]
#[allow(clippy::too_many_arguments)]
fn sim_suit<'py>(
    py: Python<'py>,
    host: &str,
    port: u16,
    key: &[u8],
    scene_toml: &str,
    urdf_text: String,
    seed: u64,
    clock_scale: f64,
    duration_s: Option<f64>,
    loss: f64,
    burst_per_s: f64,
    burst_ms: f64,
    jitter_ms: f64,
    reorder: f64,
    reorder_ms: f64,
    duplicate: f64,
    clock_offset_ms: f64,
    drift_ppm: f64,
    errors: &str,
    truth: Option<PathBuf>,
    see_stdin: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let key: [u8; 32] = key.try_into().map_err(|_| PyValueError::new_err(format!("key: expected 32 bytes, got {}", key.len())))?;
    let host: SocketAddr = (host, port)
        .to_socket_addrs()
        .map_err(|e| PyValueError::new_err(format!("host {host}:{port}: {e}")))?
        .next()
        .ok_or_else(|| PyValueError::new_err(format!("host {host}:{port}: no address")))?;
    if let Some(d) = duration_s {
        if !(d.is_finite() && d > 0.0) {
            return Err(PyValueError::new_err(format!("duration_s: expected a number > 0, got {d}")));
        }
    }
    let errors = ErrorModel::by_name(errors).ok_or_else(|| PyValueError::new_err(format!("errors: expected paper or wide, got {errors:?}")))?;
    let config = SuitConfig {
        world: WorldConfig {
            seed,
            scene: Scene::from_toml(scene_toml).map_err(value_error)?,
            urdf_text,
            errors,
            clock_offset_max_ms: clock_offset_ms,
            drift_max_ppm: drift_ppm,
        },
        host,
        key: SuitKey::from_bytes(key),
        duration_s,
        impairments: Impairment { loss, burst_per_s, burst_ms, jitter_ms, reorder, reorder_ms, duplicate, delay_ms: 0.0 },
        truth,
        sight: see_stdin.then(look_through_stdin),
    };
    config.impairments.validate("network").map_err(PyValueError::new_err)?;
    let clock = Clock::scaled(clock_scale).map_err(value_error)?;
    let stop = Arc::new(AtomicBool::new(false));
    let thread_stop = stop.clone();
    let handle = std::thread::spawn(move || run(&config, &clock, &thread_stop));
    while !handle.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        if let Err(e) = py.check_signals() {
            stop.store(true, Ordering::Relaxed);
            let _ = py.detach(|| handle.join());
            return Err(e);
        }
    }
    let report = py.detach(|| handle.join()).map_err(|_| PyValueError::new_err("the simulated suit's thread panicked"))?;
    report_dict(py, &report.map_err(PyValueError::new_err)?)
}

/// The simulated operator's segment lengths for a seed [m]: (upper arm, forearm, hand, shoulder
/// width), what a user would measure and give the pipeline (`LivePipeline(lengths_m=...)`).
#[pyfunction]
fn sim_suit_subject_lengths(seed: u64) -> [f64; 4] {
    let s = hapsuit_simsuit::world::body_for_seed(seed).0.subject;
    [s.upperarm_length_m, s.forearm_length_m, s.hand_length_m, s.shoulder_width_m]
}

/// The simulation times [µs from the suit's start] at which a simulated board whose clock has
/// `clock_offset_us` and `clock_drift_ppm` (the suit's report) reads each of `board_us`: the
/// inverse of the boards' clock model, `SimBoardClock`.
#[pyfunction]
fn sim_board_time_us(board_us: Vec<f64>, clock_offset_us: f64, clock_drift_ppm: f64) -> Vec<f64> {
    let clock = SimBoardClock { offset_us: clock_offset_us, drift_ppm: clock_drift_ppm };
    board_us.into_iter().map(|b| clock.sim_us(b)).collect()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sim_suit_subject_lengths, m)?)?;
    m.add_function(wrap_pyfunction!(sim_board_time_us, m)?)?;
    m.add_function(wrap_pyfunction!(sim_suit, m)?)
}
