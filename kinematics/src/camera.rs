//! The wrist camera's pinhole model and the images it produces, shared by the simulator
//! (which renders them) and perception (which back-projects them). The camera's mount on the
//! hand is [`crate::frames::CameraMount`].

use nalgebra::{Point3, Vector3};

use crate::error::{KinematicsError, Result};

/// Pinhole intrinsics of a depth camera (pixels), optical frame z forward, x right, y down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
    /// Nearest measurable depth (m).
    pub min_depth: f64,
    /// Farthest measurable depth (m).
    pub max_depth: f64,
}

impl Intrinsics {
    /// Checks that the numbers describe a usable camera.
    pub fn validate(&self) -> Result<()> {
        let bad = |reason: String| {
            Err(KinematicsError::InvalidParameter {
                what: "camera intrinsics".into(),
                reason,
            })
        };
        if self.width == 0 || self.height == 0 || self.width > 8192 || self.height > 8192 {
            return bad(format!(
                "image {}×{} must be 1–8192 pixels a side",
                self.width, self.height
            ));
        }
        let finite = [
            self.fx,
            self.fy,
            self.cx,
            self.cy,
            self.min_depth,
            self.max_depth,
        ];
        if !finite.iter().all(|v| v.is_finite()) || self.fx <= 0.0 || self.fy <= 0.0 {
            return bad("focal lengths must be positive and all values finite".into());
        }
        if !(self.min_depth > 0.0 && self.max_depth > self.min_depth) {
            return bad(format!(
                "depth range [{}, {}] m is empty",
                self.min_depth, self.max_depth
            ));
        }
        Ok(())
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Direction through the centre of pixel (u, v) in the optical frame, with z = 1.
    pub fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    /// The point at depth `z` (along the optical axis) through pixel (u, v), optical frame.
    pub fn unproject(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        Point3::from(self.ray(u, v) * z)
    }

    /// The pixel coordinates of a point in the optical frame, if it lies in front.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        (p.z > 0.0).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }
}

/// A depth image: metres along the optical axis, row-major, 0 where there is no return.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Depth per pixel (m), 0 = invalid.
    pub data: Vec<f32>,
}

impl DepthImage {
    /// An image of invalid pixels.
    pub fn empty(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            data: vec![0.0; width as usize * height as usize],
        }
    }

    /// Depth at (u, v).
    pub fn at(&self, u: u32, v: u32) -> f32 {
        self.data[(v * self.width + u) as usize]
    }
}

/// A label image: one instance label per pixel, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelImage {
    /// Width (pixels).
    pub width: u32,
    /// Height (pixels).
    pub height: u32,
    /// Label per pixel.
    pub data: Vec<u16>,
}

impl LabelImage {
    /// Label of pixels that see nothing.
    pub const NONE: u16 = 0;
    /// Label of pixels that see the table.
    pub const TABLE: u16 = 1;
    /// Label of the object at scene index `i`.
    pub fn object_label(i: usize) -> u16 {
        (i + 2) as u16
    }

    /// Scene index of the object with `label`, if it is an object label.
    pub fn object_index(label: u16) -> Option<usize> {
        (label >= 2).then(|| label as usize - 2)
    }

    /// An image of `NONE`.
    pub fn empty(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            data: vec![Self::NONE; width as usize * height as usize],
        }
    }

    /// Label at (u, v).
    pub fn at(&self, u: u32, v: u32) -> u16 {
        self.data[(v * self.width + u) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_unproject() {
        let k = crate::cell::Cell::sim().intrinsics();
        k.validate().unwrap();
        let p = k.unproject(100.25, 400.5, 0.8);
        let (u, v) = k.project(&p).unwrap();
        assert!((u - 100.25).abs() < 1e-9 && (v - 400.5).abs() < 1e-9);
        assert!((p.z - 0.8).abs() < 1e-12);
        let hfov = 2.0 * (320.0f64 / k.fx).atan();
        assert!((hfov.to_degrees() - 65.0).abs() < 1.0);
        let bad = Intrinsics { fx: -1.0, ..k };
        assert!(bad.validate().is_err());
    }
}
