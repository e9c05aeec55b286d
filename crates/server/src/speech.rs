//! Voice backends: text to speech and speech to text, offline (espeak-ng, PocketSphinx), an
//! OpenAI-compatible service, or the browser's own (then the server does nothing), chosen by
//! flags or environment. A recording is checked and converted in the process ([`crate::wav`])
//! before any program sees it; every program runs as a future that its request owns
//! ([`crate::child`]); the routes bound how many run at once.

use std::ffi::OsStr;
use std::io::Write;
use std::time::Duration;

use crate::child::{self, Limits};
use crate::wav::{Recording, WavError};

/// Limits on espeak-ng: 2000 characters of text speak for about two minutes (~3 MB of WAV).
const TTS_LIMITS: Limits = Limits {
    time: Duration::from_secs(20),
    output: 16 << 20,
};
/// Limits on PocketSphinx for one recording.
const STT_LIMITS: Limits = Limits {
    time: Duration::from_secs(30),
    output: 64 << 10,
};

/// Text to speech.
#[derive(Debug, Clone, PartialEq)]
pub enum Tts {
    /// The page speaks with the browser's speech synthesis.
    Browser,
    /// The server runs `espeak-ng --stdout`.
    EspeakNg,
    /// An OpenAI-compatible `/v1/audio/speech` endpoint.
    OpenAi(AudioApi),
}

/// An OpenAI-compatible audio endpoint: base URL up to `/v1`, model, key, and (for speech) the
/// voice.
#[derive(Debug, Clone, PartialEq)]
pub struct AudioApi {
    /// Base URL, e.g. `https://api.openai.com/v1`.
    pub base_url: String,
    /// Model, e.g. `tts-1` or `whisper-1`.
    pub model: String,
    /// API key (bearer), if any.
    pub api_key: Option<String>,
    /// Voice for speech synthesis.
    pub voice: String,
}

impl AudioApi {
    fn post(&self, path: &str) -> ureq::Request {
        let url = format!("{}/{path}", self.base_url.trim_end_matches('/'));
        let req = ureq::AgentBuilder::new()
            .timeout(std::time::Duration::from_secs(60))
            .build()
            .post(&url);
        match &self.api_key {
            Some(k) => req.set("Authorization", &format!("Bearer {k}")),
            None => req,
        }
    }

    fn speech(&self, text: &str) -> Result<Vec<u8>, String> {
        let r = self
            .post("audio/speech")
            .send_json(serde_json::json!({"model": self.model, "input": text, "voice": self.voice, "response_format": "wav"}))
            .map_err(|e| format!("audio/speech: {e}"))?;
        let mut out = Vec::new();
        std::io::Read::read_to_end(&mut r.into_reader(), &mut out).map_err(|e| e.to_string())?;
        Ok(out)
    }

    fn transcription(&self, wav: &[u8]) -> Result<String, String> {
        // multipart/form-data with the file and the model.
        let boundary = "coplan-boundary-7d1c3f";
        let mut body = Vec::new();
        body.extend(
            format!(
                "--{boundary}\r\nContent-Disposition: form-data; name=\"model\"\r\n\r\n{}\r\n",
                self.model
            )
            .bytes(),
        );
        body.extend(format!("--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"speech.wav\"\r\nContent-Type: audio/wav\r\n\r\n").bytes());
        body.extend_from_slice(wav);
        body.extend(format!("\r\n--{boundary}--\r\n").bytes());
        let r = self
            .post("audio/transcriptions")
            .set(
                "Content-Type",
                &format!("multipart/form-data; boundary={boundary}"),
            )
            .send_bytes(&body)
            .map_err(|e| format!("audio/transcriptions: {e}"))?;
        let v: serde_json::Value = r
            .into_json()
            .map_err(|e| format!("audio/transcriptions: {e}"))?;
        v["text"]
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| "audio/transcriptions: the reply has no `text`".to_string())
    }
}

