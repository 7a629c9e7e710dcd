//! The virtual coupling law of eq. (17) and the passivity check of its gains.

use super::error::{require, HapticsError};

/// The device's port as the passivity analysis sees it: its physical damping at the finger and
/// the period of the loop that renders the force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DevicePort {
    /// b, the device's own viscous damping reflected to the finger [N·s/m].
    pub damping_n_s_per_m: f64,
    /// T, the haptic loop's period [s] (1 kHz: 0.001).
    pub period_s: f64,
}

/// Gains of the coupling, accepted only if passive on the device they were checked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingGains {
    pub k_h_n_per_m: f64,
    pub b_h_n_s_per_m: f64,
    /// |F| is saturated at this [N].
    pub f_max_n: f64,
}

impl CouplingGains {
    /// The paper's gains, every layer's default (the live pipeline, the offline teleoperation,
    /// the simulated pinch device): K_h = 2000 N/m, B_h = 0.3 N·s/m, |F| ≤ 10 N. Not yet checked
    /// against a device: pass them through [`CouplingGains::new`].
    pub const PAPER: CouplingGains = CouplingGains { k_h_n_per_m: 2000.0, b_h_n_s_per_m: 0.3, f_max_n: 10.0 };

    /// Checks the gains against the device: a sampled spring K_h with a damper B_h (velocity by
    /// backward difference) on a device of damping b at period T is passive iff
    /// b > K_h·T/2 + |B_h| (Colgate and Schenkel, 1997). Gains that fail are refused.
    pub fn new(k_h_n_per_m: f64, b_h_n_s_per_m: f64, f_max_n: f64, port: DevicePort) -> Result<Self, HapticsError> {
        require(k_h_n_per_m >= 0.0, "K_h [N/m]", "≥ 0 and finite", k_h_n_per_m)?;
        require(b_h_n_s_per_m.is_finite(), "B_h [N·s/m]", "finite", b_h_n_s_per_m)?;
        require(f_max_n > 0.0, "f_max [N]", "> 0 and finite", f_max_n)?;
        require(port.period_s > 0.0, "T [s]", "> 0 and finite", port.period_s)?;
        require(port.damping_n_s_per_m >= 0.0, "device damping b [N·s/m]", "≥ 0 and finite", port.damping_n_s_per_m)?;
        let needed = k_h_n_per_m * port.period_s / 2.0 + b_h_n_s_per_m.abs();
        if port.damping_n_s_per_m <= needed {
            return Err(HapticsError::NotPassive {
                k_h_n_per_m,
                b_h_n_s_per_m,
                b_device_n_s_per_m: port.damping_n_s_per_m,
                period_s: port.period_s,
                needed_n_s_per_m: needed,
                k_h_max_n_per_m: (2.0 * (port.damping_n_s_per_m - b_h_n_s_per_m.abs()) / port.period_s).max(0.0),
            });
        }
        Ok(Self { k_h_n_per_m, b_h_n_s_per_m, f_max_n })
    }
}

/// Eq. (17) with a gain scale s (the start-up ramp, 0..1) and saturation:
/// F = clamp(−s·K_h(x_f − x_g) − s·B_h(v_f − v_g), −f_max, f_max). Positive F pushes the fingers
/// apart (SPEC): a finger distance below the gripper's opening is pushed back open.
pub fn coupling_force(gains: &CouplingGains, gain_scale: f64, x_f_m: f64, v_f_m_s: f64, x_g_m: f64, v_g_m_s: f64) -> f64 {
    let f = -gain_scale * gains.k_h_n_per_m * (x_f_m - x_g_m) - gain_scale * gains.b_h_n_s_per_m * (v_f_m_s - v_g_m_s);
    f.clamp(-gains.f_max_n, gains.f_max_n)
}

/// The one-sided law of a contact: eq. (17)'s force limited to [0, f_max], since an object between
/// the gripper's fingers can only push them apart. The board runs it for set-points in `push` mode
/// (force reflection, [`super::reflect`]); at a touch it renders the contact, and when the finger
/// opens past the contact it lets go at once instead of pulling the fingers together.
pub fn push_force(gains: &CouplingGains, gain_scale: f64, x_f_m: f64, v_f_m_s: f64, x_g_m: f64, v_g_m_s: f64) -> f64 {
    coupling_force(gains, gain_scale, x_f_m, v_f_m_s, x_g_m, v_g_m_s).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PORT: DevicePort = DevicePort { damping_n_s_per_m: 2.0, period_s: 0.001 };

    #[test]
    fn passivity_boundary_is_b_equal_kt_over_2_plus_abs_b() {
        assert!(CouplingGains::new(2999.0, 0.5, 5.0, PORT).is_ok());
        let err = CouplingGains::new(3000.0, 0.5, 5.0, PORT).unwrap_err();
        assert!(matches!(err, HapticsError::NotPassive { k_h_max_n_per_m, .. } if (k_h_max_n_per_m - 3000.0).abs() < 1e-9));
        assert!(err.to_string().contains("must exceed K_h·T/2 + |B_h|"), "{err}");
        assert!(CouplingGains::new(1000.0, -1.6, 5.0, PORT).is_err());
        assert!(CouplingGains::new(-1.0, 0.0, 5.0, PORT).is_err());
        assert!(CouplingGains::new(100.0, 0.0, 0.0, PORT).is_err());
    }

    #[test]
    fn force_pushes_apart_when_fingers_close_past_the_gripper_and_saturates() {
        let g = CouplingGains::new(1000.0, 0.5, 5.0, PORT).unwrap();
        assert!((coupling_force(&g, 1.0, 0.049, 0.0, 0.050, 0.0) - 1.0).abs() < 1e-12);
        assert!((coupling_force(&g, 1.0, 0.050, -0.2, 0.050, 0.0) - 0.1).abs() < 1e-12);
        assert_eq!(coupling_force(&g, 1.0, 0.0, 0.0, 0.05, 0.0), 5.0);
        assert_eq!(coupling_force(&g, 1.0, 0.1, 0.0, 0.05, 0.0), -5.0);
        assert_eq!(coupling_force(&g, 0.0, 0.0, 1.0, 0.05, 0.0), 0.0);
    }

    #[test]
    fn push_force_is_eq_17_where_it_pushes_and_zero_where_it_would_pull() {
        let g = CouplingGains::new(1000.0, 0.5, 5.0, PORT).unwrap();
        assert_eq!(push_force(&g, 1.0, 0.049, 0.0, 0.050, 0.0), coupling_force(&g, 1.0, 0.049, 0.0, 0.050, 0.0));
        assert_eq!(push_force(&g, 1.0, 0.0, 0.0, 0.05, 0.0), 5.0);
        assert_eq!(push_force(&g, 1.0, 0.051, 0.0, 0.050, 0.0), 0.0);
        assert_eq!(push_force(&g, 1.0, 0.050, 0.3, 0.050, 0.0), 0.0);
    }
}
