//! Rendering: depth and masks of known boxes against the analytic answer, the noise model,
//! corrupted masks, and the observation pose.

use kinematics::camera::LabelImage;
use kinematics::cell::Cell;
use kinematics::observation::{camera_pose, observation_configuration, sees_workspace};
use kinematics::{IkConfig, IkSolver, PandaModel};
use nalgebra::{Isometry3, Point2, Point3, UnitQuaternion, Vector3};
use sim::camera::masks::MaskCorruption;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::objects::MeshSpec;
use sim::scene::{PoseSpec, SCENE_VERSION, Scene, SceneObject, Table};

fn box_scene(size: [f64; 3], position: [f64; 3], yaw: f64) -> Scene {
    let pose = Isometry3::from_parts(
        position.into(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    );
    Scene {
        version: SCENE_VERSION,
        table: Table::default(),
        objects: vec![SceneObject {
            id: 7,
            mesh: MeshSpec::Box { size },
            pose: PoseSpec::from_isometry(&pose),
            mass: 0.2,
            friction: 0.8,
        }],
        base: ".".into(),
    }
}

/// Signed area test: is p inside the convex polygon (counter-clockwise or clockwise)?
fn inside_convex(poly: &[Point2<f64>], p: &Point2<f64>) -> (bool, f64) {
    let mut sign = 0.0;
    let mut min_edge = f64::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let e = b - a;
        let cross = e.x * (p.y - a.y) - e.y * (p.x - a.x);
        min_edge = min_edge.min(cross.abs() / e.norm());
        if cross != 0.0 {
            if sign == 0.0 {
                sign = cross.signum();
            } else if cross.signum() != sign {
                return (false, min_edge);
            }
        }
    }
    (true, min_edge)
}