/// Speech to text.
#[derive(Debug, Clone, PartialEq)]
pub enum Stt {
    /// The page uses the browser's speech recognition where it has one.
    Browser,
    /// The server runs PocketSphinx (`pocketsphinx_continuous`) on the uploaded WAV, once the
    /// server has converted it to 16 kHz mono ([`crate::wav`]). Decoding is constrained to a bag-of-words grammar of
    /// `vocabulary` (`coplan_core::lexicon::recogniser_vocabulary`: the answer words and the
    /// scene's labels, colours and id parts): the generic language model mishears synthetic and
    /// accented speech badly, the grammar much less.
    PocketSphinx {
        /// Extra words the answers may use.
        vocabulary: Vec<String>,
    },
    /// An OpenAI-compatible `/v1/audio/transcriptions` endpoint (Whisper).
    OpenAi(AudioApi),
}

const DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

/// The words PocketSphinx's dictionary knows, read once (3 MB; every recognition needs them),
/// or `None` without a dictionary.
fn dictionary_words() -> Option<&'static std::collections::BTreeSet<String>> {
    static WORDS: std::sync::OnceLock<Option<std::collections::BTreeSet<String>>> =
        std::sync::OnceLock::new();
    WORDS
        .get_or_init(|| {
            let dict = std::fs::read_to_string(DICT).ok()?;
            Some(
                dict.lines()
                    .filter_map(|l| l.split_whitespace().next())
                    .map(str::to_string)
                    .collect(),
            )
        })
        .as_ref()
}

/// A JSGF grammar over the words the dictionary knows, or `None` without a dictionary.
fn grammar(vocabulary: &[String]) -> Option<String> {
    let known = dictionary_words()?;
    let mut words: Vec<String> = vocabulary.iter().map(|w| w.to_lowercase()).collect();
    words.sort();
    words.dedup();
    words.retain(|w| known.contains(w.as_str()));
    (!words.is_empty()).then(|| {
        format!(
            "#JSGF V1.0;\ngrammar answers;\npublic <answer> = <w>+;\n<w> = {};\n",
            words.join(" | ")
        )
    })
}

