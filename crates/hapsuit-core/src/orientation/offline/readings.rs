//! One sensor's recorded readings made ready for the offline estimator: the gyroscope bias off,
//! clipped accelerometer readings withheld (NaN: the filter then uses the gyroscope alone for
//! that sample, as it cannot tell a clipped direction from a true one), clipped rates rebuilt,
//! absent readings marked.

use nalgebra::Vector3;

use super::hermite::hermite;
use crate::session::device::{full_scale_margin, DeviceSettings};
use crate::session::imu_csv::ImuSeries;

pub struct Readings {
    pub device: DeviceSettings,
    /// The sampling instants [µs].
    pub t_us: Vec<i64>,
    /// The gyroscope, bias removed [rad/s]; an absent reading holds the last rate.
    pub gyr: Vec<Vector3<f64>>,
    /// The accelerometer [m/s²], NaN where clipped or absent.
    pub acc: Vec<Vector3<f64>>,
    /// The magnetometer [µT], raw (its offset is removed by the passes).
    pub mag: Vec<Option<Vector3<f64>>>,
    pub gyro_saturated: Vec<bool>,
    /// The gyroscope or the accelerometer clipped.
    pub saturated: Vec<bool>,
}

impl Readings {
    pub fn new(s: &ImuSeries, device: DeviceSettings, bias: Vector3<f64>) -> Readings {
        let n = s.len();
        let mut r = Readings {
            device,
            t_us: s.t_us.clone(),
            gyr: Vec::with_capacity(n),
            acc: Vec::with_capacity(n),
            mag: Vec::with_capacity(n),
            gyro_saturated: Vec::with_capacity(n),
            saturated: Vec::with_capacity(n),
        };
        let mut last_gyr = Vector3::zeros();
        for i in 0..n {
            let (g, a, m) = (s.gyr_rad_s[i], s.acc_m_s2[i], s.mag_ut[i]);
            let gyr_sat = g[0].is_finite() && device.gyro_saturated(&g);
            let acc_sat = a[0].is_finite() && device.accel_saturated(&a);
            let gyr = if g[0].is_finite() { Vector3::from(g) - bias } else { last_gyr };
            last_gyr = gyr;
            r.gyr.push(gyr);
            r.acc.push(if acc_sat || !a[0].is_finite() { Vector3::repeat(f64::NAN) } else { Vector3::from(a) });
            r.mag.push(m[0].is_finite().then(|| Vector3::from(m)));
            r.gyro_saturated.push(gyr_sat);
            r.saturated.push(gyr_sat || acc_sat);
        }
        r.reconstruct_clipped_rates(device.gyro_range_rad_s, &bias);
        r
    }

    pub fn len(&self) -> usize {
        self.t_us.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_us.is_empty()
    }

    /// A clipped rate is only a lower bound of the true one: on each axis, a run of clipped
    /// samples is replaced by the cubic Hermite curve through the unclipped rates and slopes on
    /// both sides (the rate is smooth, so it rises above the range and comes back), never below
    /// the clipped value.
    fn reconstruct_clipped_rates(&mut self, range_rad_s: f64, bias: &Vector3<f64>) {
        let n = self.gyr.len();
        let margin = full_scale_margin(range_rad_s);
        let t_us = &self.t_us;
        let t = |i: usize| t_us[i] as f64 * 1e-6;
        for axis in 0..3 {
            let clipped = |g: &Vector3<f64>| (g[axis] + bias[axis]).abs() >= range_rad_s - margin;
            let mut i = 0;
            while i < n {
                if !clipped(&self.gyr[i]) {
                    i += 1;
                    continue;
                }
                let a = i;
                while i < n && clipped(&self.gyr[i]) {
                    i += 1;
                }
                let b = i; // the run is a..b
                if a < 2 || b + 1 >= n {
                    continue;
                }
                let (g0, g1) = (self.gyr[a - 1][axis], self.gyr[b][axis]);
                let span = t(b) - t(a - 1);
                let s0 = (g0 - self.gyr[a - 2][axis]) / (t(a - 1) - t(a - 2)).max(1e-6) * span;
                let s1 = (self.gyr[b + 1][axis] - g1) / (t(b + 1) - t(b)).max(1e-6) * span;
                for k in a..b {
                    let h = hermite(g0, s0, g1, s1, (t(k) - t(a - 1)) / span);
                    let c = self.gyr[k][axis];
                    if h * c > 0.0 && h.abs() > c.abs() {
                        self.gyr[k][axis] = h;
                    }
                }
            }
        }
    }

    /// The mean accelerometer and offset-corrected magnetometer readings over `lo_us..=hi_us`
    /// (each `None` without a reading there).
    pub fn mean_between(&self, lo_us: i64, hi_us: i64, mag_offset_ut: &Vector3<f64>) -> (Option<Vector3<f64>>, Option<Vector3<f64>>) {
        let inside = |i: &usize| self.t_us[*i] >= lo_us && self.t_us[*i] <= hi_us;
        let acc: Vec<Vector3<f64>> = (0..self.len()).filter(inside).map(|i| self.acc[i]).filter(|a| a.x.is_finite()).collect();
        let mag: Vec<Vector3<f64>> = (0..self.len()).filter(inside).filter_map(|i| self.mag[i]).map(|m| m - mag_offset_ut).collect();
        let mean = |v: &[Vector3<f64>]| (!v.is_empty()).then(|| v.iter().sum::<Vector3<f64>>() / v.len() as f64);
        (mean(&acc), mean(&mag))
    }

    /// The mean accelerometer and (offset-corrected) magnetometer readings over the rest around
    /// sample i (`mask`), at most 10 samples each side.
    pub fn rest_window(&self, mask: &[bool], i: usize, mag_offset_ut: &Vector3<f64>) -> (Option<Vector3<f64>>, Option<Vector3<f64>>) {
        let (mut lo, mut hi) = (i, i);
        while lo > 0 && mask[lo - 1] && i - lo < 10 {
            lo -= 1;
        }
        while hi + 1 < mask.len() && mask[hi + 1] && hi - i < 10 {
            hi += 1;
        }
        self.mean_between(self.t_us[lo], self.t_us[hi], mag_offset_ut)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clipped_rate_peak_is_reconstructed_above_the_range() {
        // A bell-shaped rate peaking at 1.6× the range on x, clipped by the device.
        let device = DeviceSettings::paper();
        let range = device.gyro_range_rad_s;
        let mut s = ImuSeries::new("lfa");
        let truth: Vec<f64> = (0..100).map(|i| 1.6 * range * (-((i as f64 - 50.0) / 12.0).powi(2)).exp()).collect();
        for (i, g) in truth.iter().enumerate() {
            s.push(i as i64 * 10_000, [g.min(range), 0.1, 0.0], [0.0, 0.0, 9.8], [20.0, 0.0, -40.0]);
        }
        let r = Readings::new(&s, device, Vector3::zeros());
        assert!(r.gyro_saturated.iter().filter(|v| **v).count() > 10);
        let lost = |g: &dyn Fn(usize) -> f64| (0..100).map(|i| truth[i] - g(i)).sum::<f64>() * 0.01;
        let clipped = lost(&|i| truth[i].min(range));
        let rebuilt = lost(&|i| r.gyr[i].x);
        // The clipped rate misses ≈ 16° of rotation; the curve recovers about three quarters.
        assert!(clipped.to_degrees() > 15.0, "{}", clipped.to_degrees());
        assert!(rebuilt.abs() < 0.35 * clipped, "{} of {}", rebuilt.to_degrees(), clipped.to_degrees());
        assert!(r.gyr.iter().all(|g| g.y == 0.1));
    }
}
