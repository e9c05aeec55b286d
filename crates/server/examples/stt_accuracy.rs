//! Word accuracy of the offline recogniser on espeak-ng speech, per voice and speaking rate, with
//! the per-question grammar against the scene-wide word loop: `cargo run --release -p
//! coplan-server --example stt_accuracy` (needs espeak-ng, sox and PocketSphinx; prints the
//! markdown table of docs/api.md).
//!
//! The answers are the ones the default scene's questions take: which box has the medicine (the
//! three boxes offered), and whether the robot may fly through the net. Word accuracy is
//! 1 − (word edit distance ÷ words said), summed over the answers of a cell.
#![allow(missing_docs)]

use coplan_core::lexicon::expected_answer;
use coplan_server::speech::{question_grammar, Stt};

fn edit_distance(a: &[String], b: &[String]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, x) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, y) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(x != y))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

fn speak(text: &str, voice: &str, rate: u32, dir: &std::path::Path) -> Vec<u8> {
    let raw = dir.join("raw.wav");
    let st = std::process::Command::new("espeak-ng")
        .args(["-v", voice, "-s", &rate.to_string(), "-w"])
        .arg(&raw)
        .arg(text)
        .status()
        .expect("espeak-ng runs");
    assert!(st.success(), "espeak-ng failed");
    std::fs::read(&raw).expect("the recording")
}

fn main() {
    let scene = coplan_server::default_scene();
    let vocabulary = coplan_core::lexicon::recogniser_vocabulary(&scene);
    let stt = Stt::PocketSphinx { vocabulary };
    let rt = tokio::runtime::Runtime::new().expect("runtime");
    let boxes = ["blue-box", "black-box", "yellow-box"];
    let target = question_grammar(&expected_answer(&scene, &boxes), false)
        .expect("a grammar (is PocketSphinx's dictionary installed?)");
    let net = question_grammar(&expected_answer(&scene, &["net"]), true).expect("a grammar");
    let answers: &[(&str, &str)] = &[
        ("the black one", &target),
        ("the blue box", &target),
        ("the yellow one", &target),
        ("the second one", &target),
        ("i don't know", &target),
        ("no", &net),
        ("yes", &net),
        ("no avoid the net", &net),
        ("yes you can fly through the net", &net),
    ];
    let dir = std::env::temp_dir().join(format!("coplan-stt-accuracy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    println!("| voice | words/min | question grammar | scene word loop |");
    println!("| --- | --- | --- | --- |");
    let mut totals = [0usize; 3];
    for voice in ["en-us", "en-gb"] {
        for rate in [130, 175, 220] {
            let (mut said, mut err_q, mut err_s) = (0usize, 0usize, 0usize);
            for (text, grammar) in answers {
                let wav = speak(text, voice, rate, &dir);
                let truth = coplan_core::lexicon::words(text);
                let (q, _) = rt
                    .block_on(stt.transcribe_for(&wav, Some(grammar), ()))
                    .expect("decodes");
                let (s, _) = rt
                    .block_on(stt.transcribe_for(&wav, None, ()))
                    .expect("decodes");
                said += truth.len();
                err_q += edit_distance(&truth, &coplan_core::lexicon::words(&q));
                err_s += edit_distance(&truth, &coplan_core::lexicon::words(&s));
                if std::env::var("VERBOSE").is_ok() {
                    eprintln!("{voice} {rate} {text:?}: question {q:?}, scene {s:?}");
                }
            }
            totals[0] += said;
            totals[1] += err_q;
            totals[2] += err_s;
            let acc = |e: usize| 100.0 * (1.0 - e as f64 / said as f64);
            println!(
                "| {voice} | {rate} | {:.0} % | {:.0} % |",
                acc(err_q),
                acc(err_s)
            );
        }
    }
    let acc = |e: usize| 100.0 * (1.0 - e as f64 / totals[0] as f64);
    println!(
        "| all | | **{:.0} %** | **{:.0} %** |",
        acc(totals[1]),
        acc(totals[2])
    );
    let _ = std::fs::remove_dir_all(&dir);
}
