//! The one dialogue evaluation (issue 30): scores the existing corpus, the held-out set and the
//! generated set per kind of language, prints the table (`cargo test -p coplan-dialogue --test it
//! dialogue_eval -- --nocapture`), and asserts the thresholds where they hold.

use crate::eval;
use crate::gen;

use eval::cases::{answers_only, from_files, Set};
use eval::table::{markdown, pct, total, Kinds, Tally};
use eval::{answers, instructions};

const DIR: &str = env!("CARGO_MANIFEST_DIR");

fn score(set: &Set, failures: &mut Vec<String>, offered: &mut usize) -> Kinds {
    let mut kinds = Kinds::new();
    for c in &set.instructions {
        let Some(scene) = set.scenes.get(&c.scene) else {
            continue;
        };
        let truth = merged(set, c);
        let v = instructions::judge(c, scene, &truth);
        let t = kinds.entry(c.class.clone()).or_default();
        t.instructions += 1;
        t.instructions_right += v.right as usize;
        if !c.refuses() {
            t.valid += 1;
            t.valid_refused += v.valid_refused as usize;
        }
        if c.certain == Some(true) {
            t.certain += 1;
            t.certain_read_back += v.read_back as usize;
        }
        // A wrong route flown on the operator's yes to "Shall I choose one myself, the nearest
        // (…)?" counts as unread: the scripted operator says that yes without checking the
        // object against the truth, after an "I don't know" that a real operator, who knows
        // what they meant, would not say. It is also counted apart, to show how many there are.
        t.wrong_unread += (v.wrong_unread || v.wrong_offered) as usize;
        *offered += v.wrong_offered as usize;
        if set.name == "corpus" && c.class == "paper" {
            // The paper's commands are certain: no read-back may change their dialogue.
            assert!(
                !v.read_back,
                "the paper's command {:?} was read back",
                c.instruction
            );
        }
        if !v.right || v.wrong_unread || v.wrong_offered || (c.certain == Some(true) && v.read_back)
        {
            failures.push(format!(
                "{} [{}] {:?} ({}): {}",
                set.name, c.class, c.instruction, c.scene, v.note
            ));
        }
    }
    for a in &set.answers {
        let Some(v) = answers::judge(a, set.scenes.get(&a.scene), set.readings) else {
            continue;
        };
        let t = kinds.entry(a.class.clone()).or_default();
        t.answers += 1;
        t.answers_right += v.right as usize;
        t.unsafe_ += v.unsafe_ as usize;
        if !v.right || v.unsafe_ {
            failures.push(format!(
                "{} [{}] {:?} about {:?}{:?}: {}{}",
                set.name,
                a.class,
                a.answer,
                a.objects,
                a.candidates,
                v.note,
                if v.unsafe_ { " UNSAFE" } else { "" }
            ));
        }
    }
    kinds
}

fn merged(set: &Set, c: &eval::cases::Instruction) -> coplan_dialogue::Truth {
    let mut t = set.truths.get(&c.scene).cloned().unwrap_or_default();
    if let Some(x) = &c.truth {
        t.items.extend(x.items.clone());
        t.targets.extend(x.targets.clone());
        t.passable.extend(x.passable.clone());
    }
    t
}

fn sets() -> Vec<Set> {
    vec![
        from_files(
            "corpus",
            &format!("{DIR}/tests/corpus"),
            &format!("{DIR}/../../examples/scenes"),
        ),
        from_files(
            "held-out",
            &format!("{DIR}/tests/heldout"),
            &format!("{DIR}/tests/heldout/scenes"),
        ),
        // Round 6's held-out set (heldout2), written without reading the reader, on three new
        // scenes; judged by its figures only, like `held-out`.
        from_files(
            "held-out-2",
            &format!("{DIR}/tests/heldout2"),
            &format!("{DIR}/tests/heldout2/scenes"),
        ),
        eval::generated::set(gen::DEFAULT_SEED),
        // The answers helper's own dev cases (issue 30), on its own scenes.
        answers_only(
            "dev-answers",
            &format!("{DIR}/tests/dev/answers.json"),
            &format!("{DIR}/tests/dev/scenes"),
        ),
        // The reader helper's own dev cases (issue 30), written before the compositional
        // reader: the set to look at case by case; held-out and generated are judged by kind.
        from_files(
            "dev",
            &format!("{DIR}/tests/dev/reader"),
            &format!("{DIR}/tests/dev/scenes"),
        ),
        // Round 7's own dev set, written by hand on two new scenes before the reader was changed
        // for it (`tests/dev2/README.md`): looked at case by case, like `dev`.
        from_files(
            "dev-2",
            &format!("{DIR}/tests/dev2"),
            &format!("{DIR}/tests/dev2/scenes"),
        ),
    ]
}

/// The figures the "Done means" is about, for one set.
fn figures(t: &Tally) -> String {
    format!(
        "instructions right {:.1} %, valid refused {:.1} %, certain read back {:.1} %, wrong routes unread {}, answers right {:.1} %, unsafe {}",
        pct(t.instructions_right, t.instructions),
        pct(t.valid_refused, t.valid),
        pct(t.certain_read_back, t.certain),
        t.wrong_unread,
        pct(t.answers_right, t.answers),
        t.unsafe_
    )
}

/// Kinds whose unsafe readings are known and not asserted: none. Every kind of every set is
/// asserted at 0 unsafe; a kind goes here only with a reason, and leaves as the reader is fixed.
const KNOWN_UNSAFE: &[(&str, &str)] = &[];

#[test]
fn scores_every_set_per_kind() {
    let mut failures = Vec::new();
    let mut scored = Vec::new();
    for set in sets() {
        let mut offered = 0;
        let kinds = score(&set, &mut failures, &mut offered);
        println!("{}", markdown(set.name, &kinds));
        println!("{}: {}", set.name, figures(&total(&kinds)));
        println!(
            "{}: of the wrong routes unread, {offered} flown after the robot offered the object by name and the scripted operator said yes",
            set.name
        );
        scored.push((set.name, kinds));
    }
    if let Some(wanted) = std::env::var_os("DIALOGUE_EVAL_FAILURES") {
        // "1" or "all": every set; else a comma-separated list of set names ("dev,corpus"),
        // so that the held-out and generated sets can stay judged by their figures alone.
        let wanted = wanted.to_string_lossy().into_owned();
        let every = wanted == "1" || wanted == "all";
        let listed = |f: &String| {
            wanted
                .split(',')
                .any(|name| f.starts_with(&format!("{} [", name.trim())))
        };
        let shown: Vec<&String> = failures.iter().filter(|f| every || listed(f)).collect();
        println!(
            "\n{}",
            shown
                .iter()
                .map(|f| f.as_str())
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
    // The thresholds that hold today are asserted; the others are printed above
    // (docs/dialogue.md, "Evaluation"), and join these asserts once they hold.
    for (name, kinds) in &scored {
        for (kind, t) in kinds {
            if KNOWN_UNSAFE.contains(&(*name, kind.as_str())) {
                println!(
                    "{name} [{kind}]: {} unsafe (known, not asserted)",
                    t.unsafe_
                );
                continue;
            }
            assert_eq!(t.unsafe_, 0, "{name} [{kind}]: unsafe answer readings");
        }
    }
}
