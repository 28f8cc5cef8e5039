use super::*;

fn parse(text: &str) -> Result<Cell, CellError> {
    Cell::from_toml(text, "test.toml".as_ref())
}

const SIM: &str = include_str!("../../../cells/sim.toml");

/// The shipped cell with the line starting `key =` replaced by `line` (or removed when empty).
fn edited(key: &str, line: &str) -> String {
    let mut found = false;
    let out: Vec<&str> = SIM
        .lines()
        .map(|l| {
            if !found && l.split('=').next().is_some_and(|k| k.trim() == key) {
                found = true;
                line
            } else {
                l
            }
        })
        .collect();
    assert!(found, "no key {key} in cells/sim.toml");
    out.join("\n")
}

fn key_error(text: &str) -> (String, Option<usize>, String) {
    match parse(text) {
        Err(CellError::Key {
            key, line, reason, ..
        }) => (key, line, reason),
        other => panic!("expected a key error, got {other:?}"),
    }
}

#[test]
fn the_shipped_cell_is_the_simulated_one() {
    // A D415 at 640×480 clamped to the side of the hand: 6 cm along the hand's −x, 4 cm
    // along +z from the palm, looking along the approach (optical z = hand z), the image x
    // along the hand's −y, tilted 10° towards the fingers.
    let cell = Cell::sim();
    let k = cell.intrinsics();
    assert_eq!(
        (k.width, k.height, k.fx, k.min_depth),
        (640, 480, 502.0, 0.16)
    );
    let mount = cell.mount().hand_from_camera;
    assert!((mount.translation.vector - Vector3::new(-0.06, 0.0, 0.04)).norm() < 1e-12);
    let r = mount.rotation;
    let tilt = 10f64.to_radians();
    assert!((r * Vector3::x() + Vector3::y()).norm() < 1e-9);
    let z = r * Vector3::z();
    assert!(
        (z - Vector3::new(tilt.sin(), 0.0, tilt.cos())).norm() < 1e-9,
        "{z}"
    );
    let table = cell.table().unwrap();
    assert_eq!(
        (table.center, table.size, table.top_height),
        ([0.55, 0.0], [0.6, 0.8], 0.0)
    );
    assert_eq!(cell.observation.joints, None);
}

#[test]
fn the_drop_zone_points_the_hand_down_beside_the_table() {
    let cell = Cell::sim();
    let hand = crate::frames::hand_from_grasp(&cell.drop_pose());
    assert!((hand.translation.vector - Vector3::new(0.40, 0.55, 0.30)).norm() < 1e-12);
    assert!((hand.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    assert!((hand.rotation * Vector3::x() + Vector3::x()).norm() < 1e-12);
    let turned = Cell {
        drop: DropCell {
            yaw: std::f64::consts::FRAC_PI_2,
            ..cell.drop
        },
        ..cell
    };
    let hand = crate::frames::hand_from_grasp(&turned.drop_pose());
    assert!((hand.rotation * Vector3::x() + Vector3::y()).norm() < 1e-12);
}

#[test]
fn a_wrong_type_names_its_key_and_line() {
    let (key, line, reason) = key_error(&edited("fx", "fx = \"wide\""));
    assert_eq!(key, "camera.fx");
    let expected = SIM.lines().position(|l| l.starts_with("fx =")).unwrap() + 1;
    assert_eq!(line, Some(expected));
    assert!(reason.contains("invalid type"), "{reason}");
}

#[test]
fn an_unknown_or_missing_key_is_named() {
    let (key, _, reason) = key_error(&edited("jerk_scale", "jerk_scal = 0.1"));
    assert!(key.starts_with("robot"), "{key}");
    assert!(reason.contains("jerk_scal"), "{reason}");
    let (key, _, reason) = key_error(&edited("grasp_force", ""));
    assert_eq!(key, "hand");
    assert!(reason.contains("missing field `grasp_force`"), "{reason}");
}

#[test]
fn a_value_that_makes_no_sense_names_its_key() {
    for (key, line, named) in [
        (
            "velocity_scale",
            "velocity_scale = 1.5",
            "robot.velocity_scale",
        ),
        ("grasp_force", "grasp_force = -3", "hand.grasp_force"),
        ("max_depth", "max_depth = 0.1", "camera"),
        (
            "quaternion",
            "quaternion = [0.0, 0.0, 0.0, 2.0]",
            "camera.mount.quaternion",
        ),
        ("position", "position = [0.5, 0.0, 0.3]", "drop.position"),
        ("max_lift", "max_lift = 0.05", "motion.max_lift"),
        ("top_height", "", "table.top_height"),
    ] {
        let (key, at, reason) = key_error(&edited(key, line));
        assert_eq!(key, named, "{reason}");
        if !line.is_empty() && named.contains('.') {
            assert!(at.is_some(), "{named}: no line");
        }
    }
}

#[test]
fn an_estimated_table_needs_the_observation_joints() {
    let text = SIM
        .replace("center = [0.55, 0.0]", "estimate = true")
        .replace("size = [0.6, 0.8]", "")
        .replace("top_height = 0.0", "");
    let text = text
        .lines()
        .filter(|l| {
            !l.trim_start().starts_with("size =") && !l.trim_start().starts_with("top_height =")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let (key, _, _) = key_error(&text);
    assert_eq!(key, "observation.joints");
    let with_joints = text.replace("# joints = [", "joints = [");
    let cell = parse(&with_joints).unwrap();
    assert_eq!(cell.table(), None);
    assert_eq!(cell.observation.joints.unwrap()[3], -2.356);
}

#[test]
fn a_syntax_error_names_its_line() {
    match parse("[robot]\nvelocity_scale = = 1\n") {
        Err(CellError::Syntax { line, .. }) => assert_eq!(line, 2),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_saved_cell_reads_back_the_same() {
    let dir = std::env::temp_dir().join(format!("clutch-cell-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cell.toml");
    let moved = Cell::sim().on_table(&Table {
        center: [0.6, 0.1],
        size: [0.5, 0.6],
        top_height: 0.05,
    });
    moved.save(&path, "written by a test").unwrap();
    assert_eq!(Cell::load(&path).unwrap(), moved);
    assert!(matches!(
        Cell::load(&dir.join("none.toml")),
        Err(CellError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}
