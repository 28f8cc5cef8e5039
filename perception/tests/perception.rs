//! Perception on rendered observations: clouds on the true surfaces, the table plane, the
//! target pipeline, X̂_j, and mask-free clustering over 100 seeded scenes.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use kinematics::cell::Cell;
use kinematics::observation::observation_configuration;
use kinematics::{IkConfig, IkSolver, PandaModel};
use nalgebra::{Isometry3, Point3};
use parry3d::query::PointQuery;
use parry3d::shape::TriMesh;
use perception::PerceptionError;
use perception::cloud::depth_to_cloud;
use perception::cluster::{ClusterConfig, segment_objects};
use perception::observation::{TargetConfig, perceive_target};
use perception::plane::{RansacConfig, fit_table_plane};
use perception::removal::without_object;
use sim::Scene;
use sim::camera::noise::DepthNoise;
use sim::camera::render::{Frame, RenderScene};
use sim::scene::generate::{GenerateConfig, generate};

struct Eye {
    k: Intrinsics,
    camera: Isometry3<f64>,
}

fn eye(scene: &Scene) -> Eye {
    let model = PandaModel::load_default().unwrap();
    let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default()).unwrap();
    let k = Cell::sim().intrinsics();
    let mount = Cell::sim().mount();
    let q = observation_configuration(&ik, &mount, &k, &scene.table).unwrap();
    Eye {
        k,
        camera: mount.camera_pose(&model.hand_pose(&q)),
    }
}

fn render(scene: &Scene, eye: &Eye, noise_seed: Option<u64>) -> Frame {
    let mut f = RenderScene::new(scene).unwrap().render(&eye.k, &eye.camera);
    if let Some(seed) = noise_seed {
        DepthNoise::default().apply(&mut f.depth, seed);
    }
    f
}

#[test]
fn clouds_lie_on_the_true_surfaces() {
    let scene = generate(&GenerateConfig::new(21, 8)).unwrap();
    let eye = eye(&scene);
    let frame = render(&scene, &eye, None);
    let cloud = depth_to_cloud(&frame.depth, Some(&frame.labels), &eye.k, &eye.camera).unwrap();
    assert!(cloud.len() > 100_000);
    let meshes: Vec<TriMesh> = (0..scene.objects.len())
        .map(|i| {
            let m = scene.world_mesh(i).unwrap();
            TriMesh::new(m.vertices, m.triangles).unwrap()
        })
        .collect();
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (p, l) in cloud.points.iter().zip(&cloud.labels).step_by(7) {
        let p64 = p.cast::<f64>();
        let d = match LabelImage::object_index(*l) {
            Some(i) => meshes[i].distance_to_local_point(&p64, false),
            None if *l == LabelImage::TABLE => (p64.z - scene.table.top_height).abs(),
            None => continue,
        };
        sum += d;
        n += 1;
    }
    let mean = sum / n as f64;
    eprintln!(
        "mean distance to the true surface: {:.2e} m over {n} points",
        mean
    );
    assert!(mean <= 0.002, "mean distance {mean}");
}

