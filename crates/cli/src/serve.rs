//! `coplan serve`: the web interface.

use std::io::Read;
use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use coplan_server::{builtin_layouts, default_scene, ServerConfig, Stt, Tts};

use crate::exit::BadInput;
use crate::load_scene;

/// `coplan serve` arguments.
#[derive(Args, Debug)]
pub struct ServeCmd {
    /// The scene missions plan on (default: the paper's real-world arena).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Address to bind; keep it on 127.0.0.1 unless you mean to expose the robot.
    #[arg(long, default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// Speech out: browser (the page's speech synthesis) or espeak-ng (the server's) [env:
    /// COPLAN_TTS].
    #[arg(long)]
    tts: Option<String>,
    /// Speech in: browser (the page's recogniser) or pocketsphinx (recordings sent to the
    /// server) [env: COPLAN_STT].
    #[arg(long)]
    stt: Option<String>,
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
    let tts = Tts::parse(&tts_name)
        .ok_or_else(|| BadInput::msg(format!("--tts {tts_name}: use browser or espeak-ng")))?;
    let stt = Stt::parse(&stt_name)
        .ok_or_else(|| BadInput::msg(format!("--stt {stt_name}: use browser or pocketsphinx")))?;
    let stt = match stt {
        // Let the recogniser expect the scene's words.
        Stt::PocketSphinx { .. } => {
            let mut vocabulary = Vec::new();
            for o in &scene.objects {
                vocabulary.extend(o.id.split(['-', '_']).map(str::to_string));
                vocabulary.push(o.label.clone());
                vocabulary.extend(o.color.clone());
            }
            Stt::PocketSphinx { vocabulary }
        }
        other => other,
    };
    let token = token()?;
    let config = ServerConfig {
        scene,
        token: token.clone(),
        layouts: builtin_layouts(),
        tts,
        stt,
    };
    let rt = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    rt.block_on(async move {
        let listener = tokio::net::TcpListener::bind(a.addr)
            .await
            .with_context(|| format!("binding {}", a.addr))
            .map_err(BadInput::wrap_anyhow)?;
        let addr = listener.local_addr().context("local address")?;
        eprintln!("coplan: serving http://{addr}/#token={token}");
        eprintln!("coplan: mutating API calls need the header `Authorization: Bearer {token}`");
        axum::serve(listener, coplan_server::router(config))
            .await
            .context("serving")
    })
}
