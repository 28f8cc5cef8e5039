//! The simulated robot's physics: closing the gripper around a box and lifting carries the
//! box with the hand; lifting an open hand leaves it on the table; sweeping the hand through
//! the box pushes it.

use clutch_tests::{one_box_scene, quintic};
use hw::driver::Driver;
use hw::driver::sim::{SimConfig, SimDriver};
use hw::messages::{GripperAction, GripperRequest, GripperResponse, RobotMode};
use kinematics::cell::Cell;
use kinematics::frames::grasp_from_hand;
use kinematics::{FRANKA_LIMITS, IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
const BOX: [f64; 3] = [0.05, 0.05, 0.08];

/// The hand pointing down with its fingers closing along world y, palm at `height`.
fn hand_over_box(height: f64) -> Isometry3<f64> {
    let r = Matrix3::from_columns(&[
        Vector3::new(-1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
    ]);
    Isometry3::from_parts(
        Vector3::new(0.5, 0.0, height).into(),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

fn ik(hand: &Isometry3<f64>, seed: &JointVector) -> JointVector {
    let solver = IkSolver::new(
        PandaModel::load_default().unwrap(),
        FRANKA_LIMITS,
        IkConfig::default(),
    )
    .unwrap();
    solver
        .solve_nearest(&grasp_from_hand(hand), seed)
        .unwrap()
        .q
}

/// The one-box world with the arm at `start`, after the box has settled on the table.
fn settled_driver(start: JointVector) -> SimDriver {
    let mut d = SimDriver::new(SimConfig {
        scene: one_box_scene(BOX, 0.5, 0.0),
        start,
        physics_every: 4,
        camera_noise: false,
        camera_masks: true,
        camera: (&Cell::sim()).into(),
        faults: Vec::new(),
    })
    .unwrap();
    for _ in 0..500 {
        d.cycle(None);
    }
    d
}

/// Runs cycles with no command until the gripper answers.
fn gripper(d: &mut SimDriver, request: GripperRequest) -> GripperResponse {
    d.gripper_start(&request).unwrap();
    for _ in 0..5000 {
        d.cycle(None);
        if let Some(r) = d.gripper_done() {
            return r;
        }
    }
    panic!("the gripper never finished {request:?}");
}

/// Descends over the box, optionally grasps it, lifts 10 cm; the box's pose before and after
/// with the grasp's answer.
fn pick(close: bool) -> (Isometry3<f64>, Isometry3<f64>, Option<GripperResponse>) {
    // Fingertip centre 3 cm below the box's top (TCP 0.1034 m below the palm).
    let grasp_height = BOX[2] - 0.03 + 0.1034;
    let above = ik(&hand_over_box(grasp_height + 0.1), &READY);
    let at = ik(&hand_over_box(grasp_height), &above);
    let mut d = settled_driver(above);
    let before = d.object_pose(0);
    for c in quintic(&above, &at, 2.0) {
        let s = d.cycle(Some(&c)).unwrap();
        assert_eq!(s.errors, 0);
    }
    let answer = close.then(|| {
        gripper(
            &mut d,
            GripperRequest {
                action: GripperAction::Grasp as u32,
                width: 0.05,
                speed: 0.05,
                force: 20.0,
                epsilon_inner: 0.005,
                epsilon_outer: 0.005,
            },
        )
    });
    let mut times = Vec::with_capacity(2001);
    for c in quintic(&at, &above, 2.0) {
        let t = std::time::Instant::now();
        let s = d.cycle(Some(&c)).unwrap();
        times.push(t.elapsed().as_micros());
        assert_eq!(s.errors, 0);
    }
    times.sort_unstable();
    eprintln!(
        "sim cycle while lifting: median {} µs, p99 {} µs, max {} µs",
        times[times.len() / 2],
        times[times.len() * 99 / 100],
        times.last().unwrap()
    );
    for _ in 0..500 {
        d.cycle(None);
    }
    assert_eq!(RobotMode::from_wire(d.state().mode), Some(RobotMode::Idle));
    (before, d.object_pose(0), answer)
}

/// One after the other: each simulated robot publishes the one camera of the contract.
#[test]
fn the_simulated_hand_carries_what_it_grasps() {
    closing_around_a_box_and_lifting_carries_the_box();
    lifting_an_open_hand_leaves_the_box_on_the_table();
    sweeping_the_hand_through_a_box_pushes_it();
}

fn sweeping_the_hand_through_a_box_pushes_it() {
    // The open hand beside the box (10 cm along +y), fingertips at half the box's height,
    // then joint 1 turns so that the hand sweeps along −y through where the box stands.
    let low = BOX[2] * 0.5 + 0.1034;
    let mut beside = hand_over_box(low);
    beside.translation.y = 0.1;
    let start = ik(&beside, &READY);
    let mut end = start;
    end[0] -= 0.4;
    let mut d = settled_driver(start);
    let before = d.object_pose(0);
    for c in quintic(&start, &end, 2.0) {
        assert_eq!(d.cycle(Some(&c)).unwrap().errors, 0);
    }
    for _ in 0..500 {
        d.cycle(None);
    }
    let after = d.object_pose(0);
    // Pushed along, or tipped over by the fingers (the box stands 8 cm tall on 5 cm).
    let pushed = before.translation.y - after.translation.y;
    let turned = after.rotation.angle_to(&before.rotation);
    eprintln!("box pushed {pushed:.3} m along −y, turned {turned:.2} rad");
    assert!(
        pushed > 0.01 && (pushed > 0.03 || turned > 0.5),
        "the box moved {pushed} m and turned {turned} rad"
    );
}

fn closing_around_a_box_and_lifting_carries_the_box() {
    let (before, after, answer) = pick(true);
    let answer = answer.unwrap();
    assert_eq!((answer.accepted, answer.grasped), (1, 1), "{answer:?}");
    assert!(
        (answer.width - 0.05).abs() < 0.004,
        "closed to {} m",
        answer.width
    );
    let rise = after.translation.z - before.translation.z;
    eprintln!("box rose {rise:.4} m");
    assert!((rise - 0.1).abs() < 0.01, "the box rose {rise} m, not 0.1");
    let drift = (after.translation.vector.xy() - before.translation.vector.xy()).norm();
    assert!(drift < 0.01, "the box slid {drift} m sideways in the hand");
}

fn lifting_an_open_hand_leaves_the_box_on_the_table() {
    let (before, after, _) = pick(false);
    let moved = (after.translation.vector - before.translation.vector).norm();
    assert!(moved < 0.005, "the box moved {moved} m");
}
