//! The receive stage: one datagram authenticated and decoded, each IMU sample through its
//! sensor's filter as it arrives (on the pipeline clock), a pinch device's report kept, a pinch
//! board's clutch press into the state machine.

use std::net::SocketAddr;

use hapsuit_proto::control::INPUT_CLUTCH;
use hapsuit_proto::Payload;

use super::super::boards::{haptic_side, imu_segment, side_index};
use super::super::engagement::Event;
use super::super::observer::Observed;
use super::{tell, Pipeline, PipelineError};
use crate::receiver::Incoming;
use crate::stats::Stage;

impl Pipeline {
    /// One datagram read at `arrival_us` on the pipeline clock.
    pub fn datagram(&mut self, bytes: &[u8], from: SocketAddr, arrival_us: i64) -> Result<Incoming, PipelineError> {
        tell(&mut self.recorder, arrival_us, Observed::Datagram { from, bytes })?;
        let t0 = self.stopwatch.now_ns();
        let incoming = self.receiver.datagram(bytes, from, arrival_us);
        self.latency.record(Stage::Decode, self.stopwatch.us_since(t0));
        if let Incoming::Data { board_id, packet, arrival_us, .. } = &incoming {
            match &packet.payload {
                Payload::Imu(imu) => {
                    let Some(seg) = imu_segment(*board_id) else { return Ok(incoming) };
                    let k = seg.index();
                    let t1 = self.stopwatch.now_ns();
                    tell(&mut self.recorder, *arrival_us, Observed::ImuSettings { sensor: k, settings: &imu.settings })?;
                    // A new session is a board that restarted: its stream (and clock) starts over.
                    if self.session[k] != packet.header.session {
                        self.session[k] = packet.header.session;
                        self.sensors[k].restart();
                    }
                    self.sensors[k].set_full_scale(&imu.settings);
                    let newest_board = imu.samples.as_slice().last().map_or(0, |s| s.t_us);
                    let mut used = false;
                    for s in imu.samples_si() {
                        let host = self.receiver.board_to_host_us(*board_id, s.t_us).unwrap_or_else(|| {
                            arrival_us - newest_board.saturating_sub(s.t_us) as i64
                        });
                        if self.sensors[k].feed(&s, host) {
                            used = true;
                            if let Some(e) = &self.sensors[k].newest {
                                tell(&mut self.recorder, host, Observed::ImuSample { sensor: k, sample: &s, q_earth_sensor: &e.q_earth_sensor })?;
                            }
                        }
                    }
                    if used {
                        self.arrival_us[k] = *arrival_us;
                        self.fresh[k] = true;
                    }
                    self.latency.record(Stage::Filter, self.stopwatch.us_since(t1));
                }
                Payload::Haptic(h) => {
                    if let (Some(side), Some(s)) = (haptic_side(*board_id), h.samples.as_slice().last()) {
                        let p = &mut self.pinch[side_index(side)];
                        p.x_f_m = Some(f64::from(s.x_f_um) * 1e-6);
                        if let [.., a, b] = h.samples.as_slice() {
                            p.v_f_m_s = f64::from(b.x_f_um - a.x_f_um) / (b.t_us.saturating_sub(a.t_us).max(1) as f64);
                        }
                        p.force_cmd_n = f64::from(s.force_cmd_mn) * 1e-3;
                    }
                }
                Payload::Heartbeat(hb) => {
                    // A pinch board's clutch button toggles its own side's arm, at the press;
                    // other boards have no clutch of an arm (spec/protocol.md).
                    let down = hb.inputs & INPUT_CLUTCH != 0;
                    let pressed = down && !self.clutch_down[usize::from(*board_id)];
                    self.clutch_down[usize::from(*board_id)] = down;
                    if let (true, Some(side)) = (pressed, haptic_side(*board_id)) {
                        self.engage_event(Event::Toggle(side));
                    }
                }
                _ => {}
            }
        }
        Ok(incoming)
    }
}
