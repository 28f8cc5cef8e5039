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
