//! The smaller routes: configuration, scene, layouts, candidate paths, WebSocket tickets, and
//! speech.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::{Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use coplan_core::wire::LegCandidates;
use coplan_core::{Endpoint, PlanLimits, Scene};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::app::{AppState, MAX_AUDIO_BODY, MAX_JSON_BODY, MAX_SCENE_BODY, TICKET_LIFETIME};
use crate::guard::{bad, json_object, ApiError};
use crate::speech::{SpeechError, MAX_TEMP_PER_UPLOAD};
use crate::{wav, ws};

type St = State<Arc<AppState>>;

/// `GET /api/config`.
pub async fn get_config(State(s): St) -> Json<Value> {
    Json(json!({
        "backend": "offline",
        "tts": s.config.tts.name(),
        "stt": s.config.stt.name(),
        "tau": s.config.intent.tau_intent,
        "limits": {"json_body": MAX_JSON_BODY, "audio_body": MAX_AUDIO_BODY,
                   "scene_body": MAX_SCENE_BODY, "scene_objects": s.config.max_scene_objects,
                   "audio_seconds": wav::MAX_SECONDS, "audio_rates": [wav::MIN_RATE, wav::MAX_RATE],
                   "speech_jobs": s.config.max_speech_jobs, "speech_temp_bytes": MAX_TEMP_PER_UPLOAD,
                   "websockets": s.config.max_sockets, "websocket_message": ws::MAX_MESSAGE},
    }))
}

/// `POST /api/tickets`: a one-time ticket for one WebSocket connection.
pub async fn ticket(State(s): St) -> Json<Value> {
    Json(json!({"ticket": s.tickets.issue(), "expires_in": TICKET_LIFETIME.as_secs()}))
}

/// `GET /api/scene`.
pub async fn get_scene(State(s): St) -> Json<Value> {
    let scene = s.scene.lock().expect("scene lock").clone();
    Json(serde_json::to_value(scene).expect("a scene serialises"))
}

/// Whether the server can plan on `scene`: its grid and its objects within the limits.
fn check_scene(scene: &Scene, max_objects: usize) -> Result<(), ApiError> {
    let too_big = |msg: String| ApiError(StatusCode::UNPROCESSABLE_ENTITY, msg);
    if scene.objects.len() > max_objects {
        return Err(too_big(format!(
            "the scene has {} objects; this server plans on at most {max_objects}",
            scene.objects.len()
        )));
    }
    let a = scene.arena;
    let cells = ((a.max[0] - a.min[0]) / scene.resolution).ceil()
        * ((a.max[1] - a.min[1]) / scene.resolution).ceil();
    let max = PlanLimits::default().max_cells as f64;
    if cells > max {
        return Err(too_big(format!(
            "the arena at resolution {} m is {cells:.0} grid cells; this server plans on at most {max:.0} (use a coarser resolution or a smaller arena)",
            scene.resolution
        )));
    }
    Ok(())
}

/// `PUT /api/scene`: a new scene for the next missions.
pub async fn put_scene(State(s): St, text: String) -> Result<Json<Value>, ApiError> {
    let scene = Scene::from_json(&text)
        .map_err(|e| ApiError(StatusCode::UNPROCESSABLE_ENTITY, format!("scene: {e}")))?;
    check_scene(&scene, s.config.max_scene_objects)?;
    *s.scene.lock().expect("scene lock") = scene;
    Ok(Json(json!({"ok": true})))
}

/// `GET /api/layouts`.
pub async fn get_layouts(State(s): St) -> Json<Value> {
    Json(Value::Array(
        s.config
            .layouts
            .iter()
            .map(|l| serde_json::to_value(l).expect("a layout serialises"))
            .collect(),
    ))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CandidatesReq {
    from: String,
    to: String,
}

/// `POST /api/candidates`: the candidate paths of one leg, searched on the session pool so a
/// large scene never holds up the API.
pub async fn candidates(State(s): St, body: Bytes) -> Result<Json<Value>, ApiError> {
    let req: CandidatesReq = json_object(&body)?;
    let scene = s.scene.lock().expect("scene lock").clone();
    let endpoint = |name: &str| Endpoint::parse(&scene, name).map_err(|e| bad(e.to_string()));
    let (from, to) = (endpoint(&req.from)?, endpoint(&req.to)?);
    let (tx, rx) = tokio::sync::oneshot::channel();
    s.pool.spawn(Box::new(move || {
        Box::pin(async move {
            let r = coplan_core::plan_leg(&scene, from, to, PlanLimits::default())
                .map(|leg| json!(LegCandidates::new(&scene, &leg)))
                .map_err(|e| e.to_string());
            let _ = tx.send(r);
        })
    }));
    let r = rx.await.map_err(|_| {
        ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            "the search stopped".into(),
        )
    })?;
    r.map(Json).map_err(bad)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpeakReq {
    text: String,
}

/// A permit for one speech job (synthesis or transcription), or a 429 saying how many run.
fn speech_permit(s: &AppState) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
    s.speech.clone().try_acquire_owned().map_err(|_| {
        ApiError(
            StatusCode::TOO_MANY_REQUESTS,
            format!(
                "{} speech jobs already run at once (the limit): try again shortly",
                s.config.max_speech_jobs
            ),
        )
    })
}

