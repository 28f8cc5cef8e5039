//! What `clutch render` writes: depth as a 16-bit PNG in millimetres and a .npy in metres,
//! the label PNG, the camera's intrinsics and pose as JSON, and two pictures for people — a
//! false-colour depth image and a mask overlay. Every file is written atomically.

use std::path::{Path, PathBuf};

use kinematics::camera::{Intrinsics, LabelImage};
use nalgebra::Isometry3;
use serde::Serialize;

use kinematics::camera_images::{false_colour, mask_overlay, png_gray16, png_rgb8};

use super::render::Frame;
use crate::error::{Result, SimError};
use crate::scene::{Scene, write_atomically};

#[derive(Serialize)]
struct CameraJson<'a> {
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    min_depth: f64,
    max_depth: f64,
    /// World ← camera optical frame (z forward, x right, y down).
    camera_pose: PoseJson,
    depth_png_unit: &'static str,
    labels: Vec<LabelJson<'a>>,
}

#[derive(Serialize)]
struct PoseJson {
    position: [f64; 3],
    quaternion: [f64; 4],
    matrix: [[f64; 4]; 4],
}

#[derive(Serialize)]
struct LabelJson<'a> {
    label: u16,
    what: &'a str,
    object_id: Option<u32>,
}

/// Writes the render files into `dir` (created if missing); returns their paths.
pub fn write_frame(
    dir: &Path,
    frame: &Frame,
    intrinsics: &Intrinsics,
    camera: &Isometry3<f64>,
    scene: &Scene,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| SimError::Io {
        file: dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let (w, h) = (intrinsics.width, intrinsics.height);
    let t = camera.translation.vector;
    let q = camera.rotation.coords;
    let m = camera.to_homogeneous();
    let mut labels = vec![
        LabelJson {
            label: LabelImage::NONE,
            what: "nothing",
            object_id: None,
        },
        LabelJson {
            label: LabelImage::TABLE,
            what: "table",
            object_id: None,
        },
    ];
    labels.extend(scene.objects.iter().enumerate().map(|(i, o)| LabelJson {
        label: LabelImage::object_label(i),
        what: "object",
        object_id: Some(o.id),
    }));
    let meta = CameraJson {
        width: w,
        height: h,
        fx: intrinsics.fx,
        fy: intrinsics.fy,
        cx: intrinsics.cx,
        cy: intrinsics.cy,
        min_depth: intrinsics.min_depth,
        max_depth: intrinsics.max_depth,
        camera_pose: PoseJson {
            position: [t.x, t.y, t.z],
            quaternion: [q.x, q.y, q.z, q.w],
            matrix: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
        },
        depth_png_unit: "millimetre",
        labels,
    };
    let files: Vec<(&str, Vec<u8>)> = vec![
        (
            "depth.png",
            png_gray16(
                w,
                h,
                frame
                    .depth
                    .data
                    .iter()
                    .map(|z| (z * 1000.0).round().clamp(0.0, 65535.0) as u16),
            ),
        ),
        (
            "depth.npy",
            crate::npy::f32_array(&[h as usize, w as usize], &frame.depth.data),
        ),
        (
            "mask.png",
            png_gray16(w, h, frame.labels.data.iter().copied()),
        ),
        (
            "camera.json",
            serde_json::to_vec_pretty(&meta).expect("camera metadata serialises"),
        ),
        (
            "depth_color.png",
            png_rgb8(w, h, &false_colour(&frame.depth)),
        ),
        (
            "overlay.png",
            png_rgb8(w, h, &mask_overlay(&frame.depth, &frame.labels)),
        ),
    ];
    let mut written = Vec::with_capacity(files.len());
    for (name, bytes) in files {
        let path = dir.join(name);
        write_atomically(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}
