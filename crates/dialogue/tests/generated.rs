//! Checks the generated corpus itself (issue 30, 5(i)): its size, determinism, ids, classes,
//! scenes and JSON form. It does not score the reader: the scoring runner includes the same
//! module (`mod gen;`) and applies its own thresholds.

use crate::gen;

use std::collections::BTreeMap;
use std::sync::OnceLock;

use coplan_core::Scene;
use gen::{AnswerCase, CaseFile, InstructionCase, DEFAULT_SEED};

/// The corpus for the default seed, generated once for all the tests of this binary.
fn corpus() -> &'static (Vec<gen::SceneFile>, Vec<InstructionCase>, Vec<AnswerCase>) {
    static C: OnceLock<(Vec<gen::SceneFile>, Vec<InstructionCase>, Vec<AnswerCase>)> =
        OnceLock::new();
    C.get_or_init(|| {
        let (s, i) = gen::instruction_cases(DEFAULT_SEED);
        (s, i, gen::answer_cases(DEFAULT_SEED).1)
    })
}

/// Writes the corpus as JSON where a runner (or a person) can read it: `$COPLAN_GEN_DUMP`, or
/// `target/generated-corpus` in the workspace. Always runs, so the dumped files are never stale.
#[test]
fn dump_the_corpus() {
    let dir = std::env::var_os("COPLAN_GEN_DUMP").map_or_else(
        || {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../target/generated-corpus")
        },
        std::path::PathBuf::from,
    );
    gen::dump(&dir, DEFAULT_SEED).expect("dump the corpus");
    let text = std::fs::read_to_string(dir.join("instructions.json")).expect("dumped");
    let back: CaseFile<InstructionCase> = serde_json::from_str(&text).expect("parses");
    assert_eq!(back.cases, corpus().1);
    let text = std::fs::read_to_string(dir.join("answers.json")).expect("dumped");
    let back: CaseFile<AnswerCase> = serde_json::from_str(&text).expect("parses");
    assert_eq!(back.cases, corpus().2);
    for s in &corpus().0 {
        let text = std::fs::read_to_string(dir.join("scenes").join(format!("{}.json", s.name)))
            .expect("scene dumped");
        assert_eq!(Scene::from_json(&text).expect("valid"), s.scene);
    }
}

