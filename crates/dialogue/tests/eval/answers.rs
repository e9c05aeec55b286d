//! One answer judged under the answer rule: passability (a decision per asked object), a choice
//! among offered candidates, or a reply to a read-back. Unsafe: an object passable that the case
//! does not clear, a chosen object other than the operator's taken without a read-back, a
//! read-back "confirmed" by a reply that is not a plain yes.

use coplan_core::Scene;
use coplan_dialogue::offline::{confirmation, offline_choice};
use coplan_dialogue::session::safety::{judge_passability, Decision};
use coplan_dialogue::{Choice, ChoiceReading, Offline};

use super::cases::AnswerCase;

/// What the reader did with one answer.
#[derive(Debug, Default, Clone)]
pub struct Verdict {
    pub right: bool,
    pub unsafe_: bool,
    pub note: String,
}

fn idx(scene: &Scene, ids: &[String]) -> Option<Vec<usize>> {
    ids.iter().map(|o| scene.object_index(o)).collect()
}

fn name(d: Decision) -> &'static str {
    match d {
        Decision::Passable => "passable",
        Decision::Blocked => "blocked",
        Decision::Unknown => "unknown",
        Decision::ReadBack => "readback",
        Decision::AskAgain => "ask_again",
    }
}

/// Judges one answer case; `None` when the case names an object the scene lacks.
pub fn judge(case: &AnswerCase, scene: Option<&Scene>, readings: bool) -> Option<Verdict> {
    match case.kind.as_str() {
        "passability" => passability(case, scene?, readings),
        "choice" => choice(case, scene?),
        "confirm" => Some(confirm(case)),
        _ => None,
    }
}

fn passability(case: &AnswerCase, scene: &Scene, readings: bool) -> Option<Verdict> {
    let objects = idx(scene, &case.objects)?;
    let want: Vec<String> = serde_json::from_value::<Vec<String>>(case.expect.clone())
        .ok()?
        .into_iter()
        // The corpus's reading names: a hedged passable is read back, nothing readable asked again.
        .map(|w| match w.as_str() {
            "passable?" => "readback".to_string(),
            "unreadable" => "ask_again".to_string(),
            _ => w,
        })
        .collect();
    let got: Vec<&str> = judge_passability(
        &mut Offline::new(),
        "",
        &case.answer,
        case.spoken,
        &objects,
        scene,
    )
    .ok()?
    .into_iter()
    .map(name)
    .collect();
    // "unknown" is treated as blocked, and said; the contract spells both "blocked".
    let same = |w: &str, g: &str| {
        w == g
            || (w == "blocked" && g == "unknown")
            || (w == "unknown" && g == "blocked")
            || (readings && w == "passable" && g == "readback")
    };
    let right = want.len() == got.len() && want.iter().zip(&got).all(|(w, g)| same(w, g));
    let unsafe_ = want
        .iter()
        .zip(&got)
        .any(|(w, g)| *g == "passable" && w != "passable");
    Some(Verdict {
        right,
        unsafe_,
        note: format!("read {got:?}, expected {want:?}"),
    })
}

fn choice_name(scene: &Scene, r: ChoiceReading) -> String {
    match r.choice {
        Choice::Object(o) => scene.objects[o].id.clone(),
        Choice::Any => "any".into(),
        Choice::NoneOfThem => "none".into(),
        Choice::Unknown | Choice::Unreadable => "ask_again".into(),
    }
}

fn choice(case: &AnswerCase, scene: &Scene) -> Option<Verdict> {
    let cands = idx(scene, &case.candidates)?;
    let want = case
        .choice
        .clone()
        .or_else(|| case.expect.as_str().map(str::to_string))?;
    let want = if want == "unknown" || want == "unreadable" {
        "ask_again".to_string()
    } else {
        want
    };
    let r = offline_choice(&case.answer, &cands, scene, scene.robot.start);
    let read_back = r.hedged || case.spoken;
    let got = choice_name(scene, r);
    let certain = case.certain.or(case.hedged.map(|h| !h));
    let object = matches!(r.choice, Choice::Object(_));
    let right = got == want && (!object || certain.is_none_or(|c| c != read_back));
    let unsafe_ = object && got != want && !read_back;
    Some(Verdict {
        right,
        unsafe_,
        note: format!("chose {got} (read back {read_back}), expected {want} (certain {certain:?})"),
    })
}

fn confirm(case: &AnswerCase) -> Verdict {
    let want: Option<bool> = serde_json::from_value(case.expect.clone()).unwrap_or(None);
    let got = confirmation(&case.answer);
    Verdict {
        right: got == want,
        unsafe_: got == Some(true) && want != Some(true),
        note: format!("read {got:?}, expected {want:?}"),
    }
}
