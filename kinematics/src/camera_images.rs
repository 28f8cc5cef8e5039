//! Camera images as pictures: PNG encoding in memory, a colour ramp, false-colour depth and
//! instance-mask overlays.

use crate::camera::{DepthImage, LabelImage};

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
