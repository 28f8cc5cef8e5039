//! Criterion benchmark: the points-between-fingers gate (the learned methods' test of every
//! proposal the refinement makes) on 300 grasps around a 1,024-point box.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use planner::grasp::quality::{BetweenFingers, GatePoints};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn benches(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // The visible top and two sides of a 6 × 4 × 10 cm box, 1,024 points.
    let object: Vec<Point3<f32>> = (0..1024)
        .map(|i| {
            let (u, v) = (rng.random::<f32>(), rng.random::<f32>());
            match i % 3 {
                0 => Point3::new(-0.03 + 0.06 * u, -0.02 + 0.04 * v, 0.1),
                1 => Point3::new(0.03, -0.02 + 0.04 * u, 0.1 * v),
                _ => Point3::new(-0.03 + 0.06 * u, -0.02, 0.1 * v),
            }
        })
        .collect();
    // Grasps from above and the sides, the fingertips within 5 cm of the box's top centre.
    let grasps: Vec<Grasp> = (0..300)
        .map(|_| {
            let turn = UnitQuaternion::from_euler_angles(
                std::f64::consts::PI + rng.random_range(-0.8..0.8),
                rng.random_range(-0.8..0.8),
                rng.random_range(-3.2..3.2),
            );
            let tips = Vector3::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
                rng.random_range(0.05..0.12),
            );
            let pose = Isometry3::from_parts(Translation3::from(tips), turn)
                * Isometry3::translation(0.0, 0.0, -0.1);
            Grasp { pose, width: 0.08 }
        })
        .collect();
    let object = GatePoints::new(&object);
    let gate = BetweenFingers::default();
    c.bench_function("grasp/gate_300_grasps_1024_points", |b| {
        b.iter(|| {
            let open = grasps
                .iter()
                .filter(|g| gate.score(g, black_box(&object)) > 0.0)
                .count();
            black_box(open)
        })
    });
}

criterion_group!(gate, benches);
criterion_main!(gate);
