//! Criterion benchmarks: one 7-DoF state-to-state trajectory, and a full pre-grasp +
//! approach + lift plan.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use planner::motion::pick::{PickRequest, plan_pick};
use planner::motion::{JointTrajectory, LineSampling, MotionLimits};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn benches(c: &mut Criterion) {
    let limits = MotionLimits::default();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let l = limits.joint;
    let pairs: Vec<(JointVector, JointVector)> = (0..256)
        .map(|_| {
            let mut r = || -> JointVector {
                std::array::from_fn(|j| rng.random_range(l.q_min[j]..l.q_max[j]))
            };
            (r(), r())
        })
        .collect();
    let mut i = 0;
    c.bench_function("motion/joint_trajectory_7dof", |b| {
        b.iter(|| {
            i = (i + 1) % pairs.len();
            black_box(JointTrajectory::plan(&pairs[i].0, &pairs[i].1, &limits).unwrap())
        })
    });

    let model = PandaModel::load_default().unwrap();
    let ik = IkSolver::new(model, limits.joint, IkConfig::default()).unwrap();
    let grasp = Isometry3::from_parts(
        Translation3::new(0.5, 0.05, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let request = PickRequest::new(READY, grasp);
    let sampling = LineSampling::default();
    c.bench_function("motion/pick_plan_pregrasp_approach_lift", |b| {
        b.iter(|| black_box(plan_pick(&ik, &limits, &sampling, black_box(&request)).unwrap()))
    });
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(group);
