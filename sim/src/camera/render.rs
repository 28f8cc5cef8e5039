//! Depth and instance labels by ray casting the scene's meshes (parry BVHs) from a camera
//! pose: what the wrist camera would see, before noise. Objects keep their meshes in their
//! own frames, so a simulation that moves them only updates their poses.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::query::{Ray, RayCast};
use parry3d::shape::{Cuboid, TriMesh};

use crate::error::{Result, SimError};
use crate::scene::Scene;

/// Thickness of the rendered table slab (m).
const TABLE_THICKNESS: f64 = 0.05;

/// The scene's geometry, ready for ray casting.
pub struct RenderScene {
    table: Cuboid,
    table_pose: Isometry3<f64>,
    /// Each object's mesh (object frame), pose and world bounding box.
    objects: Vec<(TriMesh, Isometry3<f64>, Aabb)>,
}

impl std::fmt::Debug for RenderScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderScene")
            .field("objects", &self.objects.len())
            .finish()
    }
}

/// One rendered frame: depth and labels of the same size.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Depth (m along the optical axis), 0 where nothing was hit in range.
    pub depth: DepthImage,
    /// Instance labels: [`LabelImage::TABLE`], [`LabelImage::object_label`] of the scene
    /// index, or [`LabelImage::NONE`].
    pub labels: LabelImage,
}

impl RenderScene {
    /// Builds a BVH of every object's world mesh.
    pub fn new(scene: &Scene) -> Result<Self> {
        let t = &scene.table;
        let table = Cuboid::new(Vector3::new(
            0.5 * t.size[0],
            0.5 * t.size[1],
            0.5 * TABLE_THICKNESS,
        ));
        let table_pose = Isometry3::translation(
            t.center[0],
            t.center[1],
            t.top_height - 0.5 * TABLE_THICKNESS,
        );
        let mut objects = Vec::with_capacity(scene.objects.len());
        for i in 0..scene.objects.len() {
            let mesh = scene.object_mesh(i)?;
            let tri =
                TriMesh::new(mesh.vertices, mesh.triangles).map_err(|e| SimError::Object {
                    reason: format!("object {}: {e}", scene.objects[i].id),
                })?;
            let pose = scene.objects[i].pose.isometry();
            let aabb = tri.aabb(&pose);
            objects.push((tri, pose, aabb));
        }
        Ok(Self {
            table,
            table_pose,
            objects,
        })
    }

    /// The nearest hit along a world ray: (distance in units of the direction, label).
    pub fn cast(&self, ray: &Ray, max: f64) -> Option<(f64, u16)> {
        let mut best: Option<(f64, u16)> = None;
        if let Some(t) = self.table.cast_ray(&self.table_pose, ray, max, true) {
            best = Some((t, LabelImage::TABLE));
        }
        for (i, (mesh, pose, aabb)) in self.objects.iter().enumerate() {
            let limit = best.map_or(max, |b| b.0);
            if aabb.cast_local_ray(ray, limit, true).is_none() {
                continue;
            }
            if let Some(t) = mesh.cast_ray(pose, ray, limit, false)
                && best.is_none_or(|b| t < b.0)
            {
                best = Some((t, LabelImage::object_label(i)));
            }
        }
        best
    }

    /// Renders depth and labels from a camera whose optical frame is at `camera` (world ←
    /// camera), on every core.
    pub fn render(&self, intrinsics: &Intrinsics, camera: &Isometry3<f64>) -> Frame {
        let (w, h) = (intrinsics.width, intrinsics.height);
        let mut depth = DepthImage::empty(w, h);
        let mut labels = LabelImage::empty(w, h);
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(h as usize);
        let rows_per = (h as usize).div_ceil(threads);
        let origin = Point3::from(camera.translation.vector);
        std::thread::scope(|s| {
            for (chunk, (d_rows, l_rows)) in depth
                .data
                .chunks_mut(rows_per * w as usize)
                .zip(labels.data.chunks_mut(rows_per * w as usize))
                .enumerate()
            {
                s.spawn(move || {
                    for (k, (d, l)) in d_rows.iter_mut().zip(l_rows.iter_mut()).enumerate() {
                        let v = (chunk * rows_per + k / w as usize) as f64;
                        let u = (k % w as usize) as f64;
                        let dir = camera.rotation * intrinsics.ray(u, v);
                        let ray = Ray::new(origin, dir);
                        if let Some((t, label)) = self.cast(&ray, intrinsics.max_depth)
                            && t >= intrinsics.min_depth
                        {
                            *d = t as f32;
                            *l = label;
                        }
                    }
                });
            }
        });
        Frame { depth, labels }
    }

    /// Number of objects.
    pub fn object_count(&self) -> usize {
        self.objects.len()
    }

    /// Moves object `i` (scene order) to `pose`.
    pub fn set_object_pose(&mut self, i: usize, pose: &Isometry3<f64>) {
        let (mesh, p, aabb) = &mut self.objects[i];
        *p = *pose;
        *aabb = mesh.aabb(pose);
    }

    /// Pixels object `i` would cover if nothing occluded it.
    pub fn unoccluded_pixels(
        &self,
        i: usize,
        intrinsics: &Intrinsics,
        camera: &Isometry3<f64>,
    ) -> usize {
        let (mesh, pose, aabb) = &self.objects[i];
        // Project the box corners to bound the pixels worth casting.
        let inv = camera.inverse();
        let (mut u0, mut v0, mut u1, mut v1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for c in aabb.vertices() {
            let Some((u, v)) = intrinsics.project(&(inv * c)) else {
                return 0;
            };
            (u0, v0, u1, v1) = (u0.min(u), v0.min(v), u1.max(u), v1.max(v));
        }
        let clamp_u = |x: f64| x.clamp(0.0, intrinsics.width as f64 - 1.0) as u32;
        let clamp_v = |x: f64| x.clamp(0.0, intrinsics.height as f64 - 1.0) as u32;
        let origin = Point3::from(camera.translation.vector);
        let mut count = 0;
        for v in clamp_v(v0.floor())..=clamp_v(v1.ceil()) {
            for u in clamp_u(u0.floor())..=clamp_u(u1.ceil()) {
                let ray = Ray::new(origin, camera.rotation * intrinsics.ray(u as f64, v as f64));
                if mesh
                    .cast_ray(pose, &ray, intrinsics.max_depth, false)
                    .is_some()
                {
                    count += 1;
                }
            }
        }
        count
    }
}
