//! The mapping between the operator's finger distance and the gripper's opening.

use super::error::{require, HapticsError};

/// Linear, both ways: the finger distance range [finger_closed, finger_open] maps onto the gripper
/// opening range [gripper_closed, gripper_open] (each end onto the same end), clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerGripperMap {
    pub finger_closed_m: f64,
    pub finger_open_m: f64,
    pub gripper_closed_m: f64,
    pub gripper_open_m: f64,
}

impl FingerGripperMap {
    /// The default map, used wherever a run sets none: an index–thumb distance of 1–9 cm (inside
    /// the pinch device's 0.5–10 cm travel, spec/pinch_device.toml) onto the electric gripper's
    /// whole 0–10 cm opening.
    pub const DEFAULT: FingerGripperMap = FingerGripperMap { finger_closed_m: 0.01, finger_open_m: 0.09, gripper_closed_m: 0.0, gripper_open_m: 0.1 };

    pub fn new(finger_closed_m: f64, finger_open_m: f64, gripper_closed_m: f64, gripper_open_m: f64) -> Result<Self, HapticsError> {
        require(finger_open_m > finger_closed_m, "finger_open_m", "> finger_closed_m", finger_open_m)?;
        require(gripper_open_m > gripper_closed_m, "gripper_open_m", "> gripper_closed_m", gripper_open_m)?;
        Ok(Self { finger_closed_m, finger_open_m, gripper_closed_m, gripper_open_m })
    }

    /// Gripper opening per metre of finger distance.
    pub fn ratio(&self) -> f64 {
        (self.gripper_open_m - self.gripper_closed_m) / (self.finger_open_m - self.finger_closed_m)
    }

    pub fn finger_to_gripper(&self, x_f_m: f64) -> f64 {
        let x = x_f_m.clamp(self.finger_closed_m, self.finger_open_m);
        self.gripper_closed_m + (x - self.finger_closed_m) * self.ratio()
    }

    pub fn gripper_to_finger(&self, opening_m: f64) -> f64 {
        let g = opening_m.clamp(self.gripper_closed_m, self.gripper_open_m);
        self.finger_closed_m + (g - self.gripper_closed_m) / self.ratio()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_ends_onto_ends_and_inverts() {
        let m = FingerGripperMap::new(0.01, 0.09, 0.0, 0.1).unwrap();
        assert_eq!(m.finger_to_gripper(0.01), 0.0);
        assert!((m.finger_to_gripper(0.09) - 0.1).abs() < 1e-15);
        assert_eq!(m.finger_to_gripper(0.2), m.finger_to_gripper(0.09));
        assert!((m.gripper_to_finger(m.finger_to_gripper(0.037)) - 0.037).abs() < 1e-15);
        assert!(FingerGripperMap::new(0.09, 0.01, 0.0, 0.1).is_err());
        let d = FingerGripperMap::DEFAULT;
        assert_eq!(FingerGripperMap::new(d.finger_closed_m, d.finger_open_m, d.gripper_closed_m, d.gripper_open_m).unwrap(), d, "the default passes the checks");
    }
}
