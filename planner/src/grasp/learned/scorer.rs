//! A grasp scorer — the evaluator P(S | X_o, g), CollisionNet P(C | X, g) or a single-stage
//! P(S, ¬C | X, g): its encoder runs once per cloud, its head on batches of grasps.

use kinematics::gripper::Grasp;
use nalgebra::Point3;

use super::cloud_input::{CloudInput, centred_poses};
use super::clouds::{Cloud, Clouds};
use super::encoder::{Encoded, encode};
use super::manifest::{Manifest, model_error};
use super::network::{Input, Network};
use crate::error::Result;
use crate::grasp::quality::{BetweenFingers, GatePoints};
use crate::threads::{cores, dealt, in_shares};

/// Fewest grasps worth a thread of their own.
const MIN_SHARE: usize = 32;

/// A loaded scorer.
#[derive(Debug)]
pub struct Scorer {
    encoder: Network,
    head: Network,
    cloud: Cloud,
}

/// A scorer's encoding of one observation, ready for any number of grasps.
#[derive(Debug, Clone)]
pub struct ScoringContext<'a> {
    scorer: &'a Scorer,
    encoded: Encoded,
    centre: Point3<f32>,
    threads: usize,
}

impl Scorer {
    /// Loads the network `name` of `manifest`.
    pub fn load(manifest: &Manifest, name: &str) -> Result<Scorer> {
        let entry = manifest.model(name)?;
        let graph = |role: &str| {
            entry.files.get(role).ok_or_else(|| {
                model_error(
                    &manifest.dir.join("manifest.json"),
                    format!("{name} has no {role} graph"),
                )
            })
        };
        Ok(Scorer {
            encoder: Network::load(&manifest.dir, graph("encoder")?)?,
            head: Network::load(&manifest.dir, graph("head")?)?,
            cloud: Cloud::of(manifest, entry)?,
        })
    }

    /// Encodes the cloud this scorer reads from `clouds`.
    pub fn context<'a>(&'a self, clouds: &Clouds<'_>) -> Result<ScoringContext<'a>> {
        let input: CloudInput = clouds.input(&self.cloud);
        Ok(ScoringContext {
            scorer: self,
            encoded: encode(&self.encoder, &input)?,
            centre: clouds.centre,
            threads: cores(),
        })
    }
}

impl ScoringContext<'_> {
    /// The same context scoring on the calling thread only (for callers that split their own
    /// work over the cores).
    pub fn on_one_thread(&self) -> Self {
        Self {
            threads: 1,
            ..self.clone()
        }
    }

    /// As [`ScoringContext::score`], but 0 for the grasps the observed `object` points rule
    /// out (`quality`'s geometric score is 0: the target's points inside a finger or the palm,
    /// none between the pads, an object as wide as the opening less 1 cm); only the others
    /// are scored. The networks cannot tell such grasps from good ones to the last
    /// millimetre, and the refinement's chains would climb into them. The gate and the head
    /// run on the context's threads, a share of the batch each.
    pub fn gated(
        &self,
        quality: &BetweenFingers,
        object: &GatePoints,
        grasps: &[Grasp],
    ) -> Result<Vec<f64>> {
        self.split(grasps, |part| {
            let open: Vec<usize> = (0..part.len())
                .filter(|&i| quality.score(&part[i], object) > 0.0)
                .collect();
            let kept: Vec<Grasp> = open.iter().map(|&i| part[i]).collect();
            let mut p = vec![0.0; part.len()];
            for (&i, q) in open.iter().zip(self.score_batch(&kept)?) {
                p[i] = q;
            }
            Ok(p)
        })
    }

    /// The probability of each of `grasps` (world frame): the batch split over the context's
    /// threads, one head run per share.
    pub fn score(&self, grasps: &[Grasp]) -> Result<Vec<f64>> {
        self.split(grasps, |part| self.score_batch(part))
    }

    /// `work` on shares of `grasps`, one per thread (none smaller than `MIN_SHARE`), the
    /// grasps dealt out in turn (a batch holds several samplers' proposals one after the
    /// other, which pass the gate at different rates) and their results put back in order.
    fn split(
        &self,
        grasps: &[Grasp],
        work: impl Fn(&[Grasp]) -> Result<Vec<f64>> + Sync,
    ) -> Result<Vec<f64>> {
        let name = self.scorer.head.name();
        let parts = self.threads;
        if parts <= 1 || grasps.len() <= MIN_SHARE {
            return work(grasps);
        }
        let dealt = dealt(grasps.len(), parts);
        let shuffled: Vec<Grasp> = dealt.iter().map(|&i| grasps[i]).collect();
        let scores = in_shares(&shuffled, parts, MIN_SHARE, name, |_, part| work(part))?.concat();
        let mut out = vec![0.0; grasps.len()];
        for (&i, s) in dealt.iter().zip(scores) {
            out[i] = s;
        }
        Ok(out)
    }

    /// One head run over `grasps`.
    fn score_batch(&self, grasps: &[Grasp]) -> Result<Vec<f64>> {
        if grasps.is_empty() {
            return Ok(Vec::new());
        }
        let e = &self.encoded;
        let poses = centred_poses(grasps, &self.centre);
        let out = self.scorer.head.run(&[
            Input::F32(&[e.s, 3], &e.centres),
            Input::F32(&[e.s, e.c], &e.features),
            Input::F32(&[e.global.len()], &e.global),
            Input::F32(&[grasps.len(), 4, 4], &poses),
        ])?;
        let probability = out.into_iter().next().map(|(_, v)| v).unwrap_or_default();
        Ok(probability.into_iter().map(f64::from).collect())
    }
}