/// A JSGF grammar for the answers to one question (`expected`): a reference to one of its
/// objects ("the black one", "the second", "the box on the left", its name), optionally after a
/// yes or no and a "you can fly through"; a bare yes or no; or a "don't know"/"any" phrase.
/// Words the dictionary lacks are left out (with the alternatives they were in); `None` without
/// a dictionary or anything left. Far tighter than a loop over the scene's words: espeak-ng's
/// "the black one" decodes right at 120, 150, 175 and 220 words a minute with it, and as "blue
/// blocked the all you" with the word loop.
/// `yes_no` says whether the question takes a yes or no (a passability question or a read-back;
/// not "which one?", where a stray yes-word would only absorb noise).
pub fn question_grammar(
    expected: &coplan_core::lexicon::ExpectedAnswer,
    yes_no: bool,
) -> Option<String> {
    let known = dictionary_words()?;
    // Single letters ("y", "n") match any short noise, and "nah" swallows a spoken "no" (the
    // same answer, but heard as the rarer word): left out of spoken grammars.
    let alt = |items: &[String]| -> Option<String> {
        let kept: Vec<&str> = items
            .iter()
            .map(String::as_str)
            .filter(|p| p.len() > 1 && *p != "nah" && p.split(' ').all(|w| known.contains(w)))
            .collect();
        (!kept.is_empty()).then(|| kept.join(" | "))
    };
    let mut rules = Vec::new();
    let mut answer = Vec::new();
    let yesno: Vec<String> = expected.yes.iter().chain(&expected.no).cloned().collect();
    let yn = if yes_no { alt(&yesno) } else { None };
    if let Some(a) = &yn {
        rules.push(format!("<yesno> = {a};"));
    }
    let mut refs = Vec::new();
    let noun = match (alt(&expected.nouns), known.contains("one")) {
        (Some(n), true) => Some(format!("({n} | one)")),
        (Some(n), false) => Some(format!("({n})")),
        (None, true) => Some("one".to_string()),
        (None, false) => None,
    };
    if let Some(noun) = &noun {
        let colour = alt(&expected.colours)
            .map(|c| format!("[{c}]"))
            .unwrap_or_default();
        let rel = alt(&expected.relative)
            .map(|r| format!("[{r}]"))
            .unwrap_or_default();
        refs.push(format!(
            "[the] {rel} {colour} {noun} [on the (left | right)]"
        ));
    }
    if let Some(o) = alt(&expected.ordinals) {
        refs.push(format!("[the] ({o}) [one]"));
    }
    if let Some(r) = alt(&expected.relative) {
        refs.push(format!("[the] ({r}) [one]"));
    }
    if let Some(n) = alt(&expected.names) {
        refs.push(format!("[the] ({n})"));
    }
    if !refs.is_empty() {
        rules.push(format!("<ref> = {};", refs.join(" | ")));
        let leads: &[&str] = if yes_no {
            &[
                "you can fly through",
                "you can't fly through",
                "you can pass",
                "avoid",
            ]
        } else {
            &[]
        };
        let lead = leads
            .iter()
            .filter(|p| p.split(' ').all(|w| known.contains(w)))
            .copied()
            .collect::<Vec<_>>()
            .join(" | ");
        let lead = if lead.is_empty() {
            String::new()
        } else {
            format!("[{lead}]")
        };
        let pre = if yn.is_some() { "[<yesno>]" } else { "" };
        answer.push(format!("{pre} {lead} <ref>"));
    }
    if yn.is_some() {
        answer.push("<yesno>".to_string());
    }
    if let Some(p) = alt(&expected.phrases) {
        rules.push(format!("<phrase> = {p};"));
        answer.push("[i] <phrase>".to_string());
    }
    if answer.is_empty() {
        return None;
    }
    Some(format!(
        "#JSGF V1.0;\ngrammar answer;\npublic <answer> = {};\n{}\n",
        answer.join(" | "),
        rules.join("\n")
    ))
}

/// Why speech gave no result.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpeechError {
    /// The upload is not a recording the server takes (400 when it is no WAV file, 422 when it
    /// is one outside the limits of [`crate::wav`]).
    #[error(transparent)]
    Upload(#[from] WavError),
    /// The backend is off or failed (503).
    #[error("{0}")]
    Unavailable(String),
}

fn unavailable(e: impl ToString) -> SpeechError {
    SpeechError::Unavailable(e.to_string())
}

/// Runs blocking work (an OpenAI-compatible call) on the blocking pool, keeping `hold` (the
/// request's speech permit) until it ends, also when the request gives up first: so blocking
/// threads busy with speech never outnumber the permits.
async fn blocking<T: Send + 'static>(
    hold: impl Send + 'static,
    work: impl FnOnce() -> Result<T, String> + Send + 'static,
) -> Result<T, SpeechError> {
    tokio::task::spawn_blocking(move || {
        let r = work();
        drop(hold);
        r
    })
    .await
    .map_err(|_| unavailable("speech stopped"))?
    .map_err(SpeechError::Unavailable)
}

impl Tts {
    /// Parses `browser` or `espeak-ng`.
    pub fn parse(s: &str) -> Option<Tts> {
        match s {
            "browser" => Some(Tts::Browser),
            "espeak-ng" => Some(Tts::EspeakNg),
            _ => None,
        }
    }

