//! The filter's parameters: physical, independent of the sample rate, one set for every use.
//!
//! Time constants are in seconds, thresholds in the unit of the quantity they bound. Each feature
//! has a named switch, so an ablation is a configuration (docs/orientation-hapsuit.md).

use crate::orientation::params::{flag, number, ParamInfo, ParamSet, ParamValue};
use crate::session::device::{PAPER_ACCEL_RANGE_M_S2, PAPER_GYRO_RANGE_RAD_S};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Tuning of [`super::HapsuitFilter`]. `Default` is the one set used everywhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HapsuitParams {
    /// Time constant [s] of the low-pass applied to the accelerometer in the gyroscope's inertial
    /// frame. Linear accelerations of a body that stays in a room average out over a few seconds
    /// in that frame, gravity does not. Default 2.5 s.
    pub tau_acc_s: f64,
    /// Time constant [s] with which the heading follows the calibrated magnetometer: the gyroscope
    /// (bias-corrected) drifts far less in that time than a room's field varies from place to
    /// place. Default 15 s.
    pub tau_mag_s: f64,

    /// Accelerometer full scale [m/s²]: a sample with an axis at or beyond 99 % of it is clipped,
    /// so its direction is wrong; no inclination correction is made from it. Default ±2 g, the
    /// paper's configuration of the MPU-9250 (Table 1).
    pub acc_range_m_s2: f64,
    /// Switch: handle saturated accelerometer samples as above (off: correct from them too).
    pub acc_saturation_enabled: bool,

    /// Gyroscope full scale [rad/s]: a rate at it (within 1.5 LSB of 16-bit quantisation, and no
    /// axis beyond it, which would show the device's range is wider) is clipped, so the rotation
    /// over that sample is not known. Default ±250 °/s, the paper's Table 1.
    pub gyr_range_rad_s: f64,
    /// Switch: recover after a rotation that is not known (a clipped rate, detected from
    /// `gyr_range_rad_s`, or one the caller reports: `OrientationEstimator::rotation_unknown`).
    /// The gyroscope's frame then no longer holds: the field model is started afresh and the
    /// inclination and heading follow the accelerometer and the magnetometer with the recovery
    /// time constants until they agree with the estimate again. Off: such samples are integrated
    /// as they are.
    pub recovery_enabled: bool,
    /// Time constant [s] of the accelerometer low-pass while recovering. Default 1 s.
    pub tau_acc_recovery_s: f64,
    /// Time constant [s] of the accelerometer low-pass, while recovering, in a quiet sample: the
    /// rate below `quiet_gyr_rad_s` and the specific force within `quiet_acc_m_s2` of gravity's
    /// strength (a pause between fast moves, when the accelerometer measures gravity alone).
    /// Default 0.05 s.
    pub tau_acc_quiet_s: f64,
    /// Quiet: rate below this [rad/s]. Default 0.5 rad/s.
    pub quiet_gyr_rad_s: f64,
    /// Quiet: specific force within this of gravity's strength [m/s²]. Default 0.5 m/s².
    pub quiet_acc_m_s2: f64,
    /// Time constant [s] of the heading while recovering. Default 0.5 s.
    pub tau_mag_recovery_s: f64,
    /// Recovery lasts at least this long after the last unknown rotation [s]. Default 1 s.
    pub recovery_min_s: f64,
    /// ... and until the magnetometer's heading agrees with the estimate's to within this [rad].
    /// Default 2°.
    pub recovery_agree_rad: f64,
    /// ... but at most this long [s] (a disturbed field may never agree). Default 5 s.
    pub recovery_max_s: f64,

    /// Switch: estimate the gyroscope bias while the sensor is at rest.
    pub rest_bias_enabled: bool,
    /// Switch: average the first rest samples' rate for the bias instead of following it with
    /// `tau_bias_rest_s`, so that a sensor just switched on, whose bias is unknown, has it from its
    /// first still phase (`gyro_bias`). Off by default: on recordings of a warmed-up sensor the
    /// slow follow is better (BROAD, 14 trials, mean total RMSE 1.99° off, 2.02° on).
    pub gyr_bias_from_power_on: bool,
    /// Switch: estimate the gyroscope bias in motion from the inclination and heading corrections.
    pub motion_bias_enabled: bool,
    /// Time constant [s] of the bias estimate at rest (the noise averaged over it). Default 10 s.
    pub tau_bias_rest_s: f64,
    /// Time constant [s] of the bias estimate in motion: how long a correction must persist before
    /// it is taken for a bias. Far longer than `tau_acc_s`, so the corrections that the residual
    /// linear acceleration causes do not look like bias; of the order of a MEMS gyroscope's
    /// thermal bias drift. Default 600 s.
    pub tau_bias_motion_s: f64,
    /// Largest bias the motion estimate may reach [rad/s] (a rest estimate may go further).
    /// Default 2 °/s.
    pub bias_max_motion_rad_s: f64,

    /// Time constant [s] of the low-pass that rest detection compares samples with. Default 0.5 s.
    pub rest_tau_s: f64,
    /// Rest: the gyroscope stays within this of its low-pass [rad/s]. Default 2 °/s.
    pub rest_gyr_rad_s: f64,
    /// Rest: the accelerometer stays within this of its low-pass [m/s²]. Default 0.5 m/s².
    pub rest_acc_m_s2: f64,
    /// Rest: for at least this long [s]. Default 1.5 s.
    pub rest_min_s: f64,

    /// Switch: use the magnetometer for heading at all (off: 6-axis filter).
    pub mag_enabled: bool,
    /// Switch: reject magnetometer samples that do not fit the field model.
    pub mag_rejection_enabled: bool,
    /// A sample is disturbed when its calibrated field, turned into the inertial frame, differs
    /// from the model field by more than this fraction of the field's strength (0.2: 20 % in
    /// strength or 11° in direction; a room's field varies by about ±10 % from place to place).
    /// Default 0.2.
    pub mag_residual_max: f64,

    /// Switch: online hard-iron calibration (off: the magnetometer is taken as calibrated).
    pub hard_iron_enabled: bool,
    /// Switch: learn the hard-iron offset freely from power-on (the first learning of
    /// `hard_iron`: for magnetometers whose offset is unknown and may be large, as a suit's are
    /// when it is switched on). Off: the readings are taken as calibrated until a lasting
    /// disturbance starts a relearning (recorded data from calibrated magnetometers).
    pub hard_iron_from_power_on: bool,
    /// Memory [s] of the hard-iron calibration: the forgetting time of its least-squares fit.
    /// Default 20 s.
    pub hard_iron_tau_s: f64,
    /// A disturbance that lasts this long [s] starts a new calibration (a magnet was attached or
    /// removed). Default 2 s.
    pub hard_iron_relearn_s: f64,
    /// After a relearning, offset and field are fitted together again once the sensor has turned
    /// this much within the fit's memory: the smallest eigenvalue of the rotation-diversity matrix
    /// I − M̄ᵀM̄ (0: one orientation only, 1: all orientations seen). Default 0.1.
    pub hard_iron_excitation_min: f64,
}

