//! Surface normals of a point cloud by principal components of each point's neighbours,
//! oriented towards the camera.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

/// Unit normals of `points` from their `k` nearest neighbours, each facing `viewpoint`.
pub fn estimate_normals(
    points: &[Point3<f32>],
    k: usize,
    viewpoint: &Point3<f32>,
) -> Vec<Vector3<f32>> {
    let k = k.clamp(3, points.len().max(3));
    let mut scratch: Vec<(f32, usize)> = Vec::with_capacity(points.len());
    points
        .iter()
        .map(|p| {
            scratch.clear();
            scratch.extend(
                points
                    .iter()
                    .enumerate()
                    .map(|(j, q)| ((q - p).norm_squared(), j)),
            );
            let kk = k.min(scratch.len());
            if kk < 3 {
                return (viewpoint - p).normalize();
            }
            scratch.select_nth_unstable_by(kk - 1, |a, b| a.0.total_cmp(&b.0));
            let nbrs = &scratch[..kk];
            let mean = nbrs
                .iter()
                .fold(Vector3::zeros(), |a, (_, j)| a + points[*j].coords)
                / kk as f32;
            let cov = nbrs.iter().fold(Matrix3::zeros(), |a, (_, j)| {
                let d = points[*j].coords - mean;
                a + d * d.transpose()
            });
            let eig = SymmetricEigen::new(cov);
            let (i, _) = eig.eigenvalues.argmin();
            let n = eig.eigenvectors.column(i).into_owned();
            let n = if n.dot(&(viewpoint - p)) < 0.0 { -n } else { n };
            n.try_normalize(1e-12).unwrap_or_else(Vector3::z)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_seen_from_above_has_upward_normals() {
        let pts: Vec<Point3<f32>> = (0..400)
            .map(|i| Point3::new((i % 20) as f32 * 0.01, (i / 20) as f32 * 0.01, 0.0))
            .collect();
        let n = estimate_normals(&pts, 12, &Point3::new(0.1, 0.1, 1.0));
        assert!(n.iter().all(|v| v.z > 0.999));
    }
}