    /// The name shown on the page.
    pub fn name(&self) -> &'static str {
        match self {
            Tts::Browser => "browser",
            Tts::EspeakNg => "espeak-ng",
            Tts::OpenAi(_) => "openai",
        }
    }

    /// A WAV of `text`, with the RIFF and data sizes of the bytes it holds. `hold` is kept until
    /// the work ends (also when the request gives up first); dropping the future stops espeak-ng.
    pub async fn synthesize(
        &self,
        text: &str,
        hold: impl Send + Sync + 'static,
    ) -> Result<Vec<u8>, SpeechError> {
        let wav = match self {
            Tts::Browser => {
                return Err(unavailable(
                    "server speech synthesis is off (--tts browser): the page speaks itself",
                ))
            }
            Tts::OpenAi(api) => {
                let (api, text) = (api.clone(), text.to_string());
                blocking(hold, move || api.speech(&text)).await?
            }
            Tts::EspeakNg => {
                // The text goes on standard input, never as an argument: a text that starts with
                // "-" is spoken, not obeyed.
                child::run(
                    "espeak-ng",
                    &[OsStr::new("--stdout"), OsStr::new("--stdin")],
                    text.as_bytes(),
                    TTS_LIMITS,
                    std::sync::Arc::new(hold),
                )
                .await
                .map_err(unavailable)?
            }
        };
        crate::wav::fix_sizes(wav)
            .ok_or_else(|| unavailable(format!("{} produced no WAV audio", self.name())))
    }
}

impl Stt {
    /// Parses `browser` or `pocketsphinx`.
    pub fn parse(s: &str) -> Option<Stt> {
        match s {
            "browser" => Some(Stt::Browser),
            "pocketsphinx" => Some(Stt::PocketSphinx {
                vocabulary: Vec::new(),
            }),
            _ => None,
        }
    }

    /// The name shown on the page.
    pub fn name(&self) -> &'static str {
        match self {
            Stt::Browser => "browser",
            Stt::PocketSphinx { .. } => "pocketsphinx",
            Stt::OpenAi(_) => "openai",
        }
    }

    /// Checks an upload before any work: the backend is on, and the bytes are a WAV recording
    /// within [`crate::wav`]'s limits.
    pub fn check(&self, wav: &[u8]) -> Result<(), SpeechError> {
        if *self == Stt::Browser {
            return Err(unavailable(
                "server speech recognition is off (--stt browser)",
            ));
        }
        crate::wav::parse(wav)?;
        Ok(())
    }

    /// The words in a WAV recording.
    pub async fn transcribe(&self, wav: &[u8]) -> Result<String, SpeechError> {
        self.transcribe_for(wav, None, ())
            .await
            .map(|(text, _)| text)
    }

    /// The words in a WAV recording, decoded first with `question` (one open question's
    /// grammar, [`question_grammar`]) when given, then, if that hears nothing, with the
    /// scene-wide word loop. Returns the text and which grammar gave it (`"question"` or
    /// `"scene"`). The recording is checked ([`Stt::check`]) and, for PocketSphinx, converted
    /// in the process ([`Recording::to_decoder_wav`]). `hold` is kept until the work ends;
    /// dropping the future stops PocketSphinx and removes its files.
    pub async fn transcribe_for(
        &self,
        wav: &[u8],
        question: Option<&str>,
        hold: impl Send + Sync + 'static,
    ) -> Result<(String, &'static str), SpeechError> {
        self.transcribe_in(&std::env::temp_dir(), wav, question, hold)
            .await
    }

    /// [`Stt::transcribe_for`] with PocketSphinx's files in a fresh folder under `temp`.
    pub async fn transcribe_in(
        &self,
        temp: &std::path::Path,
        wav: &[u8],
        question: Option<&str>,
        hold: impl Send + Sync + 'static,
    ) -> Result<(String, &'static str), SpeechError> {
        self.check(wav)?;
        let vocabulary = match self {
            Stt::Browser => return Err(unavailable("server speech recognition is off")),
            Stt::OpenAi(api) => {
                let (api, wav) = (api.clone(), wav.to_vec());
                let text = blocking(hold, move || api.transcription(&wav)).await?;
                return Ok((text, "scene"));
            }
            Stt::PocketSphinx { vocabulary } => vocabulary,
        };
        let hold: child::Hold = std::sync::Arc::new(hold);
        let bytes = wav.to_vec();
        let converted = tokio::task::spawn_blocking(move || {
            Recording::decode(&bytes).map(|r| r.to_decoder_wav())
        })
        .await
        .map_err(|_| unavailable("recognition stopped"))??;
        let dir = Workspace::new(temp)?;
        let input = dir.write("16k.wav", &converted)?;
        if let Some(g) = question {
            let text = pocketsphinx(&dir, &input, Some(g), hold.clone()).await?;
            if !text.trim().is_empty() {
                drop(hold);
                return Ok((text, "question"));
            }
        }
        let text = pocketsphinx(&dir, &input, grammar(vocabulary).as_deref(), hold.clone()).await?;
        drop(hold);
        Ok((text, "scene"))
    }
}