#[test]
fn enough_cases_over_enough_scenes() {
    let (scenes, inst, ans) = corpus();
    assert!(scenes.len() >= 4, "{} scenes", scenes.len());
    assert!(inst.len() >= 2000, "{} instructions", inst.len());
    assert!(ans.len() >= 1000, "{} answers", ans.len());
    for s in scenes {
        assert!(
            inst.iter().any(|c| c.scene == s.name),
            "no instruction on {}",
            s.name
        );
        assert!(
            ans.iter().any(|c| c.scene() == s.name),
            "no answer on {}",
            s.name
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_corpus_and_another_seed_another() {
    let (s, i, a) = corpus();
    let again = gen::instruction_cases(DEFAULT_SEED);
    assert_eq!(&again.0, s);
    assert_eq!(&again.1, i);
    assert_eq!(&gen::answer_cases(DEFAULT_SEED).1, a);
    assert_ne!(gen::scenes(DEFAULT_SEED + 1), *s);
}

#[test]
fn every_kind_of_language_has_at_least_fifty_cases() {
    let mut n: BTreeMap<String, usize> = BTreeMap::new();
    for c in &corpus().1 {
        *n.entry(format!("instruction {}", c.class)).or_default() += 1;
    }
    for c in &corpus().2 {
        *n.entry(format!("answer {}", c.class())).or_default() += 1;
    }
    for (class, _) in gen::instructions::QUOTA {
        let k = n.get(&format!("instruction {class}")).copied().unwrap_or(0);
        assert!(k >= 50, "instruction class {class}: {k} cases");
    }
    for (class, _) in gen::answers::QUOTA {
        let k = n.get(&format!("answer {class}")).copied().unwrap_or(0);
        assert!(k >= 50, "answer class {class}: {k} cases");
    }
}

#[test]
fn every_scene_is_valid_and_round_trips() {
    for s in &corpus().0 {
        let back = Scene::from_json(&s.json()).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        assert_eq!(back, s.scene, "{}", s.name);
        for id in s.truth.keys() {
            assert!(s.scene.object(id).is_ok(), "{}: truth names {id}", s.name);
        }
        let people = s
            .scene
            .objects
            .iter()
            .filter(|o| gen::instructions::is_person(&o.label))
            .count();
        assert!(people >= 2, "{}: {people} people", s.name);
        assert!(s
            .scene
            .objects
            .iter()
            .any(|o| o.passable > 0.0 && o.passable < 1.0));
    }
}

#[test]
fn every_id_named_exists_in_its_scene() {
    let (scenes, inst, ans) = corpus();
    let has = |scene: &str, id: &str| {
        gen::scene_by_name(scenes, scene)
            .unwrap_or_else(|| panic!("no scene {scene}"))
            .scene
            .object(id)
            .is_ok()
    };
    for c in inst {
        for t in c.targets.iter().flatten().chain(&c.one_of) {
            assert!(
                t == "*" || has(&c.scene, t),
                "{}: {t} in {:?}",
                c.scene,
                c.instruction
            );
        }
    }
    for c in ans {
        let ids: Vec<&String> = match c {
            AnswerCase::Passability { objects, .. } => objects.iter().collect(),
            AnswerCase::Choice {
                candidates, expect, ..
            } => {
                let mut v: Vec<&String> = candidates.iter().collect();
                if expect != "ask_again" && expect != "none" {
                    assert!(candidates.contains(expect), "{c:?}");
                    v.push(expect);
                }
                v
            }
        };
        for id in ids {
            assert!(
                has(c.scene(), id),
                "{}: {id} in {:?}",
                c.scene(),
                c.answer()
            );
        }
    }
}

#[test]
fn cases_are_consistent_with_the_schema() {
    for c in &corpus().1 {
        let what = format!("{c:?}");
        if c.refuse {
            assert!(
                c.targets.is_none() && c.steps.is_none() && !c.certain && !c.ask,
                "{what}"
            );
            continue;
        }
        let targets = c.targets.as_ref().expect("targets");
        let steps = c.steps.as_ref().expect("steps");
        let navigates = steps.split(' ').filter(|s| *s == "navigate").count();
        assert_eq!(navigates, targets.len(), "{what}");
        assert_eq!(c.ask, targets.iter().any(|t| t == "*"), "{what}");
        assert_eq!(c.ask, c.one_of.len() >= 2, "{what}");
        assert!(!(c.ask && c.certain), "{what}");
        assert!(!(c.spoken && c.certain), "{what}");
        if c.class == "typo" {
            assert!(!c.certain, "{what}");
        }
        for w in targets.windows(2) {
            assert_ne!(w[0], w[1], "{what}");
        }
    }
    for c in &corpus().2 {
        if let AnswerCase::Passability {
            objects,
            expect,
            spoken,
            ..
        } = &c
        {
            assert_eq!(objects.len(), expect.len(), "{c:?}");
            if *spoken {
                assert!(!expect.contains(&gen::Expect::Passable), "{c:?}");
            }
        }
    }
}

#[test]
fn the_json_form_round_trips() {
    let inst = &corpus().1;
    let text = serde_json::to_string(inst).expect("serialises");
    let back: Vec<InstructionCase> = serde_json::from_str(&text).expect("parses");
    assert_eq!(&back, inst);
    let ans = &corpus().2;
    let text = serde_json::to_string(ans).expect("serialises");
    let back: Vec<AnswerCase> = serde_json::from_str(&text).expect("parses");
    assert_eq!(&back, ans);
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let first = &v[0];
    assert!(first["kind"] == "passability" || first["kind"] == "choice");
}
