//! Self-collision and obstacle queries of the arm's convex pieces.

use std::sync::OnceLock;

use kinematics::collision::mesh::DecompositionParams;
use kinematics::collision::{PointCloudObstacle, ShapeObstacles, VoxelGrid};
use kinematics::{ArmCollision, Link, LinkSet, PandaModel};
use parry3d::math::{Isometry, Point, Vector};
use parry3d::shape::SharedShape;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn setup() -> &'static (PandaModel, ArmCollision) {
    static S: OnceLock<(PandaModel, ArmCollision)> = OnceLock::new();
    S.get_or_init(|| {
        let model = PandaModel::load_default().unwrap();
        let arm = ArmCollision::load(&model, &DecompositionParams::default()).unwrap();
        (model, arm)
    })
}

#[test]
fn every_link_with_a_mesh_has_pieces() {
    let (_, arm) = setup();
    for link in [
        Link::Link0,
        Link::Link3,
        Link::Link7,
        Link::Hand,
        Link::LeftFinger,
        Link::RightFinger,
    ] {
        let n = arm.pieces().iter().filter(|p| p.link == link).count();
        assert!(n >= 1, "{link:?} has no convex piece");
    }
    assert!(arm.pieces().iter().all(|p| p.link != Link::Link8));
}

#[test]
fn pieces_enclose_the_mesh_vertices() {
    let (model, arm) = setup();
    for link in [Link::Link4, Link::Hand] {
        let m = &model.collision[link.index()][0];
        let mesh = kinematics::collision::mesh::load_obj(&m.file, [1.0; 3]).unwrap();
        let pieces: Vec<_> = arm.pieces().iter().filter(|p| p.link == link).collect();
        // Each vertex, as a cube of 20 µm, touches some piece.
        let ball = parry3d::shape::Cuboid::new(Vector::repeat(1e-5));
        for v in &mesh.vertices {
            let at = Isometry::translation(v.x, v.y, v.z);
            let inside = pieces.iter().any(|p| {
                parry3d::query::intersection_test(&Isometry::identity(), &p.shape, &at, &ball)
                    .unwrap()
            });
            assert!(inside, "{link:?} vertex {v:?} lies outside every piece");
        }
        // And a point 2 cm beyond the mesh's bounding box touches none.
        let far = mesh.vertices.iter().fold(f64::MIN, |m, v| m.max(v.x)) + 0.02;
        let at = Isometry::translation(far, 0.0, 0.0);
        assert!(!pieces.iter().any(|p| {
            parry3d::query::intersection_test(&Isometry::identity(), &p.shape, &at, &ball).unwrap()
        }));
    }
}

#[test]
fn ready_pose_is_free_and_a_folded_arm_collides() {
    let (model, arm) = setup();
    for opening in [0.0, 0.04, 0.08] {
        assert_eq!(arm.self_collision(&model.link_poses(&READY, opening)), None);
    }
    // Shoulder bent fully back and elbow folded: the hand hits link 1.
    let folded = [0.0, -1.7, 0.0, -3.0, 0.0, 0.5, 0.0];
    let hit = arm.self_collision(&model.link_poses(&folded, 0.04));
    assert!(hit.is_some(), "folded arm reported free");
    let (a, b) = hit.unwrap();
    assert!(!arm.is_ignored(a, b));
    // Adjacent links are never reported.
    assert!(arm.is_ignored(Link::Link3, Link::Link4));
    assert!(arm.is_ignored(Link::Link7, Link::Hand));
    assert!(!arm.is_ignored(Link::Link0, Link::Hand));
}

/// A 10 cm cube straddling the fingertips of the ready pose.
fn cube_at_fingertips(model: &PandaModel) -> (Isometry<f64>, SharedShape) {
    let tip = model
        .link_poses(&READY, 0.08)
        .get(Link::GraspTarget)
        .translation
        .vector;
    let pose = Isometry::translation(tip.x, tip.y, tip.z);
    (pose, SharedShape::cuboid(0.05, 0.05, 0.05))
}

