//! Mask-free segmentation: the points above the table split into objects by Euclidean
//! clustering (points closer than a tolerance belong together).

use std::collections::HashMap;

use nalgebra::Point3;

use crate::cloud::LabeledCloud;
use crate::plane::Plane;

/// Clustering settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterConfig {
    /// Points closer than this join the same cluster (m).
    pub tolerance: f32,
    /// Smaller clusters are dropped as noise.
    pub min_points: usize,
    /// Points lower than this above the table count as table (m).
    pub above_table: f32,
}

impl Default for ClusterConfig {
    /// 1.5 cm tolerance (edge dropouts open gaps of about a centimetre inside one object;
    /// loose scenes keep 2 cm between objects), 60 points, and the lowest 6 mm counted as
    /// table (flat plates and rings stand 1.2 cm tall; the inner floors of bowls and mugs
    /// above it join their walls).
    fn default() -> Self {
        Self {
            tolerance: 0.015,
            min_points: 60,
            above_table: 0.006,
        }
    }
}

/// Groups of indices into `points`, each a connected component under `tolerance`, largest
/// first; components under `min_points` are left out.
pub fn euclidean_clusters(
    points: &[Point3<f32>],
    tolerance: f32,
    min_points: usize,
) -> Vec<Vec<usize>> {
    let key = |p: &Point3<f32>| {
        [
            (p.x / tolerance).floor() as i32,
            (p.y / tolerance).floor() as i32,
            (p.z / tolerance).floor() as i32,
        ]
    };
    let mut cells: HashMap<[i32; 3], Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        cells.entry(key(p)).or_default().push(i);
    }
    let tol2 = tolerance * tolerance;
    let mut assigned = vec![false; points.len()];
    let mut clusters = Vec::new();
    for seed in 0..points.len() {
        if assigned[seed] {
            continue;
        }
        assigned[seed] = true;
        let mut members = vec![seed];
        let mut head = 0;
        while head < members.len() {
            let p = points[members[head]];
            head += 1;
            let [cx, cy, cz] = key(&p);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(ids) = cells.get(&[cx + dx, cy + dy, cz + dz]) else {
                            continue;
                        };
                        for &j in ids {
                            if !assigned[j] && (points[j] - p).norm_squared() <= tol2 {
                                assigned[j] = true;
                                members.push(j);
                            }
                        }
                    }
                }
            }
        }
        if members.len() >= min_points {
            clusters.push(members);
        }
    }
    clusters.sort_by_key(|c| std::cmp::Reverse(c.len()));
    clusters
}

/// Object instances of a cloud without a mask: points above the table, clustered.
pub fn segment_objects(
    cloud: &LabeledCloud,
    plane: &Plane,
    config: &ClusterConfig,
) -> Vec<Vec<Point3<f32>>> {
    object_clusters(&cloud.points, plane, config)
        .into_iter()
        .map(|c| c.into_iter().map(|i| cloud.points[i]).collect())
        .collect()
}

/// As [`segment_objects`], as indices into `points`.
pub fn object_clusters(
    points: &[Point3<f32>],
    plane: &Plane,
    config: &ClusterConfig,
) -> Vec<Vec<usize>> {
    let above: Vec<usize> = (0..points.len())
        .filter(|&i| plane.height(&points[i]) > config.above_table)
        .collect();
    let lifted: Vec<Point3<f32>> = above.iter().map(|&i| points[i]).collect();
    euclidean_clusters(&lifted, config.tolerance, config.min_points)
        .into_iter()
        .map(|c| c.into_iter().map(|i| above[i]).collect())
        .collect()
}
