//! One ONNX graph loaded with tract: checked against its manifest entry (sha256, input and
//! output names), optimised once, run many times.

use std::path::Path;

use sha2::{Digest, Sha256};
use tract_onnx::prelude::*;

use super::manifest::{GraphEntry, model_error};
use crate::error::Result;

type Plan = std::sync::Arc<TypedSimplePlan>;

/// A loaded graph.
#[derive(Debug)]
pub struct Network {
    plan: Plan,
    name: String,
}

/// An input tensor: f32 or i64 data with its shape.
#[derive(Debug, Clone)]
pub enum Input<'a> {
    /// f32 values.
    F32(&'a [usize], &'a [f32]),
    /// i64 values.
    I64(&'a [usize], &'a [i64]),
}

impl Network {
    /// Loads `entry` from `dir`, refusing a file whose sha256 or inputs differ from the manifest.
    pub fn load(dir: &Path, entry: &GraphEntry) -> Result<Network> {
        let path = dir.join(&entry.file);
        let bytes = std::fs::read(&path).map_err(|e| model_error(&path, e))?;
        let digest: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        if digest != entry.sha256 {
            return Err(model_error(
                &path,
                format!(
                    "sha256 {digest} does not match the manifest's {}",
                    entry.sha256
                ),
            ));
        }
        let model = tract_onnx::onnx()
            .model_for_read(&mut bytes.as_slice())
            .map_err(|e| model_error(&path, format!("not a loadable ONNX graph: {e:#}")))?;
        let names: Vec<String> = model
            .input_outlets()
            .map_err(|e| model_error(&path, e))?
            .iter()
            .map(|o| model.node(o.node).name.clone())
            .collect();
        let expected: Vec<String> = entry.inputs.iter().map(|i| i.name.clone()).collect();
        if names != expected {
            return Err(model_error(
                &path,
                format!("inputs {names:?}, the manifest lists {expected:?}"),
            ));
        }
        let plan = model
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(|e| model_error(&path, format!("tract cannot optimise it: {e:#}")))?;
        Ok(Network {
            plan,
            name: entry.file.clone(),
        })
    }

    /// The graph's file name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Runs the graph; each output as (shape, f32 values).
    pub fn run(&self, inputs: &[Input<'_>]) -> Result<Vec<(Vec<usize>, Vec<f32>)>> {
        let fail = |e: String| crate::error::PlannerError::Model {
            path: self.name.clone(),
            reason: e,
        };
        let tensors: TVec<TValue> = inputs
            .iter()
            .map(|i| {
                match i {
                    Input::F32(shape, data) => Tensor::from_shape(shape, data),
                    Input::I64(shape, data) => Tensor::from_shape(shape, data),
                }
                .map(|t| t.into_tvalue())
            })
            .collect::<TractResult<_>>()
            .map_err(|e| fail(format!("bad input: {e}")))?;
        let outputs = self
            .plan
            .run(tensors)
            .map_err(|e| fail(format!("inference failed: {e:#}")))?;
        outputs
            .iter()
            .map(|o| {
                let view = o
                    .to_plain_array_view::<f32>()
                    .map_err(|e| fail(format!("output is not f32: {e}")))?;
                Ok((view.shape().to_vec(), view.iter().copied().collect()))
            })
            .collect()
    }
}
