//! Criterion benchmarks: forward kinematics, IK (closed form for one q7, swept, searched from
//! the seed, with refinement), and self-collision.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::collision::mesh::DecompositionParams;
use kinematics::{ArmCollision, IkConfig, IkSolver, PandaModel, Q7Choice};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn random_configurations(model: &PandaModel, n: usize) -> Vec<[f64; 7]> {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let l = model.limits;
    (0..n)
        .map(|_| std::array::from_fn(|j| rng.random_range(l.q_min[j]..l.q_max[j])))
        .collect()
}

fn solver(model: &PandaModel, q7: Q7Choice, polish: bool) -> IkSolver {
    let config = IkConfig {
        q7,
        polish,
        ..IkConfig::default()
    };
    IkSolver::new(model.clone(), model.limits, config).unwrap()
}

fn benches(c: &mut Criterion) {
    let model = PandaModel::load_default().unwrap();
    let qs = random_configurations(&model, 256);
    let targets: Vec<Isometry3<f64>> = qs.iter().map(|q| model.grasp_pose(q)).collect();

    let mut i = 0;
    c.bench_function("fk/grasp_pose", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(model.grasp_pose(black_box(&qs[i])))
        })
    });
    c.bench_function("fk/all_links", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(model.link_poses(black_box(&qs[i]), 0.04))
        })
    });
    let chain = k::SerialChain::from_end(
        k::Chain::<f64>::from_urdf_file(kinematics::model::default_urdf_path())
            .unwrap()
            .find("panda_hand_joint")
            .unwrap(),
    );
    c.bench_function("fk/k_crate_hand_pose", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            chain.set_joint_positions_clamped(black_box(&qs[i]));
            black_box(chain.end_transform())
        })
    });

    let fixed = solver(&model, Q7Choice::Fixed(0.0), false);
    c.bench_function("ik/analytic_one_q7", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(fixed.solve_q7(black_box(&targets[i]), qs[i][6], 0.0))
        })
    });
    for (name, q7, polish) in [
        ("ik/sweep24", Q7Choice::Sweep { samples: 24 }, false),
        ("ik/near_seed", Q7Choice::NearSeed { step: 0.1 }, false),
        (
            "ik/near_seed_refined",
            Q7Choice::NearSeed { step: 0.1 },
            true,
        ),
        ("ik/sweep24_refined", Q7Choice::Sweep { samples: 24 }, true),
    ] {
        let s = solver(&model, q7, polish);
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(s.solve(black_box(&targets[i]), &READY).ok())
            })
        });
    }

    let arm = ArmCollision::load(&model, &DecompositionParams::default()).unwrap();
    let ready = model.link_poses(&READY, 0.04);
    c.bench_function("collision/self_ready_pose", |b| {
        b.iter(|| black_box(arm.self_collision(black_box(&ready))))
    });
    let poses: Vec<_> = qs.iter().map(|q| model.link_poses(q, 0.04)).collect();
    c.bench_function("collision/self_random", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            black_box(arm.self_collision(black_box(&poses[i])))
        })
    });
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(group);