#[test]
fn ransac_finds_the_table_within_two_millimetres_with_noise() {
    for seed in [31, 32, 33] {
        let scene = generate(&GenerateConfig::new(seed, 10)).unwrap();
        let eye = eye(&scene);
        let frame = render(&scene, &eye, Some(seed));
        let cloud = depth_to_cloud(&frame.depth, None, &eye.k, &eye.camera).unwrap();
        let plane = fit_table_plane(
            &cloud.points,
            &RansacConfig {
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        let c = scene.table.center;
        let at_centre = (plane.d - plane.normal.x * c[0] as f32 - plane.normal.y * c[1] as f32)
            / plane.normal.z;
        let err = (at_centre as f64 - scene.table.top_height).abs();
        assert!(err < 0.002, "table height off by {err}");
        assert!(plane.normal.z > 0.999);
    }
}

#[test]
fn target_pipeline_and_the_scene_without_an_object() {
    let scene = generate(&GenerateConfig::new(41, 8)).unwrap();
    let eye = eye(&scene);
    let frame = render(&scene, &eye, Some(1));
    let cloud = depth_to_cloud(&frame.depth, Some(&frame.labels), &eye.k, &eye.camera).unwrap();
    let target = LabelImage::object_label(2);
    let config = TargetConfig::default();
    let t = perceive_target(&cloud, target, &config).unwrap();
    assert_eq!(t.object.len(), 1024);
    assert_eq!(t.scene.len(), 4096);
    let h = config.crop_half_extents;
    assert!(t.scene.points.iter().all(|p| {
        let d = p - t.centroid;
        d.x.abs() <= h.x && d.y.abs() <= h.y && d.z.abs() <= h.z
    }));
    assert!(t.scene.labels.contains(&target));
    assert_eq!(
        perceive_target(&cloud, target, &config).unwrap(),
        t,
        "deterministic"
    );
    // X̂_j: object 2 is flattened into the table.
    let hat = without_object(&t.scene, target, &t.plane);
    assert!(!hat.labels.contains(&target));
    for (p, (l0, l1)) in hat
        .points
        .iter()
        .zip(t.scene.labels.iter().zip(&hat.labels))
    {
        if *l0 == target {
            assert_eq!(*l1, LabelImage::TABLE);
            assert!(t.plane.height(p).abs() < 1e-5);
        }
    }
    // A label nobody has, and the table, are errors.
    assert!(matches!(
        perceive_target(&cloud, 99, &config),
        Err(PerceptionError::Target { .. })
    ));
    assert!(perceive_target(&cloud, LabelImage::TABLE, &config).is_err());
    // Images that do not match the camera.
    let small = DepthImage::empty(10, 10);
    assert!(matches!(
        depth_to_cloud(&small, None, &eye.k, &eye.camera),
        Err(PerceptionError::Observation { .. })
    ));
}

#[test]
fn clustering_counts_the_objects_of_loose_scenes() {
    let mut right = 0;
    let total = 100;
    let mut wrong = Vec::new();
    let model_eye = eye(&generate(&GenerateConfig::new(0, 1)).unwrap());
    for seed in 0..total {
        let objects = 3 + (seed as usize % 8);
        let scene = generate(&GenerateConfig::new(1000 + seed, objects)).unwrap();
        let frame = render(&scene, &model_eye, Some(seed));
        let cloud = depth_to_cloud(&frame.depth, None, &model_eye.k, &model_eye.camera).unwrap();
        let plane = fit_table_plane(&cloud.points, &RansacConfig::default()).unwrap();
        let clusters = segment_objects(&cloud, &plane, &ClusterConfig::default());
        if clusters.len() == objects {
            right += 1;
        } else {
            wrong.push((seed, objects, clusters.len()));
        }
    }
    eprintln!("clustering right on {right}/{total}; wrong (seed, objects, clusters): {wrong:?}");
    assert!(right as f64 >= 0.95 * total as f64);
    let _ = Point3::<f32>::origin();
}

/// The rendered masks' label of each of `made`'s labels: the true object most of its pixels
/// show, and the share of its pixels that object holds.
fn matched_labels(made: &LabelImage, truth: &LabelImage) -> Vec<(u16, u16, f64)> {
    let mut counts = std::collections::BTreeMap::<(u16, u16), usize>::new();
    for (m, t) in made.data.iter().zip(&truth.data) {
        if *m >= LabelImage::object_label(0) {
            *counts.entry((*m, *t)).or_default() += 1;
        }
    }
    let made_labels: std::collections::BTreeSet<u16> = counts.keys().map(|k| k.0).collect();
    made_labels
        .into_iter()
        .map(|m| {
            let of_m: Vec<(u16, usize)> = counts
                .iter()
                .filter(|(k, _)| k.0 == m)
                .map(|(k, n)| (k.1, *n))
                .collect();
            let total: usize = of_m.iter().map(|x| x.1).sum();
            let (t, n) = of_m.into_iter().max_by_key(|x| x.1).unwrap();
            (m, t, n as f64 / total as f64)
        })
        .collect()
}

#[test]
fn masks_made_without_a_mask_follow_each_object_as_others_leave() {
    use perception::masks::{MaskConfig, MaskMaker, has_no_masks};
    let mut scene = generate(&GenerateConfig::new(1003, 5)).unwrap();
    let eye = eye(&scene);
    let mut maker = MaskMaker::new(MaskConfig::default());
    let frame = render(&scene, &eye, Some(3));
    assert!(!has_no_masks(&frame.labels));
    let made = maker.label(&frame.depth, &eye.k, &eye.camera).unwrap();
    let first = matched_labels(&made, &frame.labels);
    // One label per object, each on its own object's pixels.
    assert_eq!(first.len(), 5, "{first:?}");
    let objects: std::collections::BTreeSet<u16> = first.iter().map(|x| x.1).collect();
    assert_eq!(objects.len(), 5, "{first:?}");
    assert!(first.iter().all(|x| x.2 > 0.97), "{first:?}");
    // The table's pixels are the table's.
    let table = made
        .data
        .iter()
        .zip(&frame.labels.data)
        .filter(|(m, _)| **m == LabelImage::TABLE);
    let (n, right) = table.fold((0, 0), |(n, r), (_, t)| {
        (n + 1, r + usize::from(*t == LabelImage::TABLE))
    });
    assert!(n > 50_000 && right as f64 > 0.99 * n as f64, "{right}/{n}");
    // The most visible object leaves; the others keep their labels, its label is gone.
    let gone = first[0];
    let index = LabelImage::object_index(gone.1).unwrap();
    scene.objects.remove(index);
    let frame = render(&scene, &eye, Some(4));
    let made = maker.label(&frame.depth, &eye.k, &eye.camera).unwrap();
    let after = matched_labels(&made, &frame.labels);
    let truth_of = |v: &[(u16, u16, f64)], m: u16| v.iter().find(|x| x.0 == m).map(|x| x.1);
    assert_eq!(after.len(), 4, "{after:?}");
    assert!(truth_of(&after, gone.0).is_none());
    // Objects after the removed one moved down one index in the scene (and its labels).
    for (m, t, _) in &first[1..] {
        let shifted = if *t > gone.1 { t - 1 } else { *t };
        assert_eq!(truth_of(&after, *m), Some(shifted), "{first:?} → {after:?}");
    }
}