impl HapsuitParams {
    pub const DEFAULT: Self = Self {
        tau_acc_s: 2.5,
        tau_mag_s: 15.0,
        acc_range_m_s2: PAPER_ACCEL_RANGE_M_S2,
        acc_saturation_enabled: true,
        gyr_range_rad_s: PAPER_GYRO_RANGE_RAD_S,
        recovery_enabled: true,
        tau_acc_recovery_s: 1.0,
        tau_acc_quiet_s: 0.05,
        quiet_gyr_rad_s: 0.5,
        quiet_acc_m_s2: 0.5,
        tau_mag_recovery_s: 0.5,
        recovery_min_s: 1.0,
        recovery_agree_rad: 2.0 * DEG,
        recovery_max_s: 5.0,
        rest_bias_enabled: true,
        gyr_bias_from_power_on: false,
        motion_bias_enabled: true,
        tau_bias_rest_s: 10.0,
        tau_bias_motion_s: 600.0,
        bias_max_motion_rad_s: 2.0 * DEG,
        rest_tau_s: 0.5,
        rest_gyr_rad_s: 2.0 * DEG,
        rest_acc_m_s2: 0.5,
        rest_min_s: 1.5,
        mag_enabled: true,
        mag_rejection_enabled: true,
        mag_residual_max: 0.2,
        hard_iron_enabled: true,
        hard_iron_from_power_on: false,
        hard_iron_tau_s: 20.0,
        hard_iron_relearn_s: 2.0,
        hard_iron_excitation_min: 0.1,
    };

    /// The rest detector's thresholds (`rest::RestDetector`).
    pub fn rest(&self) -> super::rest::RestParams {
        super::rest::RestParams {
            tau_s: self.rest_tau_s,
            gyr_rad_s: self.rest_gyr_rad_s,
            acc_m_s2: self.rest_acc_m_s2,
            // The filter does not know its bias, and its deviation tests catch a turn.
            gyr_max_rad_s: f64::INFINITY,
            gravity_tol_m_s2: f64::INFINITY,
            min_s: self.rest_min_s,
        }
    }
}

