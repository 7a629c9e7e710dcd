//! An IMU board: samples its MPU-9250 at 100 Hz on its own clock (magnetometer at 100 Hz too),
//! turns the simulated readings into the raw int16 registers the chip gives, and packs the
//! newest four into each IMU packet (spec/protocol.md, "IMU").

use std::collections::VecDeque;

use hapsuit_core::session::device::DeviceSettings;
use hapsuit_proto::imu::FLAG_MAG_FRESH;
use hapsuit_proto::{AccelRange, GyroRange, ImuPacket, ImuRawSample, ImuSettings, MagResolution, Window};

use super::sim_board_clock::SimBoardClock;
use hapsuit_sim::imu::exact::{exact_signals, EarthField};
use hapsuit_sim::imu::mpu9250::SensorErrors;
use hapsuit_sim::subject::{SubjectBody, Timeline};

/// Samples per IMU packet: the newest and the three before it.
pub const IMU_WINDOW: usize = 4;
/// The die temperature the simulated chips report [°C] → register (°C − 21)·333.87.
const TEMP_REGISTER: i16 = ((25.0 - 21.0) * 333.87) as i16;

/// The wire settings closest to a simulated device's ranges.
pub fn wire_settings(device: &DeviceSettings) -> ImuSettings {
    let gyro = [GyroRange::Dps250, GyroRange::Dps500, GyroRange::Dps1000, GyroRange::Dps2000];
    let accel = [AccelRange::G2, AccelRange::G4, AccelRange::G8, AccelRange::G16];
    let closest = |a: f64, b: f64| (a / b).ln().abs();
    let g = gyro.into_iter().min_by(|a, b| closest(a.range_rad_s(), device.gyro_range_rad_s).total_cmp(&closest(b.range_rad_s(), device.gyro_range_rad_s)));
    let a = accel.into_iter().min_by(|a, b| closest(a.range_m_s2(), device.accel_range_m_s2).total_cmp(&closest(b.range_m_s2(), device.accel_range_m_s2)));
    let mag_resolution = if device.mag_lsb_ut < 0.3 { MagResolution::Bits16 } else { MagResolution::Bits14 };
    ImuSettings { gyro_range: g.unwrap_or_default(), accel_range: a.unwrap_or_default(), mag_resolution, asa: [128; 3] }
}

fn counts(v: f64) -> i16 {
    v.round().clamp(-32768.0, 32767.0) as i16
}

/// The raw registers of SI readings in the sensor frame: the inverse of `ImuSettings::to_si`
/// (the AK8963's axes are the accelerometer's y, x, −z; ASA 128 is a factor of 1).
pub fn raw_sample(settings: &ImuSettings, t_board_us: u64, gyr_rad_s: [f64; 3], acc_m_s2: [f64; 3], mag_ut: [f64; 3]) -> ImuRawSample {
    let per_rad_s = settings.gyro_range.lsb_per_dps() * 180.0 / std::f64::consts::PI;
    let per_m_s2 = settings.accel_range.lsb_per_g() / 9.80665;
    let per_ut = 1.0 / settings.mag_resolution.ut_per_lsb();
    ImuRawSample {
        t_us: t_board_us,
        gyr: gyr_rad_s.map(|v| counts(v * per_rad_s)),
        acc: acc_m_s2.map(|v| counts(v * per_m_s2)),
        mag: [counts(mag_ut[1] * per_ut), counts(mag_ut[0] * per_ut), counts(-mag_ut[2] * per_ut)],
        temp: TEMP_REGISTER,
        flags: FLAG_MAG_FRESH,
    }
}

/// One IMU board.
#[derive(Debug, Clone)]
pub struct ImuBoard {
    /// Index of its sensor in the subject's body.
    pub sensor: usize,
    pub clock: SimBoardClock,
    pub settings: ImuSettings,
    errors: SensorErrors,
    window: VecDeque<ImuRawSample>,
    /// The next sampling instant on the board's clock [µs], every 10 ms.
    next_board_us: u64,
    pub period_us: u64,
    pub samples_taken: u64,
}

impl ImuBoard {
    pub fn new(sensor: usize, clock: SimBoardClock, errors: SensorErrors) -> Self {
        let period_us = (1e6 / errors.model.rate_hz).round() as u64;
        let next_board_us = clock.board_us(0.0).div_ceil(period_us) * period_us;
        Self { sensor, clock, settings: wire_settings(&errors.model.device), errors, window: VecDeque::new(), next_board_us, period_us, samples_taken: 0 }
    }

    /// Takes every sample due by simulation time `t_us`; returns the packet to send after the
    /// newest one, if any was taken.
    pub fn sample_until<R: rand::Rng>(&mut self, rng: &mut R, t_us: f64, body: &SubjectBody, timeline: &Timeline, field: &EarthField) -> Option<ImuPacket> {
        let mut fresh = false;
        while self.clock.sim_us(self.next_board_us as f64) <= t_us {
            let t_s = self.clock.sim_us(self.next_board_us as f64) * 1e-6;
            let exact = exact_signals(body, timeline, field, self.sensor, t_s);
            let (g, a, m) = self.errors.apply(rng, &exact, t_s);
            if self.window.len() == IMU_WINDOW {
                self.window.pop_front();
            }
            self.window.push_back(raw_sample(&self.settings, self.next_board_us, g, a, m));
            self.next_board_us += self.period_us;
            self.samples_taken += 1;
            fresh = true;
        }
        let samples = Window::from_slice(self.window.make_contiguous())?;
        fresh.then_some(ImuPacket { settings: self.settings, samples })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_registers_decode_back_to_the_readings() {
        let settings = wire_settings(&DeviceSettings::paper());
        let (g, a, m) = ([0.5, -1.0, 2.0], [1.0, -9.8, 3.0], [20.0, -5.0, -40.0]);
        let si = settings.to_si(&raw_sample(&settings, 10, g, a, m));
        let lsb_g = 1.0 / (settings.gyro_range.lsb_per_dps() * 180.0 / std::f64::consts::PI);
        for i in 0..3 {
            assert!((si.gyr_rad_s[i] - g[i]).abs() <= lsb_g);
            assert!((si.acc_m_s2[i] - a[i]).abs() <= 9.80665 / settings.accel_range.lsb_per_g());
            assert!((si.mag_ut.unwrap()[i] - m[i]).abs() <= settings.mag_resolution.ut_per_lsb());
        }
        assert!((si.temp_c - 25.0).abs() < 0.01);
    }
}
