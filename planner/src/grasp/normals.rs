//! Surface normals of a point cloud by principal components of each point's neighbours,
//! oriented towards the camera.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

/// Unit normals of a cloud's points from their `k` nearest neighbours, each facing a
/// viewpoint: each estimated when first asked for and kept (a sampler asks for a few of a
/// cloud's points, and each estimate looks at every point).
#[derive(Debug, Clone)]
pub struct Normals<'a> {
    points: &'a [Point3<f32>],
    k: usize,
    viewpoint: Point3<f32>,
    known: Vec<Option<Vector3<f32>>>,
    scratch: Vec<(f32, usize)>,
}

impl<'a> Normals<'a> {
    /// The normals of `points` from their `k` nearest neighbours, facing `viewpoint`.
    pub fn new(points: &'a [Point3<f32>], k: usize, viewpoint: &Point3<f32>) -> Self {
        Self {
            points,
            k: k.clamp(3, points.len().max(3)),
            viewpoint: *viewpoint,
            known: vec![None; points.len()],
            scratch: Vec::with_capacity(points.len()),
        }
    }

    /// The unit normal at point `i`.
    pub fn at(&mut self, i: usize) -> Vector3<f32> {
        if let Some(n) = self.known[i] {
            return n;
        }
        let n = self.estimate(i);
        self.known[i] = Some(n);
        n
    }

    /// Point `i`'s normal: the direction of least spread of its neighbours.
    fn estimate(&mut self, i: usize) -> Vector3<f32> {
        let (points, p) = (self.points, &self.points[i]);
        let viewpoint = self.viewpoint;
        let scratch = &mut self.scratch;
        scratch.clear();
        scratch.extend(
            points
                .iter()
                .enumerate()
                .map(|(j, q)| ((q - p).norm_squared(), j)),
        );
        let kk = self.k.min(scratch.len());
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_seen_from_above_has_upward_normals() {
        let pts: Vec<Point3<f32>> = (0..400)
            .map(|i| Point3::new((i % 20) as f32 * 0.01, (i / 20) as f32 * 0.01, 0.0))
            .collect();
        let mut n = Normals::new(&pts, 12, &Point3::new(0.1, 0.1, 1.0));
        assert!((0..pts.len()).all(|i| n.at(i).z > 0.999));
    }
}
