//! What a look shows the operator: the visible objects with their observed centroid and
//! extent, and the frame as a picture with each object's instance id drawn on it.

use std::path::Path;

use kinematics::camera_images::mask_overlay;
use perception::cloud::depth_to_cloud;

use super::messages::{MAX_OBJECTS, SeenObject, id_of_label};
use crate::pick::Executive;
use crate::picture::Canvas;
use crate::robot::CameraView;

/// The objects visible in `view`, most visible first (at most [`MAX_OBJECTS`]).
pub fn seen_objects(view: &CameraView) -> Result<Vec<SeenObject>, String> {
    let cloud = depth_to_cloud(
        &view.depth,
        Some(&view.labels),
        &view.intrinsics,
        &view.camera,
    )
    .map_err(|e| e.to_string())?;
    Ok(Executive::visible(view)
        .into_iter()
        .take(MAX_OBJECTS)
        .map(|(label, pixels)| {
            let e = cloud.extent_of(label);
            SeenObject {
                id: id_of_label(label),
                pixels: pixels as u32,
                centroid: e.map_or([0.0; 3], |e| e.centroid.coords.into()),
                size: e.map_or([0.0; 3], |e| (e.max - e.min).into()),
            }
        })
        .collect())
}

/// Writes `view` to `path` as a PNG: objects coloured over the depth, each labelled with its
/// instance id at the centre of its pixels.
pub fn write_picture(view: &CameraView, path: &Path) -> Result<(), String> {
    let (w, h) = (view.depth.width as usize, view.depth.height as usize);
    let mut canvas = Canvas {
        width: w,
        height: h,
        px: mask_overlay(&view.depth, &view.labels),
    };
    for (label, _) in Executive::visible(view) {
        let (mut sx, mut sy, mut n) = (0usize, 0usize, 0usize);
        for (i, _) in view
            .labels
            .data
            .iter()
            .enumerate()
            .filter(|(_, l)| **l == label)
        {
            sx += i % w;
            sy += i / w;
            n += 1;
        }
        let id = id_of_label(label).to_string();
        let (x, y) = ((sx / n.max(1)) as i64, (sy / n.max(1)) as i64);
        let (tw, th) = (id.len() as i64 * 12, 14);
        for dy in -2..th + 2 {
            for dx in -2..tw + 2 {
                canvas.set(x - tw / 2 + dx, y - th / 2 + dy, [255, 255, 255]);
            }
        }
        canvas.text(x - tw / 2, y - th / 2, &id, 2, [0, 0, 0]);
    }
    canvas.write_png(path)
}