#[test]
fn shape_obstacles() {
    let (model, arm) = setup();
    let poses = model.link_poses(&READY, 0.08);
    let (pose, cube) = cube_at_fingertips(model);
    let mut obstacles = ShapeObstacles::new();
    obstacles.push(pose, cube.clone());
    let hit = arm.obstacle_collision(&poses, LinkSet::ALL, &obstacles);
    assert!(
        matches!(hit, Some(Link::Hand | Link::LeftFinger | Link::RightFinger)),
        "{hit:?}"
    );
    // The same cube 30 cm to the side touches nothing.
    let mut away = ShapeObstacles::new();
    away.push(Isometry::translation(0.0, 0.3, 0.0) * pose, cube);
    assert_eq!(arm.obstacle_collision(&poses, LinkSet::ALL, &away), None);
    // The table top under the base touches link 0 only.
    let mut table = ShapeObstacles::new();
    table.push(
        Isometry::translation(0.5, 0.0, -0.01),
        SharedShape::cuboid(1.0, 1.0, 0.0105),
    );
    assert_eq!(
        arm.obstacle_collision(&poses, LinkSet::ALL, &table),
        Some(Link::Link0)
    );
    let above_base = LinkSet::ALL.without(LinkSet::of(Link::Link0));
    assert_eq!(arm.obstacle_collision(&poses, above_base, &table), None);
}

/// Points filling the cube at the fingertips on a 5 mm lattice.
fn cube_points(model: &PandaModel) -> Vec<Point<f64>> {
    let (pose, _) = cube_at_fingertips(model);
    let mut pts = Vec::new();
    for i in 0..=20 {
        for j in 0..=20 {
            for k in 0..=20 {
                let v = Vector::new(i as f64, j as f64, k as f64) * 0.005 - Vector::repeat(0.05);
                pts.push(pose * Point::from(v));
            }
        }
    }
    pts
}

#[test]
fn voxel_grid_obstacle() {
    let (model, arm) = setup();
    let poses = model.link_poses(&READY, 0.08);
    let grid = VoxelGrid::from_points(&cube_points(model), 0.02).unwrap();
    assert!(grid.occupied_count() > 100);
    let hit = arm.obstacle_collision(&poses, LinkSet::ALL, &grid);
    assert!(hit.is_some());
    // Moving the arm away (joint 1 turned by 90°) clears it.
    let mut turned = READY;
    turned[0] = 1.57;
    assert_eq!(
        arm.obstacle_collision(&model.link_poses(&turned, 0.08), LinkSet::ALL, &grid),
        None
    );
    assert!(VoxelGrid::from_points(&[], -1.0).is_err());
}

#[test]
fn point_cloud_with_margin() {
    let (model, arm) = setup();
    let poses = model.link_poses(&READY, 0.08);
    let tip = poses.get(Link::GraspTarget).translation.vector;
    // One point 3 cm below the fingertips: clear with a 1 cm margin, hit with a 5 cm one.
    let p = Point::new(tip.x, tip.y, tip.z - 0.03);
    let hand = LinkSet::hand();
    let tight = PointCloudObstacle::new(&[p], 0.01).unwrap();
    assert_eq!(arm.obstacle_collision(&poses, hand, &tight), None);
    let wide = PointCloudObstacle::new(&[p], 0.05).unwrap();
    assert!(arm.obstacle_collision(&poses, hand, &wide).is_some());
    // The full cube is hit with no margin at all; NaN points are ignored.
    let mut pts = cube_points(model);
    pts.push(Point::new(f64::NAN, 0.0, 0.0));
    let cloud = PointCloudObstacle::new(&pts, 0.0).unwrap();
    assert!(
        arm.obstacle_collision(&poses, LinkSet::ALL, &cloud)
            .is_some()
    );
    assert!(PointCloudObstacle::new(&pts, f64::NAN).is_err());
}

#[test]
fn placed_pieces_have_their_exact_bounding_boxes_and_the_same_answers() {
    use parry3d::shape::Shape;
    let (model, arm) = setup();
    // A cube the hand touches at READY and misses elsewhere.
    let (pose, cube) = cube_at_fingertips(model);
    let mut table = ShapeObstacles::new();
    table.push(pose, cube);
    let mut hits = 0;
    for q in [
        READY,
        [0.3, 0.2, -0.4, -1.9, 0.5, 2.0, -0.3],
        [0.0, -1.7, 0.0, -3.0, 0.0, 0.5, 0.0],
    ] {
        let poses = model.link_poses(&q, 0.06);
        for p in arm.posed(&poses, LinkSet::ALL) {
            let exact = p.shape.compute_aabb(&p.pose);
            let d = (p.aabb.mins - exact.mins).norm() + (p.aabb.maxs - exact.maxs).norm();
            assert!(d < 1e-12, "{:?}: {:?} vs {exact:?}", p.link, p.aabb);
        }
        let placed = arm.place(&poses);
        assert_eq!(placed.self_collision(), arm.self_collision(&poses));
        hits += placed.obstacle_collision(LinkSet::ALL, &table).is_some() as usize;
        assert_eq!(
            placed.obstacle_collision(LinkSet::ALL, &table),
            arm.obstacle_collision(&poses, LinkSet::ALL, &table)
        );
    }
    assert_eq!(hits, 1, "the cube is touched at READY only");
}

