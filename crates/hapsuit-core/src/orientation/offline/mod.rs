//! The whole-session (acausal) estimate of one sensor's orientation, offline: a forward pass of
//! the method and a backward pass started from the forward pass's end, blended so that each
//! instant leans on the pass that has run longer since it last lost track (a gap, a clipped rate,
//! the record's start). As VQF keeps its offline filter apart from the online one, this module
//! only drives an online estimator (`orientation::build`) through its public interface.
//!
//! - [`readings`]: the readings made ready (bias off, clipped readings withheld, clipped rates
//!   rebuilt).
//! - [`pass`]: one pass, with the restart at rest after it lost track.
//! - [`hermite`]: the rate curve across lost or clipped samples.

pub mod hermite;
pub mod pass;
pub mod readings;

use nalgebra::UnitQuaternion;

pub use readings::Readings;

use crate::arm::slerp_shortest;
use crate::attitude::hapsuit::rest::{rest_mask, RestParams};
pub use pass::PassSettings;
use pass::{run_pass, Start};

use super::{Diagnostics, OrientationError};

/// The backward pass and the blend.
#[derive(Clone, Copy, Debug)]
pub struct SmoothParams {
    /// A pass that has tracked this long since it last lost track is as good as one that has
    /// tracked longer: the blend weighs two such passes alike [s].
    pub settle_s: f64,
    /// Where a pass that lost track may start again: at rest, where the accelerometer measures
    /// gravity alone (to ≈ 1°).
    pub rest: RestParams,
}

impl SmoothParams {
    /// The rest the passes restart at: the rate (bias removed) below 0.2 rad/s and the specific
    /// force within 0.15 m/s² of gravity (≈ 1°), for 0.1 s (a hand paused between fast moves);
    /// no low-pass tests (the absolute ones are tighter here, and a low-pass lags after a move).
    pub const REST: RestParams = RestParams {
        tau_s: 0.05,
        gyr_rad_s: f64::INFINITY,
        acc_m_s2: f64::INFINITY,
        gyr_max_rad_s: 0.2,
        gravity_tol_m_s2: 0.15,
        min_s: 0.1,
    };
}

/// What the estimate runs, starts from and blends.
pub struct OfflineSettings<'a> {
    pub pass: PassSettings<'a>,
    /// The window [µs] whose mean readings (at rest) set the forward pass's first orientation,
    /// rather than its first sample, which may lack a magnetometer reading (its heading would then
    /// be arbitrary, and a slow filter takes minutes to turn it round) or fall in a start-up
    /// transient.
    pub start_window_us: (i64, i64),
    /// The backward pass and the blend; `None`: the forward pass alone.
    pub smooth: Option<SmoothParams>,
}

/// The orientation `q_earth_sensor` at every sample of `r`, and the forward pass's diagnostics.
pub fn estimate(r: &Readings, s: &OfflineSettings<'_>) -> Result<(Vec<UnitQuaternion<f64>>, Diagnostics), OrientationError> {
    let mask = s.smooth.map(|p| rest_mask(&p.rest, &r.t_us, &r.gyr, &r.acc));
    let (acc, mag) = r.mean_between(s.start_window_us.0, s.start_window_us.1, &s.pass.mag_offset_ut);
    let (fwd, diagnostics) = run_pass(r, &s.pass, mask.as_deref(), false, Start::Readings(acc, acc.and(mag)))?;
    let Some(smooth) = s.smooth else { return Ok((fwd.q, diagnostics)) };
    let (bwd, _) = run_pass(r, &s.pass, mask.as_deref(), true, Start::Track(&fwd))?;
    let q = (0..fwd.q.len())
        .map(|i| {
            let w_forward = forward_weight((fwd.age_s[i], fwd.lost[i]), (bwd.age_s[i], bwd.lost[i]), smooth.settle_s);
            slerp_shortest(&bwd.q[i], &fwd.q[i], w_forward)
        })
        .collect();
    Ok((q, diagnostics))
}

/// The forward pass's weight in the blend at one instant, from each pass's (age, lost) (`Track`).
/// A pass's error after it lost track decays as its correction catches up, so the pass that has
/// run longer is much the better one: the weights go with the fourth power of the run times, a
/// smooth switch that still averages the two where they ran alike. Two passes that have both
/// tracked for `settle_s` count alike: their errors are then the filter's lag, of opposite signs
/// forward and backward, which the mean cancels. A pass that lost track and has not yet regained
/// it at a rest counts for a thousandth. Where both lost track (in a stretch of clipped rates),
/// the one that lost it more recently has missed less rotation, so the weights go the other way.
fn forward_weight((fwd_age_s, fwd_lost): (f64, bool), (bwd_age_s, bwd_lost): (f64, bool), settle_s: f64) -> f64 {
    let (a, b) = (fwd_age_s.max(0.0).powi(4), bwd_age_s.max(0.0).powi(4));
    let settled = |age: f64| age.clamp(0.0, settle_s).powi(4);
    let (wa, wb) = match (fwd_lost, bwd_lost) {
        (false, false) => (settled(fwd_age_s), settled(bwd_age_s)),
        (true, false) => (1e-3 * a, b),
        (false, true) => (a, 1e-3 * b),
        (true, true) => (b, a),
    };
    if wa + wb > 0.0 { wa / (wa + wb) } else { 0.5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blend_weighs_settled_passes_alike_and_a_pass_that_just_regained_track_little() {
        // Both tracking, one for 20 s, the other for 100 s: alike once both passed 4 s.
        assert_eq!(forward_weight((20.0, false), (100.0, false), 4.0), 0.5);
        // One regained track 1 s ago: the other, settled, dominates (1/257).
        let w = forward_weight((1.0, false), (100.0, false), 4.0);
        assert!(w > 0.0 && w < 0.004, "{w}");
        // Lost and not regained: a thousandth of the run-time weight; both lost: the more recent.
        assert!(forward_weight((50.0, true), (30.0, false), 4.0) < 0.01);
        assert!(forward_weight((0.5, true), (3.0, true), 4.0) > 0.99);
    }
}
