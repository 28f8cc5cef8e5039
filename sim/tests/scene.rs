//! Scene generation, files and validation.

use std::path::{Path, PathBuf};

use sim::scene::generate::{GenerateConfig, Layout, generate};
use sim::{Scene, SimError};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clutch-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn generated_scenes_are_valid_reproducible_and_round_trip() {
    for (seed, layout) in [
        (1, Layout::Loose),
        (2, Layout::Loose),
        (3, Layout::Packed),
        (4, Layout::Packed),
    ] {
        let config = GenerateConfig {
            layout,
            ..GenerateConfig::new(seed, 8)
        };
        let t = std::time::Instant::now();
        let scene = generate(&config).unwrap();
        eprintln!("seed {seed} {}: {:?}", layout.name(), t.elapsed());
        assert_eq!(scene.objects.len(), 8);
        scene.validate("<generated>").unwrap();
        assert_eq!(generate(&config).unwrap(), scene, "same seed, same scene");
        let path = tmp(&format!("scene-{seed}.json"));
        scene.save(&path).unwrap();
        let mut back = Scene::load(&path).unwrap();
        back.base = scene.base.clone();
        assert_eq!(back, scene);
        // Objects rest on the table and do not overlap each other much.
        for i in 0..scene.objects.len() {
            let m = scene.world_mesh(i).unwrap();
            let low = m.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
            assert!(low.abs() < 0.003, "object {i} lowest point at {low}");
        }
    }
    assert_ne!(
        generate(&GenerateConfig::new(1, 8)).unwrap(),
        generate(&GenerateConfig::new(2, 8)).unwrap()
    );
}

/// A pile: most objects touching another (within 1 cm; one that rolls away is a pile's too),
/// some resting on others rather than on the table.
#[test]
fn a_pile_is_stacked_and_touching_on_its_patch() {
    use parry3d::query;
    use parry3d::shape::ConvexPolyhedron;
    let (mut stacked, mut apart) = (0, 0);
    for seed in [1, 2, 3] {
        let config = GenerateConfig {
            layout: Layout::Pile,
            ..GenerateConfig::new(seed, 6)
        };
        let scene = generate(&config).unwrap();
        assert_eq!(scene.objects.len(), 6);
        scene.validate("<generated>").unwrap();
        assert_eq!(generate(&config).unwrap(), scene, "same seed, same pile");
        let hulls: Vec<ConvexPolyhedron> = (0..6)
            .map(|i| {
                let m = scene.world_mesh(i).unwrap();
                ConvexPolyhedron::from_convex_hull(&m.vertices).unwrap()
            })
            .collect();
        let t = &scene.table;
        for (i, hull) in hulls.iter().enumerate() {
            let nearest = hulls
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, other)| {
                    let id = nalgebra::Isometry3::identity();
                    query::distance(&id, hull, &id, other).unwrap()
                })
                .fold(f64::INFINITY, f64::min);
            if nearest > 0.01 {
                eprintln!("seed {seed}: object {i} rests {nearest:.3} m from the rest");
                apart += 1;
            }
            let m = scene.world_mesh(i).unwrap();
            let low = m.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
            if low > t.top_height + 0.01 {
                stacked += 1;
            }
        }
    }
    assert!(stacked > 0, "no object of three piles rests on another");
    assert!(
        apart <= 6,
        "{apart} of 18 objects rolled away from their piles"
    );
}

/// Loads `text` as a scene file and returns the field its error names.
fn error_field(text: &str, base: &Path) -> String {
    match Scene::from_json(text, base, "test.json") {
        Err(SimError::Scene { field, .. }) => field,
        other => panic!("expected a scene error, got {other:?}"),
    }
}

#[test]
fn malformed_files_name_the_field() {
    let scene = generate(&GenerateConfig::new(5, 3)).unwrap();
    let good = scene.to_json();
    let base = Path::new(".");
    Scene::from_json(&good, base, "test.json").unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        serde_json::to_string(&w).unwrap()
    };
    // Missing field.
    let text = edit(&|w| {
        w["objects"][1].as_object_mut().unwrap().remove("pose");
    });
    assert_eq!(error_field(&text, base), "objects[1]");
    // Non-unit quaternion.
    let text =
        edit(&|w| w["objects"][2]["pose"]["quaternion"] = serde_json::json!([0.0, 0.0, 0.0, 2.0]));
    assert_eq!(error_field(&text, base), "objects[2].pose.quaternion");
    // Unknown mesh path.
    let text = edit(&|w| {
        w["objects"][0]["mesh"] = serde_json::json!({"obj": {"path": "nope.obj", "scale": 1.0}})
    });
    assert_eq!(error_field(&text, base), "objects[0].mesh.obj.path");
    // NaN is not JSON: the parser stops at the field.
    let text = good.replacen("\"position\": [", "\"position\": [NaN, ", 1);
    assert!(error_field(&text, base).starts_with("objects[0].pose.position"));
    // An object below the table.
    let text = edit(&|w| w["objects"][1]["pose"]["position"][2] = serde_json::json!(-0.2));
    assert_eq!(error_field(&text, base), "objects[1].pose.position");
    // A wrong type and an unknown field.
    let text = edit(&|w| w["table"]["top_height"] = serde_json::json!("high"));
    assert_eq!(error_field(&text, base), "table.top_height");
    let text = edit(&|w| w["objects"][0]["colour"] = serde_json::json!("red"));
    assert!(error_field(&text, base).starts_with("objects[0]"));
    v["version"] = serde_json::json!(7);
    assert_eq!(
        error_field(&serde_json::to_string(&v).unwrap(), base),
        "version"
    );
    // Not a file at all.
    assert!(matches!(
        Scene::load(Path::new("/nonexistent/scene.json")),
        Err(SimError::Io { .. })
    ));
}

#[test]
fn a_scene_moved_onto_another_table_keeps_its_layout_or_says_what_falls_off() {
    let scene = generate(&GenerateConfig::new(7, 4)).unwrap();
    let table = sim::scene::Table {
        center: [0.5, 0.12],
        size: [0.5, 0.7],
        top_height: 0.05,
    };
    let moved = scene.placed_on(&table).unwrap();
    assert_eq!(moved.table, table);
    for i in 0..scene.objects.len() {
        let (a, b) = (
            scene.object_centre(i).unwrap(),
            moved.object_centre(i).unwrap(),
        );
        assert!(
            ((b - a) - nalgebra::Vector3::new(-0.05, 0.12, 0.05)).norm() < 1e-9,
            "{i}"
        );
    }
    let tiny = sim::scene::Table {
        size: [0.06, 0.06],
        ..table
    };
    match scene.placed_on(&tiny) {
        Err(SimError::Scene { field, reason, .. }) => {
            assert!(field.starts_with("objects["), "{field}");
            assert!(reason.contains("off the table"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}
