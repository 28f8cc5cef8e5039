//! The paper's corrupted segmentation masks: salt-and-pepper noise on object boundaries, and
//! partially occluded objects merged with a neighbour.

use std::collections::HashMap;

use kinematics::camera::{Intrinsics, LabelImage};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::render::RenderScene;

/// How masks are corrupted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaskCorruption {
    /// Probability that a boundary pixel takes a neighbour's label or none.
    pub boundary_flip: f64,
    /// Objects with less than this visible fraction count as occluded.
    pub occluded_below: f64,
    /// Probability that an occluded object is merged into its most-bordering neighbour.
    pub merge: f64,
}

impl Default for MaskCorruption {
    fn default() -> Self {
        Self {
            boundary_flip: 0.3,
            occluded_below: 0.6,
            merge: 0.5,
        }
    }
}

const NEIGHBOURS: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];

impl MaskCorruption {
    /// Corrupts `labels` in place (deterministic for `seed`); `scene` and the camera give the
    /// unoccluded size of each object.
    pub fn apply(
        &self,
        labels: &mut LabelImage,
        scene: &RenderScene,
        intrinsics: &Intrinsics,
        camera: &Isometry3<f64>,
        seed: u64,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (w, h) = (labels.width as i64, labels.height as i64);
        let clean = labels.data.clone();
        let at = |u: i64, v: i64| clean[(v * w + u) as usize];
        // Occluded objects merge into the neighbour they border most.
        let mut visible: HashMap<u16, usize> = HashMap::new();
        let mut borders: HashMap<(u16, u16), usize> = HashMap::new();
        for v in 0..h {
            for u in 0..w {
                let l = at(u, v);
                if LabelImage::object_index(l).is_none() {
                    continue;
                }
                *visible.entry(l).or_default() += 1;
                for (du, dv) in NEIGHBOURS {
                    let (nu, nv) = (u + du, v + dv);
                    if nu >= 0 && nv >= 0 && nu < w && nv < h {
                        let n = at(nu, nv);
                        if n != l && LabelImage::object_index(n).is_some() {
                            *borders.entry((l, n)).or_default() += 1;
                        }
                    }
                }
            }
        }
        let mut merge_into: HashMap<u16, u16> = HashMap::new();
        let mut labels_sorted: Vec<u16> = visible.keys().copied().collect();
        labels_sorted.sort_unstable();
        for l in labels_sorted {
            let i = LabelImage::object_index(l).expect("object label");
            let full = scene.unoccluded_pixels(i, intrinsics, camera).max(1);
            let fraction = visible[&l] as f64 / full as f64;
            let neighbour = borders
                .iter()
                .filter(|((a, _), _)| *a == l)
                .max_by_key(|(pair, n)| (**n, pair.1))
                .map(|((_, b), _)| *b);
            if let Some(n) = neighbour
                && fraction < self.occluded_below
                && rng.random_bool(self.merge)
            {
                merge_into.insert(l, n);
            }
        }
        for (p, c) in labels.data.iter_mut().zip(&clean) {
            if let Some(n) = merge_into.get(c) {
                *p = *n;
            }
        }
        // Salt and pepper on boundaries.
        for v in 0..h {
            for u in 0..w {
                let l = at(u, v);
                let others: Vec<u16> = NEIGHBOURS
                    .iter()
                    .filter_map(|(du, dv)| {
                        let (nu, nv) = (u + du, v + dv);
                        (nu >= 0 && nv >= 0 && nu < w && nv < h).then(|| at(nu, nv))
                    })
                    .filter(|n| *n != l)
                    .collect();
                if !others.is_empty() && rng.random_bool(self.boundary_flip) {
                    let pick = rng.random_range(0..=others.len());
                    let new = others.get(pick).copied().unwrap_or(LabelImage::NONE);
                    labels.data[(v * w + u) as usize] =
                        merge_into.get(&new).copied().unwrap_or(new);
                }
            }
        }
    }
}