/// Largest grammar file written for one decoding, bytes: with [`crate::wav::MAX_DECODER_WAV`],
/// what one transcription may hold in the temp folder.
pub const MAX_GRAMMAR: usize = 256 << 10;

/// Bytes one transcription may hold in the temp folder at most.
pub const MAX_TEMP_PER_UPLOAD: usize = crate::wav::MAX_DECODER_WAV + MAX_GRAMMAR;

/// A fresh folder of the server's own in the temp folder, removed when dropped (also when the
/// request gives up midway).
struct Workspace(std::path::PathBuf);

impl Workspace {
    fn new(temp: &std::path::Path) -> Result<Workspace, SpeechError> {
        let dir = temp.join(format!("coplan-stt-{:016x}", crate::random_u64()));
        std::fs::create_dir(&dir)
            .map_err(|_| unavailable("the server could not store the recording"))?;
        Ok(Workspace(dir))
    }

    fn write(&self, name: &str, bytes: &[u8]) -> Result<std::path::PathBuf, SpeechError> {
        let p = self.0.join(name);
        std::fs::File::create_new(&p)
            .and_then(|mut f| f.write_all(bytes))
            .map_err(|_| unavailable("the server could not store the recording"))?;
        Ok(p)
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// PocketSphinx on the 16 kHz file `input`, under the JSGF grammar `jsgf` when given. Every
/// argument is fixed; the files are the server's own.
async fn pocketsphinx(
    dir: &Workspace,
    input: &std::path::Path,
    jsgf: Option<&str>,
    hold: child::Hold,
) -> Result<String, SpeechError> {
    let gp = dir.0.join("answers.jsgf");
    let _ = std::fs::remove_file(&gp);
    let mut args: Vec<&OsStr> = vec![
        OsStr::new("-infile"),
        input.as_os_str(),
        OsStr::new("-logfn"),
        OsStr::new("/dev/null"),
    ];
    if let Some(g) = jsgf.filter(|g| g.len() <= MAX_GRAMMAR) {
        dir.write("answers.jsgf", g.as_bytes())?;
        args.push(OsStr::new("-jsgf"));
        args.push(gp.as_os_str());
    }
    let out = child::run("pocketsphinx_continuous", &args, b"", STT_LIMITS, hold)
        .await
        .map_err(unavailable)?;
    Ok(String::from_utf8_lossy(&out)
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[ignore = "needs PocketSphinx's dictionary: scripts/test installs pocketsphinx"]
    fn a_question_grammar_names_only_the_offered_objects() {
        assert!(
            std::path::Path::new(DICT).exists(),
            "{DICT} is missing (scripts/test installs pocketsphinx)"
        );
        let scene = crate::default_scene();
        let which = coplan_core::lexicon::expected_answer(&scene, &["blue-box", "black-box"]);
        let g = question_grammar(&which, false).expect("a grammar");
        assert!(g.contains("black") && g.contains("blue"), "{g}");
        assert!(!g.contains("yellow"), "only the offered objects: {g}");
        assert!(!g.contains("<yesno>"), "no yes or no for which-one: {g}");
        assert!(g.contains("don't know"), "{g}");
        let net = coplan_core::lexicon::expected_answer(&scene, &["net"]);
        let g = question_grammar(&net, true).expect("a grammar");
        assert!(g.contains("<yesno> = ") && g.contains("| no |"), "{g}");
        assert!(!g.contains("| y |") && !g.contains("nah"), "{g}");
        assert!(g.contains("fly through"), "{g}");
    }
}