/// The definitions the placed arm's broad phase must agree with: every pair of pieces with
/// their exact boxes, every piece of `links` against `obstacle`.
fn brute_self_collision(arm: &ArmCollision, poses: &kinematics::LinkPoses) -> Option<(Link, Link)> {
    use parry3d::bounding_volume::BoundingVolume;
    let pieces: Vec<_> = arm.posed(poses, LinkSet::ALL).collect();
    for (i, a) in pieces.iter().enumerate() {
        for b in &pieces[i + 1..] {
            if arm.is_ignored(a.link, b.link) || !a.aabb.intersects(&b.aabb) {
                continue;
            }
            if parry3d::query::intersection_test(&a.pose, a.shape, &b.pose, b.shape).unwrap() {
                return Some((a.link, b.link));
            }
        }
    }
    None
}

#[test]
fn the_broad_phase_finds_what_every_pair_and_every_piece_find() {
    use kinematics::collision::Obstacle;
    use rand::{Rng, SeedableRng};
    let (model, arm) = setup();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    // A table top 5 cm under the base's top, a floor, a grid and a cloud over a box of points in
    // front of the arm.
    let mut table = ShapeObstacles::new();
    table.push(
        Isometry::translation(0.5, 0.0, -0.03),
        SharedShape::cuboid(0.6, 0.8, 0.02),
    );
    // A tilted floor as a half-space, as the path check's table is.
    let mut floor = ShapeObstacles::new();
    floor.push(
        Isometry::translation(0.0, 0.0, 0.02),
        SharedShape::halfspace(nalgebra::Unit::new_normalize(Vector::new(0.05, -0.02, 1.0))),
    );
    let points: Vec<Point<f64>> = (0..600)
        .map(|_| {
            Point::new(
                rng.random_range(0.25..0.7),
                rng.random_range(-0.3..0.3),
                rng.random_range(0.0..0.35),
            )
        })
        .collect();
    let grid = VoxelGrid::from_points(&points, 0.01).unwrap();
    let cloud = PointCloudObstacle::new(&points[..150], 0.01).unwrap();
    let obstacles: [&dyn Obstacle; 4] = [&table, &floor, &grid, &cloud];
    let limits = &model.limits;
    let (mut selfs, mut hits, mut misses) = (0, 0, 0);
    for _ in 0..800 {
        let q: [f64; 7] =
            std::array::from_fn(|j| rng.random_range(limits.q_min[j]..limits.q_max[j]));
        let poses = model.link_poses(&q, rng.random_range(0.0..0.08));
        let placed = arm.place(&poses);
        let brute = brute_self_collision(arm, &poses);
        assert_eq!(placed.self_collision(), brute, "{q:?}");
        selfs += brute.is_some() as usize;
        for links in [
            LinkSet::ALL,
            LinkSet::hand(),
            LinkSet::ALL.without(LinkSet::fingers()),
        ] {
            for o in obstacles {
                let every = arm
                    .posed(&poses, links)
                    .find(|p| o.intersects(p))
                    .map(|p| p.link);
                assert_eq!(placed.obstacle_collision(links, o), every, "{q:?}");
                if every.is_some() {
                    hits += 1;
                } else {
                    misses += 1;
                }
            }
        }
        // A piece that touches an obstacle may touch it by its exact box too.
        for p in arm.posed(&poses, LinkSet::ALL) {
            for o in obstacles {
                assert!(!o.intersects(&p) || o.may_touch(&p.aabb));
            }
        }
    }
    // Both answers occur often enough for the comparison to mean something.
    assert!(
        selfs > 20 && hits > 200 && misses > 200,
        "{selfs} {hits} {misses}"
    );
}
