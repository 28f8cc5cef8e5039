//! The three layouts: loose objects placed apart by rejection sampling, packed ones side by
//! side touching, and a pile dropped one above the other.

use nalgebra::{Isometry3, UnitQuaternion};
use parry3d::query;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::candidate::{Candidate, Placed};
use super::config::{EDGE_MARGIN, GenerateConfig, LOOSE_GAP, PILE_DROP, PILE_GAP};
use super::draw::draw;
use super::settle::drop_onto_table;
use crate::error::Result;

pub(super) fn place_loose(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    for _ in 0..config.objects {
        let c = draw(config, rng, base, |r, _| r)?;
        let mut ok = None;
        for _ in 0..300 {
            let hx = 0.5 * t.size[0] - EDGE_MARGIN - c.half[0];
            let hy = 0.5 * t.size[1] - EDGE_MARGIN - c.half[1];
            if hx <= 0.0 || hy <= 0.0 {
                break;
            }
            let x = t.center[0] + rng.random_range(-hx..hx) - c.offset[0];
            let y = t.center[1] + rng.random_range(-hy..hy) - c.offset[1];
            let pose = Isometry3::translation(x, y, t.top_height + c.lift + 0.001);
            let clear = apart(&placed, &c, &pose, LOOSE_GAP);
            if clear {
                ok = Some(pose);
                break;
            }
        }
        match ok {
            Some(pose) => placed.push((c, pose)),
            None => return Ok(None),
        }
    }
    Ok(Some(placed))
}

/// Whether `c` at `pose` keeps at least `gap` from every object `placed` (bodies not yet
/// turned: the hulls are of the rotated meshes).
fn apart(placed: &Placed, c: &Candidate, pose: &Isometry3<f64>, gap: f64) -> bool {
    placed.iter().all(|(other, other_pose)| {
        query::distance(pose, &c.hull, other_pose, &other.hull).is_ok_and(|d| d >= gap)
    })
}

/// A pile built one object at a time: each dropped from just above the pile so far, over a
/// random point of the drop square, and everything settled before the next.
pub(super) fn place_pile(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    for _ in 0..config.objects {
        let c = draw(config, rng, base, |r, _| r)?;
        let top = placed
            .iter()
            .flat_map(|(o, body)| {
                o.mesh
                    .vertices
                    .iter()
                    .map(move |v| (body * (o.rotation * v)).z)
            })
            .fold(t.top_height, f64::max);
        let x = t.center[0] + PILE_DROP * rng.random_range(-0.5..0.5) - c.offset[0];
        let y = t.center[1] + PILE_DROP * rng.random_range(-0.5..0.5) - c.offset[1];
        let z = top + c.lift + PILE_GAP;
        placed.push((c, Isometry3::translation(x, y, z)));
        let refs: Vec<(&Candidate, Isometry3<f64>)> = placed.iter().map(|(c, p)| (c, *p)).collect();
        let rest = drop_onto_table(t, &refs)?;
        for ((_, body), at_rest) in placed.iter_mut().zip(rest) {
            *body = at_rest;
        }
    }
    Ok(Some(placed))
}

pub(super) fn place_packed(
    config: &GenerateConfig,
    rng: &mut ChaCha8Rng,
    base: &std::path::Path,
) -> Result<Option<Placed>> {
    let t = &config.table;
    let mut placed: Placed = Vec::new();
    let y_min = t.center[1] - 0.5 * t.size[1] + EDGE_MARGIN;
    let y_max = t.center[1] + 0.5 * t.size[1] - EDGE_MARGIN;
    let x_far = t.center[0] + 0.5 * t.size[0] - EDGE_MARGIN;
    let mut row_x = t.center[0] + 0.05;
    let mut y = y_min;
    let mut row_depth: f64 = 0.0;
    for _ in 0..config.objects {
        // Packed objects stand square to the row, as on a shelf.
        let c = draw(config, rng, base, |r, rng| {
            let (roll, pitch, _) = r.euler_angles();
            let yaw = if rng.random_bool(0.5) {
                0.0
            } else {
                std::f64::consts::FRAC_PI_2
            };
            UnitQuaternion::from_euler_angles(roll, pitch, yaw)
        })?;
        let gap = rng.random_range(0.001..0.004);
        if y + 2.0 * c.half[1] > y_max {
            // Next row, behind the first.
            row_x -= row_depth + gap;
            y = y_min;
            row_depth = 0.0;
        }
        let x = row_x - c.half[0] - c.offset[0];
        if x - c.half[0] < t.center[0] - 0.5 * t.size[0] + EDGE_MARGIN || x + c.half[0] > x_far {
            return Ok(None);
        }
        let cy = y + c.half[1] - c.offset[1];
        let pose = Isometry3::translation(x, cy, t.top_height + c.lift + 0.001);
        y += 2.0 * c.half[1] + gap;
        row_depth = row_depth.max(2.0 * c.half[0]);
        placed.push((c, pose));
    }
    Ok(Some(placed))
}
