//! What `clutch render` writes: depth as a 16-bit PNG in millimetres and a .npy in metres,
//! the label PNG, the camera's intrinsics and pose as JSON, and two pictures for people — a
//! false-colour depth image and a mask overlay. Every file is written atomically.

use std::path::{Path, PathBuf};

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use nalgebra::Isometry3;
use serde::Serialize;

use super::render::Frame;
use crate::error::{Result, SimError};
use crate::scene::{Scene, write_atomically};

/// Encodes an image as PNG in memory.
fn encode_png(
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(color);
        encoder.set_depth(depth);
        let mut writer = encoder.write_header().expect("PNG header into memory");
        writer.write_image_data(data).expect("PNG data into memory");
    }
    out
}

/// A 16-bit grayscale PNG (big-endian samples, as PNG stores them).
pub fn png_gray16(width: u32, height: u32, values: impl Iterator<Item = u16>) -> Vec<u8> {
    let bytes: Vec<u8> = values.flat_map(|v| v.to_be_bytes()).collect();
    encode_png(
        width,
        height,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    )
}

/// An 8-bit RGB PNG.
pub fn png_rgb8(width: u32, height: u32, rgb: &[[u8; 3]]) -> Vec<u8> {
    let bytes: Vec<u8> = rgb.iter().flatten().copied().collect();
    encode_png(
        width,
        height,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &bytes,
    )
}

/// A colour ramp from dark blue through green to yellow-red for t ∈ [0, 1].
pub fn ramp(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let r = (1.5 - (4.0 * t - 3.0).abs()).clamp(0.0, 1.0);
    let g = (1.5 - (4.0 * t - 2.0).abs()).clamp(0.0, 1.0);
    let b = (1.5 - (4.0 * t - 1.0).abs()).clamp(0.0, 1.0);
    [(255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8]
}

/// Depth in false colour (near = blue, far = red), invalid pixels black.
pub fn false_colour(depth: &DepthImage) -> Vec<[u8; 3]> {
    let valid = depth.data.iter().filter(|z| **z > 0.0);
    let lo = valid.clone().fold(f32::INFINITY, |a, b| a.min(*b));
    let hi = valid.fold(0.0f32, |a, b| a.max(*b));
    let span = (hi - lo).max(1e-6) as f64;
    depth
        .data
        .iter()
        .map(|&z| {
            if z > 0.0 {
                ramp((z - lo) as f64 / span)
            } else {
                [0, 0, 0]
            }
        })
        .collect()
}

/// A distinct colour per label (table grey, none black).
pub fn label_colour(label: u16) -> [u8; 3] {
    match label {
        LabelImage::NONE => [0, 0, 0],
        LabelImage::TABLE => [110, 110, 110],
        l => {
            let h = (l as f64 * 0.618_033_988_75).fract();
            ramp(h)
        }
    }
}

/// Object colours blended over a grey depth image, with object boundaries drawn dark.
pub fn mask_overlay(depth: &DepthImage, labels: &LabelImage) -> Vec<[u8; 3]> {
    let valid = depth.data.iter().filter(|z| **z > 0.0);
    let lo = valid.clone().fold(f32::INFINITY, |a, b| a.min(*b));
    let hi = valid.fold(0.0f32, |a, b| a.max(*b));
    let span = (hi - lo).max(1e-6);
    let (w, h) = (labels.width as usize, labels.height as usize);
    (0..w * h)
        .map(|i| {
            let z = depth.data[i];
            let grey = if z > 0.0 {
                230.0 - 180.0 * ((z - lo) / span)
            } else {
                0.0
            };
            let l = labels.data[i];
            let (u, v) = (i % w, i / w);
            let boundary =
                (u + 1 < w && labels.data[i + 1] != l) || (v + 1 < h && labels.data[i + w] != l);
            if boundary && LabelImage::object_index(l).is_some() {
                return [20, 20, 20];
            }
            if LabelImage::object_index(l).is_some() {
                let c = label_colour(l);
                return c.map(|x| (0.55 * x as f32 + 0.45 * grey) as u8);
            }
            [grey as u8; 3]
        })
        .collect()
}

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
