//! Pictures of one target's planning, seen from above around the target (the robot at the
//! bottom, looking along +x): the observed cloud with every grasp of positive quality drawn across its
//! fingertips, coloured by score (the chosen one in white); and, when the target is blocked,
//! each object's points coloured by its α.

use std::path::Path;

use kinematics::camera::LabelImage;
use kinematics::camera_images::ramp;
use kinematics::gripper::Grasp;
use nalgebra::{Point3, Vector3};
use perception::cloud::LabeledCloud;
use planner::grasp::blockers::Blocker;
use planner::grasp::ranking::ScoredGrasp;

use crate::picture::Canvas;

const W: usize = 640;
const H: usize = 480;

/// World (x, y) → pixel in a window of ±`HALF_VIEW` m along x around the target, the same
/// scale on both axes.
struct TopView {
    x_max: f64,
    y_max: f64,
    scale: f64,
}

/// Half the extent of the pictures along world x (m).
const HALF_VIEW: f64 = 0.2;

impl TopView {
    fn around(cloud: &LabeledCloud, target: u16) -> Self {
        let c = cloud
            .extent_of(target)
            .map_or_else(Point3::origin, |e| e.centroid);
        let scale = H as f64 / (2.0 * HALF_VIEW);
        Self {
            x_max: c.x + HALF_VIEW,
            y_max: c.y + 0.5 * W as f64 / scale,
            scale,
        }
    }

    fn px(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((self.y_max - y) * self.scale) as i64,
            ((self.x_max - x) * self.scale) as i64,
        )
    }
}

/// The cloud's points, grey by height, those of `target` blue; or coloured by `colour`.
fn draw_cloud(
    canvas: &mut Canvas,
    view: &TopView,
    cloud: &LabeledCloud,
    colour: impl Fn(u16, f32) -> [u8; 3],
) {
    let mut order: Vec<usize> = (0..cloud.points.len()).collect();
    order.sort_by(|a, b| cloud.points[*a].z.total_cmp(&cloud.points[*b].z));
    for i in order {
        let p = cloud.points[i];
        let (u, v) = view.px(f64::from(p.x), f64::from(p.y));
        let c = colour(cloud.labels[i], p.z);
        canvas.set(u, v, c);
        canvas.set(u + 1, v, c);
        canvas.set(u, v + 1, c);
        canvas.set(u + 1, v + 1, c);
    }
}

fn grey(z: f32) -> [u8; 3] {
    let g = (90.0 + 1200.0 * z.max(0.0)).min(230.0) as u8;
    [g, g, g]
}

/// A grasp's colour by its score in [0, 1]: red at 0, green at 1.
pub fn score_colour(score: f64) -> [u8; 3] {
    [
        (230.0 * (1.0 - score)) as u8 + 25,
        (230.0 * score) as u8 + 25,
        40,
    ]
}

/// The two fingertip centres of `grasp`, `tcp_depth` along its approach.
pub fn fingertips(grasp: &Grasp, tcp_depth: f64) -> [Point3<f64>; 2] {
    let half = Vector3::new(0.5 * grasp.width, 0.0, tcp_depth);
    [
        grasp.pose * Point3::from(half),
        grasp.pose * Point3::new(-half.x, 0.0, tcp_depth),
    ]
}

/// Writes the grasps picture of `target` to `path`.
pub fn write_grasps(
    path: &Path,
    cloud: &LabeledCloud,
    target: u16,
    ranked: &[ScoredGrasp],
    chosen: Option<&Grasp>,
    tcp_depth: f64,
) -> Result<(), String> {
    let mut canvas = Canvas::new(W, H, [20, 20, 30]);
    let view = TopView::around(cloud, target);
    draw_cloud(&mut canvas, &view, cloud, |l, z| {
        if l == target { [70, 110, 220] } else { grey(z) }
    });
    let mut shown: Vec<&ScoredGrasp> = ranked.iter().filter(|s| s.quality > 0.0).collect();
    shown.sort_by(|a, b| a.score.total_cmp(&b.score));
    for s in shown {
        let [a, b] = fingertips(&s.grasp, tcp_depth);
        canvas.line(
            view.px(a.x, a.y),
            view.px(b.x, b.y),
            score_colour(s.score),
            1,
        );
    }
    if let Some(g) = chosen {
        let [a, b] = fingertips(g, tcp_depth);
        canvas.line(view.px(a.x, a.y), view.px(b.x, b.y), [255, 255, 255], 3);
    }
    canvas.text(
        8,
        8,
        "GRASPS BY SCORE: RED 0 - GREEN 1, CHOSEN WHITE",
        2,
        [230, 230, 230],
    );
    canvas.write_png(path)
}

/// Writes the blocker picture of `target` to `path`: each object coloured by its α (ramp,
/// dark blue 0 to red the largest), the target blue-white.
pub fn write_blockers(
    path: &Path,
    cloud: &LabeledCloud,
    target: u16,
    blockers: &[Blocker],
) -> Result<(), String> {
    let mut canvas = Canvas::new(W, H, [20, 20, 30]);
    let view = TopView::around(cloud, target);
    let top = blockers.iter().map(|b| b.alpha).fold(1e-9, f64::max);
    draw_cloud(&mut canvas, &view, cloud, |l, z| {
        if l == target {
            [200, 220, 255]
        } else if let Some(b) = blockers.iter().find(|b| b.label == l) {
            ramp(b.alpha.max(0.0) / top)
        } else if LabelImage::object_index(l).is_some() {
            grey(z)
        } else {
            [60, 60, 60]
        }
    });
    canvas.text(8, 8, "BLOCKERS BY ALPHA (TARGET WHITE)", 2, [230, 230, 230]);
    canvas.write_png(path)
}
