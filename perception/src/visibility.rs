//! What one observation could not see: space behind the surfaces in its depth image.

use kinematics::camera::{DepthImage, Intrinsics};
use nalgebra::{Isometry3, Point3};

/// The depth image of one observation with its camera, kept to tell space the camera saw
/// from space hidden behind a surface it saw.
#[derive(Clone, PartialEq)]
pub struct View {
    depth: DepthImage,
    intrinsics: Intrinsics,
    /// Optical ← world.
    from_world: Isometry3<f64>,
}

impl std::fmt::Debug for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("View")
            .field("depth", &(self.depth.width, self.depth.height))
            .field("intrinsics", &self.intrinsics)
            .field("from_world", &self.from_world)
            .finish()
    }
}

impl View {
    /// The view of `depth`, taken with `intrinsics` from `camera` (world ← optical frame).
    pub fn new(depth: &DepthImage, intrinsics: &Intrinsics, camera: &Isometry3<f64>) -> Self {
        Self {
            depth: depth.clone(),
            intrinsics: *intrinsics,
            from_world: camera.inverse(),
        }
    }

    /// True when `p` (world) lies more than `margin` behind the surface the camera saw along
    /// its line of sight: whatever is there, the camera could not see it. False where the
    /// camera saw past `p`, where `p` is outside the image or behind the camera, and where
    /// its pixel has no depth.
    pub fn hidden(&self, p: &Point3<f64>, margin: f64) -> bool {
        let q = self.from_world * p;
        let Some((u, v)) = self.intrinsics.project(&q) else {
            return false;
        };
        if u < 0.0
            || v < 0.0
            || u >= f64::from(self.depth.width)
            || v >= f64::from(self.depth.height)
        {
            return false;
        }
        let seen = f64::from(self.depth.at(u as u32, v as u32));
        seen > 0.0 && q.z > seen + margin
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::cell::Cell;

    /// A camera 1 m above the world's origin looking straight down, seeing a flat surface
    /// `depth` m away everywhere.
    fn looking_down(depth: f32) -> View {
        let k = Cell::sim().intrinsics();
        let mut image = DepthImage::empty(k.width, k.height);
        image.data.fill(depth);
        // Optical z down the world's -z, x along the world's x.
        let camera = Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, 1.0),
            nalgebra::UnitQuaternion::from_axis_angle(
                &nalgebra::Vector3::x_axis(),
                std::f64::consts::PI,
            ),
        );
        View::new(&image, &k, &camera)
    }

    #[test]
    fn space_behind_the_seen_surface_is_hidden_and_space_before_it_is_not() {
        // The surface at 0.6 m from the camera: world z = 0.4.
        let view = looking_down(0.6);
        assert!(!view.hidden(&Point3::new(0.0, 0.0, 0.45), 0.005));
        assert!(!view.hidden(&Point3::new(0.0, 0.0, 0.397), 0.005));
        assert!(view.hidden(&Point3::new(0.0, 0.0, 0.39), 0.005));
        assert!(view.hidden(&Point3::new(0.02, -0.03, 0.2), 0.005));
    }

    #[test]
    fn nothing_is_hidden_where_the_camera_has_no_depth_or_does_not_look() {
        assert!(!looking_down(0.0).hidden(&Point3::new(0.0, 0.0, 0.2), 0.005));
        let view = looking_down(0.6);
        // Far outside the image, and behind the camera.
        assert!(!view.hidden(&Point3::new(5.0, 0.0, 0.2), 0.005));
        assert!(!view.hidden(&Point3::new(0.0, 0.0, 1.5), 0.005));
    }
}