/// Convex hull of 2-D points (monotone chain).
fn hull(mut pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut lower: Vec<Point2<f64>> = Vec::new();
    for p in &pts {
        while lower.len() >= 2 && cross(&lower[lower.len() - 2], &lower[lower.len() - 1], p) <= 0.0
        {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<Point2<f64>> = Vec::new();
    for p in pts.iter().rev() {
        while upper.len() >= 2 && cross(&upper[upper.len() - 2], &upper[upper.len() - 1], p) <= 0.0
        {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

#[test]
fn a_box_renders_at_its_analytic_depth_and_area() {
    let size = [0.06, 0.04, 0.1];
    let scene = box_scene(size, [0.55, 0.03, 0.0], 0.4);
    let table = scene.table.clone();
    let k = Cell::sim().intrinsics();
    let cam = camera_pose(0.5, 0.0, 0.6, 0.0, &table);
    let r = RenderScene::new(&scene).unwrap();
    let frame = r.render(&k, &cam);
    let label = LabelImage::object_label(0);
    // Depth on the top face: the camera looks straight down from 0.6 m, the top is at 0.1 m.
    let top: Vec<f32> = frame
        .depth
        .data
        .iter()
        .zip(&frame.labels.data)
        .filter(|(_, l)| **l == label)
        .map(|(z, _)| *z)
        .collect();
    assert!(!top.is_empty());
    let on_top = top.iter().filter(|z| (**z - 0.5).abs() < 1e-3).count();
    // Seen from above, every box pixel is on its top face or a side wall further away.
    assert!(
        on_top as f64 > 0.8 * top.len() as f64,
        "{on_top} of {}",
        top.len()
    );
    assert!(top.iter().all(|z| *z >= 0.5 - 1e-3 && *z <= 0.6));
    // Table pixels are exactly 0.6 m away.
    let table_z: Vec<f32> = frame
        .depth
        .data
        .iter()
        .zip(&frame.labels.data)
        .filter(|(_, l)| **l == LabelImage::TABLE)
        .map(|(z, _)| *z)
        .collect();
    assert!(table_z.iter().all(|z| (z - 0.6).abs() < 1e-4));
    // The mask is the box's projected silhouette: the hull of its projected corners.
    let pose = scene.objects[0].pose.isometry();
    let inv = cam.inverse();
    let corners: Vec<Point2<f64>> = (0..8)
        .map(|i| {
            let c = Point3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 } * size[0],
                if i & 2 == 0 { -0.5 } else { 0.5 } * size[1],
                if i & 4 == 0 { 0.0 } else { size[2] },
            );
            let (u, v) = k.project(&(inv * (pose * c))).unwrap();
            Point2::new(u, v)
        })
        .collect();
    let silhouette = hull(corners);
    let mut mismatches = 0;
    let mut inside_count = 0;
    for v in 0..k.height {
        for u in 0..k.width {
            let (inside, edge) = inside_convex(&silhouette, &Point2::new(u as f64, v as f64));
            if edge < 1e-3 {
                continue;
            }
            inside_count += inside as usize;
            if inside != (frame.labels.at(u, v) == label) {
                mismatches += 1;
            }
        }
    }
    assert!(inside_count > 500);
    assert_eq!(mismatches, 0, "mask differs from the projected area");
}

#[test]
fn noise_is_range_dependent_and_seeded() {
    let scene = box_scene([0.05, 0.05, 0.05], [0.55, 0.0, 0.0], 0.0);
    let k = Cell::sim().intrinsics();
    let cam = camera_pose(0.55, 0.0, 0.8, 0.0, &scene.table);
    let frame = RenderScene::new(&scene).unwrap().render(&k, &cam);
    let noise = DepthNoise::default();
    let mut a = frame.depth.clone();
    noise.apply(&mut a, 1);
    let mut b = frame.depth.clone();
    noise.apply(&mut b, 1);
    assert_eq!(a, b);
    let errors: Vec<f64> = a
        .data
        .iter()
        .zip(&frame.depth.data)
        .zip(&frame.labels.data)
        .filter(|((n, c), l)| **n > 0.0 && **c > 0.0 && **l == LabelImage::TABLE)
        .map(|((n, c), _)| (*n - *c) as f64)
        .collect();
    let sd = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let expected = noise.sigma_base + noise.sigma_quadratic * 0.8 * 0.8;
    assert!(
        (sd - expected).abs() < 0.15 * expected,
        "σ {sd} vs {expected}"
    );
    let dropped = a.data.iter().filter(|z| **z == 0.0).count()
        - frame.depth.data.iter().filter(|z| **z == 0.0).count();
    assert!(dropped > 0);
}

#[test]
fn corrupted_masks_flip_boundaries_and_merge_occluded_objects() {
    let mut scene = box_scene([0.06, 0.06, 0.12], [0.55, 0.0, 0.0], 0.0);
    // A low box mostly hidden behind the tall one, as the camera sees it from the side.
    let low = Isometry3::translation(0.6, 0.0, 0.0);
    scene.objects.push(SceneObject {
        id: 8,
        mesh: MeshSpec::Box {
            size: [0.04, 0.1, 0.04],
        },
        pose: PoseSpec::from_isometry(&low),
        mass: 0.1,
        friction: 0.8,
    });
    let k = Cell::sim().intrinsics();
    let cam = camera_pose(0.3, 0.0, 0.25, 60f64.to_radians(), &scene.table);
    let r = RenderScene::new(&scene).unwrap();
    let frame = r.render(&k, &cam);
    let hidden = LabelImage::object_label(1);
    let visible = frame.labels.data.iter().filter(|l| **l == hidden).count();
    let full = r.unoccluded_pixels(1, &k, &cam);
    assert!(
        visible > 0 && (visible as f64) < 0.6 * full as f64,
        "{visible} of {full}"
    );
    let corruption = MaskCorruption {
        merge: 1.0,
        ..MaskCorruption::default()
    };
    let mut labels = frame.labels.clone();
    corruption.apply(&mut labels, &r, &k, &cam, 3);
    assert_eq!(
        labels.data.iter().filter(|l| **l == hidden).count(),
        0,
        "occluded object not merged"
    );
    let changed = labels
        .data
        .iter()
        .zip(&frame.labels.data)
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > visible, "boundaries untouched");
}

#[test]
fn the_observation_pose_sees_the_whole_workspace() {
    let model = PandaModel::load_default().unwrap();
    let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default()).unwrap();
    let mount = Cell::sim().mount();
    let k = Cell::sim().intrinsics();
    let table = Table::default();
    let q = observation_configuration(&ik, &mount, &k, &table).unwrap();
    eprintln!("observation configuration {q:?}");
    let cam = mount.camera_pose(&model.hand_pose(&q));
    eprintln!("camera at {:?}", cam.translation.vector);
    assert!(sees_workspace(&cam, &k, &table, 0.04));
}
