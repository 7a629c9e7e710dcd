//! The replay: the recorded inputs through a new pipeline, its estimates recorded into a new file
//! and compared with the recorded ones (see the module documentation of `replay`).

use std::path::{Path, PathBuf};

use hapsuit_core::orientation::Method;
use hapsuit_proto::SuitKey;

use super::backend::RecordedRobot;
use super::compare::{compare, Comparison, Estimates};
use super::inputs::{Input, RecordedInputs};
use super::params::key_id;
use super::{read, ReplayError};
use crate::pipeline::run::apply;
use crate::pipeline::Pipeline;
use crate::recording::{Recorder, RecorderOptions};

/// How to replay.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// The orientation method; `None`: the recorded one.
    pub method: Option<Method>,
    /// The new recording (`NAME.mcap`).
    pub out: PathBuf,
}

/// What a replay did and found.
#[derive(Debug, Clone)]
pub struct ReplayReport {
    pub out: PathBuf,
    pub recorded_method: Method,
    pub method: Method,
    /// The recording was finished (not cut short by a crash or a kill).
    pub complete: bool,
    /// What a cut-short recording lost, said for the user; `None` for a finished one.
    pub note: Option<String>,
    pub datagrams: u64,
    pub ticks: u64,
    /// The parameters rebuilt from the recording differ from those recorded (a field this
    /// version does not know): the replay may differ for that reason.
    pub params_warning: Option<String>,
    pub comparison: Comparison,
}

fn bad(path: &Path, message: impl Into<String>) -> ReplayError {
    ReplayError::File { path: path.to_path_buf(), message: message.into() }
}

/// Replays the recording at `path` with the suit's `key`; `progress(done, total)` is called as the
/// inputs go through (every few thousand, and at the end).
pub fn replay(path: &Path, key: SuitKey, options: &ReplayOptions, progress: &mut dyn FnMut(u64, u64)) -> Result<ReplayReport, ReplayError> {
    let same_file = |a: &Path, b: &Path| a.canonicalize().ok().zip(b.canonicalize().ok()).is_some_and(|(a, b)| a == b);
    if same_file(path, &options.out) {
        return Err(bad(&options.out, "the replay's recording would overwrite the recording replayed: give another name"));
    }
    let recording = read(path)?;
    let recorded = RecordedInputs::from_recording(path, &recording)?;
    let run = &recorded.run;
    if run.ticks_before > 0 || run.boards_before > 0 {
        return Err(bad(path, format!("the recording began after the pipeline had run {} ticks with {} boards: it cannot be replayed from its start (it can be exported)", run.ticks_before, run.boards_before)));
    }
    let given = key_id(&key);
    if given != run.key_id {
        return Err(bad(path, format!("recorded with the suit key whose id is {}, but the key given has id {given} (give the recorded suit's key: --suit NAME or --key FILE)", run.key_id)));
    }
    let mut params = run.params.clone();
    let recorded_method = params.method;
    let params_warning = (!run.defaulted.is_empty()).then(|| {
        format!("the recording is older than some settings, taken as their defaults (the replay may differ for that reason): {}", run.defaulted.join(", "))
    });
    params.method = options.method.unwrap_or(recorded_method);
    let method = params.method;
    let robot = RecordedRobot::new(recorded.robot.clone(), recorded.joint_names.clone());
    let pipeline_err = |source| ReplayError::Pipeline { path: path.to_path_buf(), source };
    let mut pipeline = Pipeline::new(params, key, run.session_seed, &recorded.urdf, Box::new(robot)).map_err(pipeline_err)?;
    let recorder = Recorder::create(&options.out, RecorderOptions::default()).map_err(|e| bad(&options.out, e.to_string()))?;
    pipeline.record_to(recorder, recorded.start_us, &recorded.urdf).map_err(pipeline_err)?;
    let total = recorded.inputs.len() as u64;
    let (mut datagrams, mut ticks) = (0u64, 0u64);
    for (i, input) in recorded.inputs.iter().enumerate() {
        match input {
            Input::Datagram { arrival_us, from, data } => {
                pipeline.datagram(data, *from, *arrival_us).map_err(pipeline_err)?;
                datagrams += 1;
            }
            // Through the live loop's own `apply`; a command the live pipeline carried out and
            // this one refuses means the replay has diverged.
            Input::Command { t_us, command } => {
                let reply = apply(&mut pipeline, command.clone(), *t_us);
                if !reply.ok {
                    return Err(bad(path, format!("input {i}: the recorded command {command:?} was refused on replay: {}", reply.message)));
                }
            }
            Input::Tick { t_us } => {
                pipeline.tick(*t_us).map_err(pipeline_err)?;
                // What the live loop would have sent (Welcomes, Pings, set-points) goes nowhere.
                pipeline.receiver.take_outgoing().for_each(drop);
                ticks += 1;
            }
        }
        if i % 4096 == 0 {
            progress(i as u64, total);
        }
    }
    progress(total, total);
    let out = pipeline.finish_recording().map_err(pipeline_err)?.expect("recording to the new file");
    let replayed = read(&out)?;
    let mut before = Estimates::from_recording(&recording).map_err(|m| bad(path, m))?;
    if let Some(t_us) = recorded.cut_at_us {
        before = before.before(t_us);
    }
    let after = Estimates::from_recording(&replayed).map_err(|m| bad(&out, m))?;
    let note = (!recording.complete).then(|| {
        let end_s = recorded.inputs.iter().rev().find_map(|x| match x {
            Input::Tick { t_us } => Some((t_us - recorded.start_us) as f64 * 1e-6),
            _ => None,
        });
        format!(
            "{}: cut short (no MCAP end: the run crashed or was killed); replayed up to its last flushed chunk: {ticks} ticks, {:.2} s{}{}",
            path.display(),
            end_s.unwrap_or(0.0),
            recording.damage.as_ref().map_or(String::new(), |d| format!("; reading stopped at: {d}")),
            if recorded.ticks_cut > 0 { format!("; {} tick(s) without the robot's state left out", recorded.ticks_cut) } else { String::new() },
        )
    });
    Ok(ReplayReport {
        out,
        recorded_method,
        method,
        complete: recording.complete,
        note,
        datagrams,
        ticks,
        params_warning,
        comparison: compare(&before, &after),
    })
}
