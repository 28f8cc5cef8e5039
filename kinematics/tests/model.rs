//! Loading the Panda URDF, and the errors a broken one gives.

use std::path::PathBuf;

use kinematics::model::default_urdf_path;
use kinematics::{KinematicsError, Link, PandaModel};

/// Writes a variant of the shipped URDF into a fresh folder whose `meshes` links to the real
/// ones, and loads it.
fn load_variant(
    name: &str,
    edit: impl Fn(&str) -> String,
) -> (PathBuf, kinematics::Result<PandaModel>) {
    let original = std::fs::read_to_string(default_urdf_path()).unwrap();
    let dir = std::env::temp_dir().join(format!("clutch-urdf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let meshes = dir.join("meshes");
    if !meshes.exists() {
        std::os::unix::fs::symlink(
            default_urdf_path().parent().unwrap().join("meshes"),
            &meshes,
        )
        .unwrap();
    }
    let file = dir.join("panda.urdf");
    std::fs::write(&file, edit(&original)).unwrap();
    let result = PandaModel::load(&file);
    (file, result)
}

fn element_error(result: kinematics::Result<PandaModel>) -> (String, String) {
    match result {
        Err(KinematicsError::UrdfElement {
            element, reason, ..
        }) => (element, reason),
        other => panic!("expected an element error, got {other:?}"),
    }
}

#[test]
fn shipped_urdf_loads_with_meshes_for_every_link() {
    let model = PandaModel::load_default().unwrap();
    assert_eq!(model.joints[3].name, "panda_joint4");
    assert!((model.max_opening() - 0.08).abs() < 1e-12);
    for link in [Link::Link0, Link::Link7, Link::Hand, Link::RightFinger] {
        let meshes = &model.collision[link.index()];
        assert_eq!(meshes.len(), 1, "{link:?}");
        assert!(meshes[0].file.is_file());
    }
    assert!(model.collision[Link::Link8.index()].is_empty());
}

#[test]
fn malformed_urdfs_name_the_file_and_element() {
    let (file, r) = load_variant("xyz", |s| {
        s.replacen("xyz=\"0 0 0.333\"", "xyz=\"0 zero 0.333\"", 1)
    });
    let msg = r.as_ref().unwrap_err().to_string();
    assert!(msg.contains(file.to_str().unwrap()), "{msg}");
    let (element, _) = element_error(r);
    assert!(
        element.contains("joint panda_joint1/origin @xyz"),
        "{element}"
    );

    let (_, r) = load_variant("nesting", |s| {
        s.replacen(
            "<parent link=\"panda_link3\"/>",
            "<parent link=\"panda_link3\">",
            1,
        )
    });
    let (element, _) = element_error(r);
    assert!(element.starts_with("line "), "{element}");

    let (_, r) = load_variant("joint", |s| s.replace("panda_joint4", "panda_joint_four"));
    assert_eq!(element_error(r).0, "joint panda_joint4");

    let (_, r) = load_variant("mesh", |s| {
        s.replace("collision/link3.obj", "collision/link33.obj")
    });
    let (element, reason) = element_error(r);
    assert!(element.contains("link panda_link3/collision"), "{element}");
    assert!(reason.contains("link33.obj"), "{reason}");

    let (_, r) = load_variant("type", |s| {
        s.replacen(
            "name=\"panda_joint2\" type=\"revolute\"",
            "name=\"panda_joint2\" type=\"prismatic\"",
            1,
        )
    });
    assert_eq!(element_error(r).0, "joint panda_joint2");

    let missing = PandaModel::load("/nonexistent/panda.urdf").unwrap_err();
    assert!(matches!(missing, KinematicsError::UrdfRead { .. }));
    assert!(missing.to_string().contains("/nonexistent/panda.urdf"));
}

#[test]
fn a_broken_mesh_names_its_file() {
    let dir = std::env::temp_dir().join(format!("clutch-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("broken.obj");
    std::fs::write(&file, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let err = kinematics::collision::mesh::load_obj(&file, [1.0; 3]).unwrap_err();
    assert!(matches!(err, KinematicsError::Mesh { .. }), "{err}");
    assert!(err.to_string().contains("broken.obj"));
}
