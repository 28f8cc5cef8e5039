//! Clutter scene generation: seeded objects of the chosen families, with random masses and
//! frictions, at stable resting poses, placed by rejection sampling without
//! interpenetration (loose), side by side touching (packed, as on a shelf), or dropped one
//! above the other onto a small patch (a pile), then settled with rapier3d on their convex
//! pieces. The same configuration gives the same scene.

mod candidate;
mod config;
mod draw;
mod layouts;
mod settle;

pub use candidate::mesh_volume;
pub use config::{GenerateConfig, Layout, PILE_DROP};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::Scene;
use crate::error::{Result, SimError};
use layouts::{place_loose, place_packed, place_pile};
use settle::settle;

/// Generates a scene; an error when the objects do not fit on the table.
pub fn generate(config: &GenerateConfig) -> Result<Scene> {
    if config.objects == 0 || config.objects > 40 {
        return Err(SimError::Generation {
            reason: format!(
                "{} objects: between 1 and 40 fit on a table",
                config.objects
            ),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let base = std::path::PathBuf::from(".");
    for _attempt in 0..10 {
        let placed = match config.layout {
            Layout::Loose => place_loose(config, &mut rng, &base)?,
            Layout::Packed => place_packed(config, &mut rng, &base)?,
            Layout::Pile => place_pile(config, &mut rng, &base)?,
        };
        let Some(placed) = placed else { continue };
        if let Some(scene) = settle(config, placed)? {
            return Ok(scene);
        }
    }
    Err(SimError::Generation {
        reason: format!(
            "could not place {} objects on a {}×{} m table in 10 attempts",
            config.objects, config.table.size[0], config.table.size[1]
        ),
    })
}