/// A speech error as an API error: 400 for an upload that is no WAV file, 422 for one outside
/// the limits, 503 for an unavailable backend.
fn speech_error(e: SpeechError) -> ApiError {
    let status = match &e {
        SpeechError::Upload(w) if w.is_malformed() => StatusCode::BAD_REQUEST,
        SpeechError::Upload(_) => StatusCode::UNPROCESSABLE_ENTITY,
        SpeechError::Unavailable(_) => StatusCode::SERVICE_UNAVAILABLE,
    };
    ApiError(status, e.to_string())
}

/// `POST /api/speech/synthesize`: a WAV of the text (the text goes to espeak-ng on standard
/// input: a text that starts with "-" is spoken, not obeyed).
pub async fn synthesize(State(s): St, body: Bytes) -> Result<Response, ApiError> {
    let req: SpeakReq = json_object(&body)?;
    if req.text.trim().is_empty() || req.text.len() > crate::MAX_TEXT {
        return Err(bad(format!(
            "`text` must be 1 to {} characters",
            crate::MAX_TEXT
        )));
    }
    if s.config.tts == crate::Tts::Browser {
        return Err(ApiError(
            StatusCode::SERVICE_UNAVAILABLE,
            "server speech synthesis is off (--tts browser): the page speaks itself".into(),
        ));
    }
    let permit = speech_permit(&s)?;
    let wav = s
        .config
        .tts
        .synthesize(&req.text, permit)
        .await
        .map_err(speech_error)?;
    Ok(([(header::CONTENT_TYPE, "audio/wav")], wav).into_response())
}

/// `POST /api/speech/transcribe[?mission=ID | ?sim=ID]`: the words in a recording, checked
/// before any work ([`crate::wav`]: 400 or 422 naming the problem). With a mission or an
/// episode whose question is open, the recogniser first expects that question's words only
/// (its objects' names and colours, the answer words), then the whole scene's.
pub async fn transcribe(
    State(s): St,
    Query(q): Query<TranscribeQuery>,
    audio: Bytes,
) -> Result<Json<Value>, ApiError> {
    if audio.is_empty() {
        return Err(bad("the body must be a WAV recording"));
    }
    if q.mission.is_some() && q.sim.is_some() {
        return Err(bad("give `mission` or `sim`, not both"));
    }
    s.config.stt.check(&audio).map_err(speech_error)?;
    let permit = speech_permit(&s)?;
    let sim_grammar = q.sim.and_then(|id| crate::sims::question_grammar(&s, id));
    let expected: Option<String> = sim_grammar.or_else(|| {
        q.mission.and_then(|id| {
            let missions = s.missions.lock().expect("missions lock");
            let (ids, yes_no) = missions.get(&id)?.open_question_objects()?;
            let scene = s.scene.lock().expect("scene lock");
            let ids: Vec<&str> = ids.iter().map(String::as_str).collect();
            crate::speech::question_grammar(
                &coplan_core::lexicon::expected_answer(&scene, &ids),
                yes_no,
            )
        })
    });
    let (text, grammar) = s
        .config
        .stt
        .transcribe_in(&s.config.temp_dir, &audio, expected.as_deref(), permit)
        .await
        .map_err(speech_error)?;
    Ok(Json(json!({"text": text, "grammar": grammar})))
}

/// The query of `POST /api/speech/transcribe`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranscribeQuery {
    /// The mission whose open question the recording answers.
    mission: Option<u64>,
    /// Or the episode whose open question (mode 2, beyond the paper) it answers.
    sim: Option<u64>,
}