impl Default for HapsuitParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}



const D: HapsuitParams = HapsuitParams::DEFAULT;

/// One entry of the table below.
const fn info(name: &'static str, doc: &'static str, default: ParamValue) -> ParamInfo {
    ParamInfo { name, doc, default }
}
const fn n(v: f64) -> ParamValue {
    ParamValue::Number(v)
}
const fn f(v: bool) -> ParamValue {
    ParamValue::Flag(v)
}

impl ParamSet for HapsuitParams {
    const METHOD: &'static str = "hapsuit";
    const INFO: &'static [ParamInfo] = &[
        info("tau_acc_s", "time constant of the accelerometer low-pass in the inertial frame [s]", n(D.tau_acc_s)),
        info("tau_mag_s", "time constant with which the heading follows the magnetometer [s]", n(D.tau_mag_s)),
        info("acc_range_m_s2", "accelerometer full scale [m/s²]; an axis at 99 % of it is saturated", n(D.acc_range_m_s2)),
        info("acc_saturation_enabled", "no inclination correction from saturated samples", f(D.acc_saturation_enabled)),
        info("gyr_range_rad_s", "gyroscope full scale [rad/s]; a rate at it is clipped", n(D.gyr_range_rad_s)),
        info("recovery_enabled", "after a clipped rate (or a rotation reported unknown), follow the accelerometer and magnetometer fast until they agree", f(D.recovery_enabled)),
        info("tau_acc_recovery_s", "time constant of the accelerometer low-pass while recovering [s]", n(D.tau_acc_recovery_s)),
        info("tau_acc_quiet_s", "time constant of the accelerometer low-pass in a quiet sample while recovering [s]", n(D.tau_acc_quiet_s)),
        info("quiet_gyr_rad_s", "quiet: rate below this [rad/s]", n(D.quiet_gyr_rad_s)),
        info("quiet_acc_m_s2", "quiet: specific force within this of gravity's strength [m/s²]", n(D.quiet_acc_m_s2)),
        info("tau_mag_recovery_s", "time constant of the heading while recovering [s]", n(D.tau_mag_recovery_s)),
        info("recovery_min_s", "recovery lasts at least this long after the last unknown rotation [s]", n(D.recovery_min_s)),
        info("recovery_agree_rad", "recovery ends once the magnetometer's heading agrees to within this [rad]", n(D.recovery_agree_rad)),
        info("recovery_max_s", "recovery lasts at most this long after the last unknown rotation [s]", n(D.recovery_max_s)),
        info("rest_bias_enabled", "gyroscope bias estimation at rest", f(D.rest_bias_enabled)),
        info("gyr_bias_from_power_on", "average the first rest samples for the gyroscope bias (a sensor just switched on)", f(D.gyr_bias_from_power_on)),
        info("motion_bias_enabled", "gyroscope bias estimation in motion, from the corrections", f(D.motion_bias_enabled)),
        info("tau_bias_rest_s", "time constant of the bias estimate at rest [s]", n(D.tau_bias_rest_s)),
        info("tau_bias_motion_s", "time constant of the bias estimate in motion [s]", n(D.tau_bias_motion_s)),
        info("bias_max_motion_rad_s", "largest bias the motion estimate may reach [rad/s]", n(D.bias_max_motion_rad_s)),
        info("rest_tau_s", "time constant of the low-pass rest detection compares with [s]", n(D.rest_tau_s)),
        info("rest_gyr_rad_s", "rest: gyroscope within this of its low-pass [rad/s]", n(D.rest_gyr_rad_s)),
        info("rest_acc_m_s2", "rest: accelerometer within this of its low-pass [m/s²]", n(D.rest_acc_m_s2)),
        info("rest_min_s", "rest: for at least this long [s]", n(D.rest_min_s)),
        info("mag_enabled", "use the magnetometer for heading (off: 6-axis)", f(D.mag_enabled)),
        info("mag_rejection_enabled", "reject magnetometer samples that do not fit the field model", f(D.mag_rejection_enabled)),
        info("mag_residual_max", "disturbed: calibrated field off the model by more than this fraction of its strength", n(D.mag_residual_max)),
        info("hard_iron_enabled", "online hard-iron calibration", f(D.hard_iron_enabled)),
        info("hard_iron_from_power_on", "learn the hard-iron offset freely from power-on (unknown, possibly large offsets)", f(D.hard_iron_from_power_on)),
        info("hard_iron_tau_s", "memory of the hard-iron fit [s]", n(D.hard_iron_tau_s)),
        info("hard_iron_relearn_s", "a disturbance this long [s] starts relearning the offset (magnet attached or removed)", n(D.hard_iron_relearn_s)),
        info("hard_iron_excitation_min", "turning after which offset and field are fitted together again (0..1, smallest eigenvalue of I − M̄ᵀM̄)", n(D.hard_iron_excitation_min)),
    ];

    fn set_known(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        let positive = |v| number(v, 0.0, true);
        match name {
            "tau_acc_s" => self.tau_acc_s = positive(value)?,
            "tau_mag_s" => self.tau_mag_s = positive(value)?,
            "acc_range_m_s2" => self.acc_range_m_s2 = positive(value)?,
            "acc_saturation_enabled" => self.acc_saturation_enabled = flag(value)?,
            "gyr_range_rad_s" => self.gyr_range_rad_s = positive(value)?,
            "recovery_enabled" => self.recovery_enabled = flag(value)?,
            "tau_acc_recovery_s" => self.tau_acc_recovery_s = positive(value)?,
            "tau_acc_quiet_s" => self.tau_acc_quiet_s = positive(value)?,
            "quiet_gyr_rad_s" => self.quiet_gyr_rad_s = positive(value)?,
            "quiet_acc_m_s2" => self.quiet_acc_m_s2 = positive(value)?,
            "tau_mag_recovery_s" => self.tau_mag_recovery_s = positive(value)?,
            "recovery_min_s" => self.recovery_min_s = number(value, 0.0, false)?,
            "recovery_agree_rad" => self.recovery_agree_rad = positive(value)?,
            "recovery_max_s" => self.recovery_max_s = positive(value)?,
            "rest_bias_enabled" => self.rest_bias_enabled = flag(value)?,
            "gyr_bias_from_power_on" => self.gyr_bias_from_power_on = flag(value)?,
            "motion_bias_enabled" => self.motion_bias_enabled = flag(value)?,
            "tau_bias_rest_s" => self.tau_bias_rest_s = positive(value)?,
            "tau_bias_motion_s" => self.tau_bias_motion_s = positive(value)?,
            "bias_max_motion_rad_s" => self.bias_max_motion_rad_s = number(value, 0.0, false)?,
            "rest_tau_s" => self.rest_tau_s = positive(value)?,
            "rest_gyr_rad_s" => self.rest_gyr_rad_s = positive(value)?,
            "rest_acc_m_s2" => self.rest_acc_m_s2 = positive(value)?,
            "rest_min_s" => self.rest_min_s = number(value, 0.0, false)?,
            "mag_enabled" => self.mag_enabled = flag(value)?,
            "mag_rejection_enabled" => self.mag_rejection_enabled = flag(value)?,
            "mag_residual_max" => self.mag_residual_max = positive(value)?,
            "hard_iron_enabled" => self.hard_iron_enabled = flag(value)?,
            "hard_iron_from_power_on" => self.hard_iron_from_power_on = flag(value)?,
            "hard_iron_tau_s" => self.hard_iron_tau_s = positive(value)?,
            "hard_iron_relearn_s" => self.hard_iron_relearn_s = positive(value)?,
            "hard_iron_excitation_min" => {
                let v = positive(value)?;
                if v >= 1.0 {
                    return Err(format!("expected a number in (0, 1), got {v}"));
                }
                self.hard_iron_excitation_min = v;
            }
            _ => unreachable!("from_params checks names against INFO"),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orientation::Params;

    #[test]
    fn the_info_table_lists_every_default_and_names_bad_settings() {
        let mut p = Params::new();
        for i in HapsuitParams::INFO {
            p.set(i.name, i.default);
        }
        assert_eq!(HapsuitParams::from_params(&p).unwrap(), HapsuitParams::default());
        let changed = HapsuitParams::from_params(&Params::new().with("tau_acc_s", 5.0).with("hard_iron_enabled", false)).unwrap();
        assert!(changed.tau_acc_s == 5.0 && !changed.hard_iron_enabled);
        let e = HapsuitParams::from_params(&Params::new().with("tau_acc_s", -1.0)).unwrap_err().to_string();
        assert!(e.contains("tau_acc_s") && e.contains("-1"), "{e}");
        let e = HapsuitParams::from_params(&Params::new().with("hard_iron_excitation_min", 1.5)).unwrap_err().to_string();
        assert!(e.contains("(0, 1)"), "{e}");
    }
}
