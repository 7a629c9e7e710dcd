//! The workspace a CLIK step writes into, and what it reports.

use crate::robot::{ChainData, ChainModel};

/// Buffers of one chain's CLIK, sized once for the chain.
#[derive(Debug, Clone)]
pub struct ClikWorkspace {
    /// FK at the last q of a step; its Jacobian is the last iteration's (row-weighted after a damped step).
    pub data: ChainData,
    pub(crate) dq: Vec<f64>,
    pub(crate) q_lower: Vec<f64>,
    pub(crate) q_upper: Vec<f64>,
    pub(crate) locked: Vec<bool>,
    pub(crate) posture_dq: Vec<f64>,
}

impl ClikWorkspace {
    pub fn new(model: &ChainModel) -> Self {
        let n = model.dof();
        Self {
            data: ChainData::new(model),
            dq: vec![0.0; n],
            q_lower: vec![0.0; n],
            q_upper: vec![0.0; n],
            locked: vec![false; n],
            posture_dq: vec![0.0; n],
        }
    }
}

/// The outcome of one CLIK step: the residual pose error at the returned q, and whether a joint
/// limit was hit (damped: a joint was stopped at a position or velocity bound; paper: the result
/// lies outside the position limits, which that method does not enforce).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ClikReport {
    pub position_error_m: f64,
    pub rotation_error_rad: f64,
    pub limits_hit: bool,
    /// The damping λ² used in the last iteration (0 for the paper's method).
    pub damping: f64,
    /// Smallest singular value of J at the start of the step.
    pub sigma_min: f64,
}
