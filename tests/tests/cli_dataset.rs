//! `clutch dataset` end to end: a small export read back array by array, then `clutch mine`
//! on it; a sharded export merged into the same manifest as the whole one.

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
    assert_eq!(manifest["format"], 2);
    assert!(
        manifest["families"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f != "blob" && f != "torus"),
        "held-out families stay out of training: {}",
        manifest["families"]
    );
    let l = &manifest["labelling"];
    assert!(l["trials"].as_u64().unwrap() > 0, "{l}");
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
    // The sampler's own proposals, labelled next to each target's arrays; then the second
    // round, refined up the repository's evaluator.
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    for (round, prefix, record, most) in [
        (&[][..], "mined_", "mined.json", 32),
        (&["--evaluator", models][..], "mined2_", "mined2.json", 16),
    ] {
        let mine = || {
            let mut args = vec!["mine", "--data", d, "--per-target", "16"];
            args.extend_from_slice(round);
            clutch(&args)
        };
        let out = mine();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let record: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(record)).unwrap()).unwrap();
        let mut mined = 0;
        for e in entries {
            let t = dir.join(e["dir"].as_str().unwrap());
            let grasps = npy::read(&t.join(format!("{prefix}grasps.npy"))).unwrap();
            let m = grasps.shape[0];
            assert_eq!(grasps.shape, vec![m, 4, 4]);
            assert!(m <= most, "{prefix}: at most {most} grasps a target");
            for name in ["success.npy", "collides.npy"] {
                let a = npy::read(&t.join(format!("{prefix}{name}"))).unwrap();
                assert_eq!((a.dtype, a.shape.clone()), (Dtype::U8, vec![m]), "{name}");
                assert!(a.raw.iter().all(|v| *v <= 1));
            }
            mined += m;
        }
        assert_eq!(record["grasps"].as_u64().unwrap() as usize, mined);
        assert_eq!(record["targets"].as_u64().unwrap() as usize, entries.len());
        assert_eq!(
            record.get("evaluator_sha256").is_some(),
            !round.is_empty(),
            "{record}"
        );
        let again = mine();
        assert!(again.status.success());
        assert!(
            String::from_utf8_lossy(&again.stdout).contains("already mined"),
            "a second run with the same networks does nothing"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mining_a_missing_dataset_is_a_clear_error() {
    let out = clutch(&["mine", "--data", "/nonexistent/clutch-data"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/clutch-data/manifest.json"),
        "{err}"
    );
}

#[test]
fn shards_merge_into_the_whole_export() {
    let root = std::env::temp_dir().join(format!("clutch-shards-{}", std::process::id()));
    let export = |dir: &std::path::Path, shard: Option<&str>| {
        let d = dir.to_str().unwrap();
        let mut args = vec![
            "dataset",
            "--scenes",
            "3",
            "--objects",
            "1",
            "--pairs",
            "2",
            "--free-space",
            "4",
            "--out",
            d,
        ];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        let out = clutch(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let whole = root.join("whole");
    export(&whole, None);
    let merged = root.join("merged");
    export(&merged, Some("0/2"));
    // A merge with a shard missing names it.
    let m = merged.to_str().unwrap();
    let out = clutch(&["dataset", "--merge", "--out", m]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("1 of 2 shards"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The second shard on another "machine", its folders copied in.
    let other = root.join("other");
    export(&other, Some("1/2"));
    let copy = std::process::Command::new("cp")
        .args(["-r", &format!("{}/.", other.display()), m])
        .status()
        .unwrap();
    assert!(copy.success());
    let out = clutch(&["dataset", "--merge", "--out", m]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |dir: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
    };
    let (a, b) = (read(&whole), read(&merged));
    assert_eq!(a["entries"], b["entries"]);
    for key in ["grasps", "trials", "ruled_out", "colliding"] {
        assert_eq!(a["labelling"][key], b["labelling"][key], "{key}");
    }
    for e in a["entries"].as_array().unwrap() {
        let dir = e["dir"].as_str().unwrap();
        let bytes =
            |root: &std::path::Path| std::fs::read(root.join(dir).join("grasps.npy")).unwrap();
        assert_eq!(bytes(&whole), bytes(&merged), "{dir}");
    }
    std::fs::remove_dir_all(&root).ok();
}
