//! A sensor's device settings (SPEC.md: `[device.NAME]`, defaults the paper's Table 1) and the
//! detection of readings at full scale, which are clipped and so must not be trusted.

/// ±250 °/s, the paper's Table 1 gyroscope range [rad/s].
pub const PAPER_GYRO_RANGE_RAD_S: f64 = 250.0 * std::f64::consts::PI / 180.0;
/// ±2 g, the paper's Table 1 accelerometer range [m/s²].
pub const PAPER_ACCEL_RANGE_M_S2: f64 = 2.0 * crate::frames::GRAVITY_M_S2;
/// The AK8963's 14-bit resolution, the paper's Table 1 [µT per LSB].
pub const PAPER_MAG_LSB_UT: f64 = 0.6;

/// A device's full scales and resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeviceSettings {
    /// Gyroscope full scale, each axis ± [rad/s].
    pub gyro_range_rad_s: f64,
    /// Accelerometer full scale, each axis ± [m/s²].
    pub accel_range_m_s2: f64,
    /// Magnetometer resolution [µT per LSB].
    pub mag_lsb_ut: f64,
}

/// 1.5 LSB of 16-bit quantisation of `range`: how near full scale a clipped reading lies.
pub(crate) fn full_scale_margin(range: f64) -> f64 {
    1.5 * range / 32768.0
}

impl DeviceSettings {
    /// The paper's Table 1 settings: ±250 °/s, ±2 g, 0.6 µT/LSB.
    pub fn paper() -> Self {
        DeviceSettings { gyro_range_rad_s: PAPER_GYRO_RANGE_RAD_S, accel_range_m_s2: PAPER_ACCEL_RANGE_M_S2, mag_lsb_ut: PAPER_MAG_LSB_UT }
    }

    /// The MPU-9250's widest ranges, the alternative a user would pick for fast motion:
    /// ±2000 °/s, ±16 g.
    pub fn wide() -> Self {
        DeviceSettings {
            gyro_range_rad_s: 2000f64.to_radians(),
            accel_range_m_s2: 16.0 * crate::frames::GRAVITY_M_S2,
            mag_lsb_ut: PAPER_MAG_LSB_UT,
        }
    }

    /// By name: `paper` or `wide`.
    pub fn by_name(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(Self::paper()),
            "wide" => Some(Self::wide()),
            _ => None,
        }
    }

    /// True when any axis is at full scale: within 1.5 LSB of 16-bit quantisation of the range (a
    /// clipped reading is the largest count, ±32767 or −32768).
    fn at_full_scale(v: &[f64; 3], range: f64) -> bool {
        let margin = full_scale_margin(range);
        v.iter().any(|x| x.abs() >= range - margin)
    }

    /// True when an axis is at full scale and none is beyond it: a reading beyond the range shows
    /// that the device's range is wider than `range`, so nothing in it is taken as clipped (for a
    /// filter told a range that may not be the device's).
    pub fn clipped_at(v: &[f64; 3], range: f64) -> bool {
        let margin = full_scale_margin(range);
        Self::at_full_scale(v, range) && v.iter().all(|x| x.abs() <= range + margin)
    }

    pub fn gyro_saturated(&self, gyr_rad_s: &[f64; 3]) -> bool {
        Self::at_full_scale(gyr_rad_s, self.gyro_range_rad_s)
    }

    pub fn accel_saturated(&self, acc_m_s2: &[f64; 3]) -> bool {
        Self::at_full_scale(acc_m_s2, self.accel_range_m_s2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_scale_readings_are_saturated_and_others_not() {
        let d = DeviceSettings::paper();
        let lsb = d.gyro_range_rad_s / 32768.0;
        assert!(d.gyro_saturated(&[0.0, -32768.0 * lsb, 0.0]));
        assert!(d.gyro_saturated(&[32767.0 * lsb, 0.0, 0.0]));
        assert!(!d.gyro_saturated(&[32760.0 * lsb, 1.0, 0.0]));
        assert!(d.accel_saturated(&[0.0, 0.0, 19.6133]));
        assert!(!d.accel_saturated(&[9.8, 9.8, 9.8]));
        assert!(!DeviceSettings::wide().accel_saturated(&[0.0, 0.0, 19.6133]));
        assert_eq!(DeviceSettings::by_name("paper"), Some(d));
        // Beyond the range, the range told is not the device's: nothing is taken as clipped.
        assert!(DeviceSettings::clipped_at(&[32767.0 * lsb, 0.0, 0.0], d.gyro_range_rad_s));
        assert!(!DeviceSettings::clipped_at(&[32767.0 * lsb, 40000.0 * lsb, 0.0], d.gyro_range_rad_s));
    }
}
