//! Round trips of the scene file: what `Scene::to_json` writes, `Scene::from_json` reads back
//! unchanged, for generated scenes with every optional field present or absent.

use coplan_core::random::{random_scene, SplitMix64};
use coplan_core::Scene;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn scene_json_round_trips(seed in 0u64..10_000, n in 0usize..8, optional in 0u64..u64::MAX) {
        let (mut scene, _) = random_scene(seed, n, 0.1);
        let mut rng = SplitMix64::new(optional);
        for o in scene.objects.iter_mut() {
            if rng.unit() < 0.5 {
                o.color = Some(["black", "grey", "blue"][rng.below(3)].to_string());
            }
            if rng.unit() < 0.5 {
                o.height = Some(rng.range(0.1, 2.0));
            }
            if rng.unit() < 0.5 {
                o.confidence = Some(rng.unit());
            }
            if rng.unit() < 0.3 {
                o.embedding = Some((0..4).map(|_| rng.range(-1.0, 1.0) as f32).collect());
            }
        }
        let text = scene.to_json();
        let back = Scene::from_json(&text).expect("a written scene reads back");
        prop_assert_eq!(&back, &scene);
        prop_assert_eq!(back.to_json(), text);
    }
}
