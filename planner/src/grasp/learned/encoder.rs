//! A cloud encoder: one observation's cloud → first-level centres and features and a global
//! feature, computed once and read by every grasp the heads score.

use super::cloud_input::CloudInput;
use super::network::{Input, Network};
use crate::error::{PlannerError, Result};

/// One encoded cloud.
#[derive(Debug, Clone)]
pub struct Encoded {
    /// First-level centres, `s × 3`.
    pub centres: Vec<f32>,
    /// First-level features, `s × c`.
    pub features: Vec<f32>,
    /// Number of first-level centres.
    pub s: usize,
    /// Feature width.
    pub c: usize,
    /// The global feature.
    pub global: Vec<f32>,
}

fn as_i64(v: &[usize]) -> Vec<i64> {
    v.iter().map(|&i| i as i64).collect()
}

/// Runs `encoder` on `input`.
pub fn encode(encoder: &Network, input: &CloudInput) -> Result<Encoded> {
    let g = &input.groups;
    let (s1, s2) = (g.ctr1.len(), g.ctr2.len());
    let (k1, k2) = (g.idx1.len() / s1.max(1), g.idx2.len() / s2.max(1));
    let (ctr1, idx1, ctr2, idx2) = (
        as_i64(&g.ctr1),
        as_i64(&g.idx1),
        as_i64(&g.ctr2),
        as_i64(&g.idx2),
    );
    let out = encoder.run(&[
        Input::F32(&[input.n, input.features], &input.points),
        Input::I64(&[s1], &ctr1),
        Input::I64(&[s1, k1], &idx1),
        Input::I64(&[s2], &ctr2),
        Input::I64(&[s2, k2], &idx2),
    ])?;
    let [(_, centres), (shape, features), (_, global)]: [_; 3] =
        out.try_into().map_err(|o: Vec<_>| PlannerError::Model {
            path: encoder.name().into(),
            reason: format!("{} outputs, an encoder has 3", o.len()),
        })?;
    Ok(Encoded {
        centres,
        features,
        s: shape.first().copied().unwrap_or(0),
        c: shape.get(1).copied().unwrap_or(0),
        global,
    })
}
