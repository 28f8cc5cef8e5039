use super::*;
use rand::SeedableRng;

#[test]
fn a_shape_kind_is_the_tag_scene_files_give_it() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut specs: Vec<MeshSpec> = Family::ALL.iter().map(|c| c.sample(&mut rng)).collect();
    specs.push(MeshSpec::Obj {
        path: "cup.obj".into(),
        scale: 1.0,
    });
    for spec in specs {
        let value = serde_json::to_value(&spec).unwrap();
        let tags: Vec<&String> = value.as_object().unwrap().keys().collect();
        assert_eq!(tags, vec![spec.kind()], "{spec:?}");
        assert_eq!(
            spec.family().and_then(|f| Family::from_name(f.name())),
            spec.family()
        );
    }
}
