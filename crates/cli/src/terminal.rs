//! The terminal answer source: questions on standard error, answers from standard input.

use std::io::{BufRead, Write};

use coplan_core::{Answer, AnswerSource, Scene};

/// Asks on the terminal. Each object of a batch gets one prompt; `y`/`yes`, `n`/`no` and
/// `?`/`unknown` are understood, anything else is asked again (twice at most, then unknown).
pub struct TerminalSource<'s> {
    scene: &'s Scene,
    question: usize,
}

impl<'s> TerminalSource<'s> {
    /// A source describing objects from `scene`.
    pub fn new(scene: &'s Scene) -> Self {
        TerminalSource { scene, question: 0 }
    }

    fn describe(&self, id: &str) -> String {
        match self.scene.object(id) {
            Ok(o) => format!("{} `{}` (prior {:.2})", o.describe(), id, o.passable),
            Err(_) => format!("`{id}`"),
        }
    }
}

/// "a", "a and b", "a, b and c".
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// Reads one answer word (the lexicon's strict reading); `None` when it is not understood.
pub fn parse_answer(line: &str) -> Option<Answer> {
    coplan_core::lexicon::strict_answer(line).map(|a| match a {
        Some(true) => Answer::Passable,
        Some(false) => Answer::Blocked,
        None => Answer::Unknown,
    })
}

impl AnswerSource for TerminalSource<'_> {
    type Error = std::io::Error;

    fn ask(&mut self, objects: &[&str]) -> Result<Vec<Answer>, Self::Error> {
        self.question += 1;
        let stdin = std::io::stdin();
        let mut err = std::io::stderr();
        let names: Vec<String> = objects.iter().map(|o| self.describe(o)).collect();
        let _ = writeln!(
            err,
            "Question {}: can I pass through {}?",
            self.question,
            join_and(&names)
        );
        let mut answers = Vec::with_capacity(objects.len());
        for (id, name) in objects.iter().zip(&names) {
            let mut answer = None;
            for attempt in 0..3 {
                let _ = write!(err, "  {name}: passable? [y/n/?] ");
                let _ = err.flush();
                let mut line = String::new();
                let n = stdin.lock().read_line(&mut line)?;
                if n == 0 {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::UnexpectedEof,
                        format!("standard input closed before an answer about `{id}`"),
                    ));
                }
                answer = parse_answer(&line);
                if answer.is_some() {
                    break;
                }
                if attempt < 2 {
                    let _ = writeln!(
                        err,
                        "  Please answer y (yes, passable), n (no) or ? (don't know)."
                    );
                }
            }
            answers.push(answer.unwrap_or(Answer::Unknown));
        }
        Ok(answers)
    }
}
