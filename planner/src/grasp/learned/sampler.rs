//! The VAE grasp sampler: the target's cloud encoded once, then `n` latents from the prior
//! N(0, I) decoded in one batch into grasps.

use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::clouds::{Cloud, Clouds};
use super::encoder::encode;
use super::manifest::{Manifest, model_error};
use super::network::{Input, Network};
use crate::error::Result;

/// The opening the sampler's grasps start with (the hand fully open).
pub const OPEN: f64 = 0.08;

/// A loaded VAE sampler (its decoder p(g | X, z); the posterior is only for training).
#[derive(Debug)]
pub struct VaeSampler {
    encoder: Network,
    decoder: Network,
    cloud: Cloud,
    latent: usize,
}

/// `n × dim` standard normal samples (Box–Muller on a seeded ChaCha8).
fn normal(n: usize, dim: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n * dim)
        .map(|_| {
            let u: f64 = 1.0 - rng.random::<f64>();
            let v: f64 = rng.random();
            ((-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()) as f32
        })
        .collect()
}

impl VaeSampler {
    /// Loads the sampler `name` of `manifest`.
    pub fn load(manifest: &Manifest, name: &str) -> Result<VaeSampler> {
        let entry = manifest.model(name)?;
        let missing = |what: &str| {
            model_error(
                &manifest.dir.join("manifest.json"),
                format!("{name}: no {what}"),
            )
        };
        let dec = entry
            .files
            .get("decoder")
            .ok_or_else(|| missing("decoder graph"))?;
        let latent = dec
            .inputs
            .iter()
            .find(|i| i.name == "z")
            .and_then(|i| i.shape.get(1))
            .and_then(|d| d.as_u64())
            .ok_or_else(|| missing("latent size on the decoder's z input"))?
            as usize;
        Ok(VaeSampler {
            encoder: Network::load(
                &manifest.dir,
                entry
                    .files
                    .get("encoder")
                    .ok_or_else(|| missing("encoder graph"))?,
            )?,
            decoder: Network::load(&manifest.dir, dec)?,
            cloud: Cloud::of(manifest, entry)?,
            latent,
        })
    }

    /// `n` grasps (world frame, fully open) decoded from seeded prior latents, one batch.
    pub fn sample(&self, clouds: &Clouds<'_>, n: usize, seed: u64) -> Result<Vec<Grasp>> {
        if n == 0 {
            return Ok(Vec::new());
        }
        let encoded = encode(&self.encoder, &clouds.input(&self.cloud))?;
        let z = normal(n, self.latent, seed);
        let out = self.decoder.run(&[
            Input::F32(&[encoded.global.len()], &encoded.global),
            Input::F32(&[n, self.latent], &z),
        ])?;
        let (quats, trans) = match out.as_slice() {
            [(_, q), (_, t)] if q.len() == 4 * n && t.len() == 3 * n => (q, t),
            _ => {
                return Err(model_error(
                    std::path::Path::new(self.decoder.name()),
                    "the decoder's outputs are not (m × 4, m × 3)",
                ));
            }
        };
        let c = clouds.centre.coords.cast::<f64>();
        Ok(quats
            .chunks_exact(4)
            .zip(trans.chunks_exact(3))
            .map(|(q, t)| {
                let q = Quaternion::new(q[0], q[1], q[2], q[3]).cast::<f64>();
                let t = Vector3::new(t[0], t[1], t[2]).cast::<f64>() + c;
                Grasp {
                    pose: Isometry3::from_parts(
                        Translation3::from(t),
                        UnitQuaternion::from_quaternion(q),
                    ),
                    width: OPEN,
                }
            })
            .collect())
    }
}
