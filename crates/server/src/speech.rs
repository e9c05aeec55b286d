//! Voice backends: text to speech and speech to text, offline (espeak-ng, PocketSphinx) or the
//! browser's own (then the server does nothing), chosen by flags or environment.

use std::io::Write;
use std::process::{Command, Stdio};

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
    /// The server runs PocketSphinx (`pocketsphinx_continuous`) on the uploaded WAV, after `sox`
    /// converts it to 16 kHz mono. Decoding is constrained to a bag-of-words grammar of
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

/// A JSGF grammar over the words the dictionary knows, or `None` without a dictionary.
fn grammar(vocabulary: &[String]) -> Option<String> {
    let dict = std::fs::read_to_string(DICT).ok()?;
    let known: std::collections::BTreeSet<&str> = dict
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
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

    /// A WAV of `text`.
    pub fn synthesize(&self, text: &str) -> Result<Vec<u8>, String> {
        match self {
            Tts::Browser => {
                Err("server speech synthesis is off (--tts browser): the page speaks itself".into())
            }
            Tts::OpenAi(api) => api.speech(text),
            Tts::EspeakNg => {
                let out = Command::new("espeak-ng")
                    .arg("--stdout")
                    .arg(text)
                    .output()
                    .map_err(|e| {
                        format!("espeak-ng could not run: {e} (install the espeak-ng package)")
                    })?;
                if !out.status.success() || out.stdout.is_empty() {
                    return Err(format!(
                        "espeak-ng failed: {}",
                        String::from_utf8_lossy(&out.stderr)
                    ));
                }
                Ok(out.stdout)
            }
        }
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

    /// The words in a WAV recording.
    pub fn transcribe(&self, wav: &[u8]) -> Result<String, String> {
        match self {
            Stt::Browser => Err("server speech recognition is off (--stt browser)".into()),
            Stt::OpenAi(api) => api.transcription(wav),
            Stt::PocketSphinx { vocabulary } => {
                let dir = std::env::temp_dir().join(format!(
                    "coplan-stt-{}-{}",
                    std::process::id(),
                    std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map(|d| d.as_nanos())
                        .unwrap_or(0)
                ));
                std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
                let input = dir.join("in.wav");
                let conv = dir.join("16k.wav");
                std::fs::File::create(&input)
                    .and_then(|mut f| f.write_all(wav))
                    .map_err(|e| e.to_string())?;
                let sox = Command::new("sox")
                    .arg(&input)
                    .args(["-r", "16000", "-c", "1", "-b", "16"])
                    .arg(&conv)
                    .stderr(Stdio::piped())
                    .output()
                    .map_err(|e| format!("sox could not run: {e} (install the sox package)"))?;
                if !sox.status.success() {
                    let _ = std::fs::remove_dir_all(&dir);
                    return Err(format!(
                        "not a readable recording: {}",
                        String::from_utf8_lossy(&sox.stderr).trim()
                    ));
                }
                let mut cmd = Command::new("pocketsphinx_continuous");
                cmd.arg("-infile").arg(&conv).args(["-logfn", "/dev/null"]);
                if let Some(g) = grammar(vocabulary) {
                    let gp = dir.join("answers.jsgf");
                    if std::fs::write(&gp, g).is_ok() {
                        cmd.arg("-jsgf").arg(&gp);
                    }
                }
                let ps = cmd
                    .output()
                    .map_err(|e| format!("pocketsphinx could not run: {e} (install pocketsphinx and pocketsphinx-en-us)"));
                let _ = std::fs::remove_dir_all(&dir);
                let ps = ps?;
                if !ps.status.success() {
                    return Err(format!(
                        "pocketsphinx failed: {}",
                        String::from_utf8_lossy(&ps.stderr).trim()
                    ));
                }
                let text = String::from_utf8_lossy(&ps.stdout)
                    .lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect::<Vec<_>>()
                    .join(" ");
                Ok(text)
            }
        }
    }
}
