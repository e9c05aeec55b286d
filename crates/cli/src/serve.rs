//! `coplan serve`: the web interface.

use std::io::Read;
use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use coplan_server::{default_scene, ServerConfig, Stt, Tts};

use crate::exit::BadInput;
use crate::files::load_scene;
use crate::params::{CostArgs, IntentArgs};

/// `coplan serve` arguments.
#[derive(Args, Debug)]
pub struct ServeCmd {
    /// The scene missions plan on (default: the paper's real-world arena).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Address to bind; keep it on 127.0.0.1 unless you mean to expose the robot.
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// Speech out: browser (the page's speech synthesis), espeak-ng (the server's) or openai
    /// (an OpenAI-compatible /v1/audio/speech) [env: COPLAN_TTS].
    #[arg(long)]
    tts: Option<String>,
    /// Speech in: browser (the page's recogniser), pocketsphinx (recordings sent to the server)
    /// or openai (an OpenAI-compatible /v1/audio/transcriptions, e.g. Whisper) [env: COPLAN_STT].
    #[arg(long)]
    stt: Option<String>,
    /// Base URL of the audio endpoints for openai, up to /v1 [env: COPLAN_AUDIO_BASE_URL, else
    /// OPENAI_BASE_URL, else https://api.openai.com/v1]; the key comes from
    /// COPLAN_AUDIO_API_KEY or OPENAI_API_KEY.
    #[arg(long)]
    audio_base_url: Option<String>,
    /// Speech model for --tts openai.
    #[arg(long, default_value = "tts-1")]
    tts_model: String,
    /// Voice for --tts openai.
    #[arg(long, default_value = "alloy")]
    voice: String,
    /// Transcription model for --stt openai.
    #[arg(long, default_value = "whisper-1")]
    stt_model: String,
    /// Write the access token to this file (created with mode 0600) instead of printing it.
    #[arg(long)]
    token_file: Option<PathBuf>,
    /// Also answer to this `Host` (host:port), e.g. behind a reverse proxy; repeatable. The
    /// bound address (and localhost on loopback) is always accepted.
    #[arg(long)]
    allowed_host: Vec<String>,
    /// How long a question waits for an answer before its mission expires, seconds.
    #[arg(long, default_value_t = 1800.0)]
    answer_timeout: f64,
    /// Missions planning or waiting for answers at once (more get HTTP 429).
    #[arg(long, default_value_t = 500)]
    max_live_missions: usize,
    /// λ1, λ2, μ and the exact limit for missions whose request does not give them (the
    /// same names in the request's JSON: `query_cost`, `verify_cost`, `distance_cost`,
    /// `exact_limit`).
    #[command(flatten)]
    costs: CostArgs,
    /// How long a finished mission stays readable, seconds.
    #[arg(long, default_value_t = 600.0)]
    retention: f64,
    /// The intent parameters of cooperation episodes whose request does not give them (the
    /// same names in the request's JSON: `alpha`, `beta`, `gamma`, `epsilon`, `evidence`,
    /// `tau_intent`).
    #[command(flatten)]
    intent: IntentArgs,
}

fn token() -> Result<String> {
    if let Ok(t) = std::env::var("COPLAN_TOKEN") {
        if !t.trim().is_empty() {
            return Ok(t.trim().to_string());
        }
    }
    let mut b = [0u8; 16];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut b))
        .context("reading /dev/urandom for the access token (or set COPLAN_TOKEN)")?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

/// Writes the token to `path`, readable by its owner only: a new file renamed over it
/// (`coplan_server::token_file`); a symbolic link or a non-file there is bad input.
fn write_token(path: &std::path::Path, token: &str) -> Result<()> {
    use coplan_server::token_file::{write, TokenFileError};
    write(path, token).map_err(|e| match e {
        TokenFileError::Io { .. } => anyhow::Error::new(e),
        refused => BadInput::wrap(refused),
    })
}

/// Runs `coplan serve`.
pub fn serve(a: &ServeCmd) -> Result<()> {
    let scene = match &a.scene {
        Some(p) => load_scene(p)?,
        None => default_scene(),
    };
    let pick = |flag: &Option<String>, env: &str, default: &str| {
        flag.clone()
            .or_else(|| std::env::var(env).ok().filter(|v| !v.is_empty()))
            .unwrap_or_else(|| default.to_string())
    };
    let tts_name = pick(&a.tts, "COPLAN_TTS", "browser");
    let stt_name = pick(&a.stt, "COPLAN_STT", "browser");
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let audio = |model: &str| coplan_server::speech::AudioApi {
        base_url: a
            .audio_base_url
            .clone()
            .or_else(|| env("COPLAN_AUDIO_BASE_URL"))
            .or_else(|| env("OPENAI_BASE_URL"))
            .unwrap_or_else(|| "https://api.openai.com/v1".into()),
        model: model.to_string(),
        api_key: env("COPLAN_AUDIO_API_KEY").or_else(|| env("OPENAI_API_KEY")),
        voice: a.voice.clone(),
    };
    let tts = match tts_name.as_str() {
        "openai" => Tts::OpenAi(audio(&a.tts_model)),
        n => Tts::parse(n)
            .ok_or_else(|| BadInput::msg(format!("--tts {n}: use browser, espeak-ng or openai")))?,
    };
    let stt = match stt_name.as_str() {
        "openai" => Stt::OpenAi(audio(&a.stt_model)),
        n => Stt::parse(n).ok_or_else(|| {
            BadInput::msg(format!("--stt {n}: use browser, pocketsphinx or openai"))
        })?,
    };
    let stt = match stt {
        // Let the recogniser expect the scene's words.
        Stt::PocketSphinx { .. } => Stt::PocketSphinx {
            vocabulary: coplan_core::lexicon::recogniser_vocabulary(&scene),
        },
        other => other,
    };
    let token = token()?;
    for (name, v) in [
        ("--answer-timeout", a.answer_timeout),
        ("--retention", a.retention),
    ] {
        if !v.is_finite() || v <= 0.0 {
            return Err(BadInput::msg(format!(
                "{name} must be a positive number of seconds, got {v}"
            )));
        }
    }
    let config = ServerConfig {
        costs: a.costs.costs()?,
        exact_limit: a.costs.exact_limit,
        intent: a.intent.params()?,
        tts,
        stt,
        allowed_hosts: a.allowed_host.clone(),
        answer_timeout: Some(std::time::Duration::from_secs_f64(a.answer_timeout)),
        max_live_missions: a.max_live_missions,
        retention: std::time::Duration::from_secs_f64(a.retention),
        ..ServerConfig::new(scene, token.clone())
    };
    if let Some(p) = &a.token_file {
        write_token(p, &token)?;
    }
    let rt = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(a.addr)
            .await
            .with_context(|| format!("binding {}", a.addr))
            .map_err(BadInput::wrap_anyhow)?;
        let addr = listener.local_addr().context("local address")?;
        match &a.token_file {
            Some(p) => {
                eprintln!(
                    "coplan: serving http://{addr}/ (paste the token from {} into the page)",
                    p.display()
                );
                eprintln!(
                    "coplan: API calls need the header `Authorization: Bearer <the token in {}>`",
                    p.display()
                );
            }
            None => {
                eprintln!("coplan: serving http://{addr}/#token={token}");
                eprintln!("coplan: API calls need the header `Authorization: Bearer {token}`");
            }
        }
        coplan_server::serve_listener(listener, config)
            .await
            .context("serving")
    })
}
