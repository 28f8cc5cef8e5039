//! Criterion benchmarks: rendering one 640×480 depth frame of a 10-object scene, one
//! observation to the planner's clouds (depth → cloud → table → crop → FPS 4096 / 1024), and
//! the scene crop's farthest-point sampling alone.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::camera::LabelImage;
use kinematics::cell::Cell;
use kinematics::observation::observation_configuration;
use kinematics::{IkConfig, IkSolver, PandaModel};
use perception::cloud::depth_to_cloud;
use perception::crop::{centroid, crop_box, voxel_downsample};
use perception::fps::farthest_point_sampling;
use perception::observation::{TargetConfig, perceive_target};
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::scene::generate::{GenerateConfig, generate};

fn benches(c: &mut Criterion) {
    let scene = generate(&GenerateConfig::new(11, 10)).unwrap();
    let model = PandaModel::load_default().unwrap();
    let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default()).unwrap();
    let k = Cell::sim().intrinsics();
    let mount = Cell::sim().mount();
    let q = observation_configuration(&ik, &mount, &k, &scene.table).unwrap();
    let camera = mount.camera_pose(&model.hand_pose(&q));
    let render = RenderScene::new(&scene).unwrap();
    c.bench_function("render/depth_640x480_10_objects", |b| {
        b.iter(|| black_box(render.render(&k, black_box(&camera))))
    });
    let mut frame = render.render(&k, &camera);
    DepthNoise::default().apply(&mut frame.depth, 1);
    let config = TargetConfig::default();
    let target = LabelImage::object_label(0);
    c.bench_function("perception/observation_to_clouds", |b| {
        b.iter(|| {
            let cloud = depth_to_cloud(&frame.depth, Some(&frame.labels), &k, &camera).unwrap();
            black_box(perceive_target(&cloud, target, &config).unwrap())
        })
    });
    // The scene crop around the target as perception samples it: 4,096 of its voxels.
    let cloud = depth_to_cloud(&frame.depth, Some(&frame.labels), &k, &camera).unwrap();
    let centre = centroid(&cloud.with_label(target)).unwrap();
    let crop = crop_box(&cloud, &centre, &config.crop_half_extents);
    let crop = cloud.select(&voxel_downsample(&cloud.points, &crop, config.voxel));
    c.bench_function("perception/fps_scene_crop_4096", |b| {
        b.iter(|| black_box(farthest_point_sampling(black_box(&crop.points), 4096, 0)))
    });
    c.bench_function("perception/depth_to_cloud", |b| {
        b.iter(|| {
            black_box(depth_to_cloud(&frame.depth, Some(&frame.labels), &k, &camera).unwrap())
        })
    });
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(group);
