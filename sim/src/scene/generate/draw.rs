//! Drawing a random object of the chosen families, at rest in an orientation it can stand in.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::candidate::{Candidate, candidate, resting_rotation};
use super::config::{DENSITY, FRICTION, GenerateConfig};
use super::settle::drop_onto_table;
use crate::error::{Result, SimError};
use crate::objects::MeshSpec;

/// A random object of `config`'s families with its mass and friction, turned to a resting
/// orientation by `turn`.
pub(super) fn draw(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
    turn: impl FnOnce(UnitQuaternion<f64>, &mut ChaCha8Rng) -> UnitQuaternion<f64>,
) -> Result<Candidate> {
    if config.families.is_empty() {
        return Err(SimError::Generation {
            reason: "no object family to draw from".into(),
        });
    }
    let family = config.families[rng.random_range(0..config.families.len())];
    let spec = family.sample(rng);
    let density = rng.random_range(DENSITY);
    let friction = rng.random_range(FRICTION);
    let rotation = resting_rotation(&spec, rng);
    let c = candidate(spec, density, friction, rotation, base)?;
    // The rounder families fall from any way up: let each come to rest alone first, so
    // that it lies still where it is placed instead of rolling into its neighbours.
    let rotation = if matches!(
        c.spec,
        MeshSpec::Superquadric { .. }
            | MeshSpec::Blob { .. }
            | MeshSpec::Polytope { .. }
            | MeshSpec::Union { .. }
    ) {
        let at = Isometry3::from_parts(
            Translation3::new(
                config.table.center[0],
                config.table.center[1],
                config.table.top_height + c.lift + 0.001,
            ),
            UnitQuaternion::identity(),
        );
        let rest = drop_onto_table(&config.table, &[(&c, at)])?;
        rest[0].rotation * c.rotation
    } else {
        c.rotation
    };
    let rotation = turn(rotation, rng);
    c.turned(rotation)
}
