//! `clutch dataset` end to end: a small export read back array by array.

use clutch_tests::clutch;
use sim::npy::{self, Dtype};

#[test]
fn a_small_export_reads_back() {
    let dir = std::env::temp_dir().join(format!("clutch-dataset-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let out = clutch(&[
        "dataset",
        "--scenes",
        "2",
        "--objects",
        "2",
        "--pairs",
        "4",
        "--free-space",
        "30",
        "--out",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["format"], 1);
    let entries = manifest["entries"].as_array().unwrap();
    assert!(!entries.is_empty());
    for e in entries {
        let t = dir.join(e["dir"].as_str().unwrap());
        let read = |name: &str| npy::read(&t.join(name)).unwrap();
        let object = read("object_points.npy");
        assert_eq!(
            (object.dtype, object.shape.clone()),
            (Dtype::F32, vec![1024, 3])
        );
        let scene = read("scene_points.npy");
        assert_eq!(scene.shape, vec![4096, 3]);
        let labels = read("scene_labels.npy").as_i32().unwrap();
        assert_eq!(labels.len(), 4096);
        let target = e["target_label"].as_i64().unwrap() as i32;
        assert!(labels.contains(&target));
        let grasps = read("grasps.npy");
        let m = e["grasps"].as_u64().unwrap() as usize;
        assert_eq!(grasps.shape, vec![m, 4, 4]);
        let g = grasps.as_f32().unwrap();
        for k in 0..m {
            let row = &g[k * 16 + 12..k * 16 + 16];
            assert_eq!(row, &[0.0, 0.0, 0.0, 1.0]);
        }
        for name in ["success.npy", "collides.npy", "category.npy"] {
            let a = read(name);
            assert_eq!((a.dtype, a.shape.clone()), (Dtype::U8, vec![m]), "{name}");
        }
        let success = read("success.npy").raw;
        assert_eq!(
            success.iter().filter(|s| **s == 1).count(),
            e["positives"].as_u64().unwrap() as usize
        );
        let collides = read("collides.npy").raw;
        let category = read("category.npy").raw;
        assert_eq!(
            category.iter().filter(|c| **c == 3).count(),
            30,
            "free-space grasps"
        );
        // The balanced subset has as many colliding as free grasps in every category.
        let balanced = read("balanced_collision.npy").as_i32().unwrap();
        for c in 0..4u8 {
            let picked: Vec<usize> = balanced
                .iter()
                .map(|&i| i as usize)
                .filter(|&i| category[i] == c)
                .collect();
            let hits = picked.iter().filter(|&&i| collides[i] == 1).count();
            assert_eq!(hits * 2, picked.len(), "category {c}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
