//! What every request passes before a handler sees it, and what every response carries: the
//! server's side of the threat model in `docs/api.md`.
//!
//! In order, outermost first: security headers on every response (a Content-Security-Policy
//! allowing only this origin, `X-Frame-Options: DENY`, `X-Content-Type-Options: nosniff`; the
//! answers hyper writes itself get them from `conn`); the `Host` check (exactly one `Host`
//! header, else 400; the authority of an absolute-form target governs; DNS rebinding: a page on
//! another name cannot reach the API), 421 otherwise; a
//! time limit on reading and handling the request, 408 after it; errors normalised to JSON
//! `{"error": …}`; the token on every `/api/` route (the `Authorization` header, or for a
//! WebSocket upgrade of a WebSocket route a one-time ticket from `POST /api/tickets`), with the
//! `Origin` of a
//! WebSocket upgrade checked; and the body limit checked on `Content-Length` before anything is
//! read.

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::app::AppState;
pub use crate::error::{bad, json_object, ApiError, RETRY_AFTER_SECS};

/// Equal in constant time (for the token).
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

/// The security headers, with WebSocket connections allowed to `host` (the request's own, when
/// it is one this server answers to).
pub fn security_headers(host: Option<&str>) -> Vec<(header::HeaderName, HeaderValue)> {
    let connect = match host {
        Some(h) => format!("'self' ws://{h} wss://{h}"),
        None => "'self'".to_string(),
    };
    let csp = format!(
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; \
         media-src 'self' blob: data:; connect-src {connect}; base-uri 'none'; \
         form-action 'self'; frame-ancestors 'none'"
    );
    let mut h = vec![
        (header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY")),
        (
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ),
        (
            header::REFERRER_POLICY,
            HeaderValue::from_static("no-referrer"),
        ),
    ];
    if let Ok(v) = HeaderValue::from_str(&csp) {
        h.insert(0, (header::CONTENT_SECURITY_POLICY, v));
    }
    h
}

/// The host a request is for: the authority of an absolute-form target (RFC 9112 §3.2.2: it
/// governs, and `Host` is ignored), else the one `Host` header; `Err` with a 400 when there is
/// not exactly one `Host` header (RFC 9112 §3.2).
fn request_host(req: &Request) -> Result<String, ApiError> {
    let hosts: Vec<&HeaderValue> = req.headers().get_all(header::HOST).iter().collect();
    let [host] = hosts[..] else {
        return Err(bad(format!(
            "a request needs exactly one Host header; this one has {}",
            hosts.len()
        )));
    };
    if let Some(a) = req.uri().authority() {
        let port = a.port_u16().or(match req.uri().scheme_str() {
            Some("https") => Some(443),
            _ => Some(80),
        });
        return Ok(match (a.port_u16(), port) {
            (None, Some(p)) => format!("{}:{p}", a.host()),
            _ => a.as_str().to_string(),
        });
    }
    host.to_str()
        .map(str::to_string)
        .map_err(|_| bad("the Host header is not text"))
}

/// Security headers on every response.
pub async fn headers(State(s): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    let host = request_host(&req).ok().filter(|h| s.allowed_host(h));
    let mut resp = next.run(req).await;
    let h = resp.headers_mut();
    for (k, v) in security_headers(host.as_deref()) {
        h.insert(k, v);
    }
    resp
}

/// Exactly one `Host` header (400 otherwise), and the request's host (`request_host`) must
/// name this server: 421 otherwise.
pub async fn host(State(s): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    let host = match request_host(&req) {
        Ok(h) => h,
        Err(e) => return e.into_response(),
    };
    if !s.allowed_host(&host) {
        return ApiError(
            StatusCode::MISDIRECTED_REQUEST,
            format!("this server answers only to {}", s.allowed_hosts.join(", ")),
        )
        .into_response();
    }
    next.run(req).await
}

/// A request must be read and handled within the time limit: 408 otherwise.
pub async fn timeout(State(s): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    match tokio::time::timeout(s.config.request_timeout, next.run(req)).await {
        Ok(r) => r,
        Err(_) => {
            let mut r = ApiError(
                StatusCode::REQUEST_TIMEOUT,
                format!(
                    "the request was not received and handled within {} s",
                    s.config.request_timeout.as_secs()
                ),
            )
            .into_response();
            // The rest of a half-sent body is not read: close the connection.
            r.headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
            r
        }
    }
}

/// Every error response is JSON `{"error": …}` (axum's own rejections and 405s included).
pub async fn json_errors(req: Request, next: Next) -> Response {
    let resp = next.run(req).await;
    let status = resp.status();
    if !(status.is_client_error() || status.is_server_error()) {
        return resp;
    }
    let is_json = resp
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if is_json {
        return resp;
    }
    let (parts, body) = resp.into_parts();
    let text = axum::body::to_bytes(body, 4096)
        .await
        .map(|b| String::from_utf8_lossy(&b).trim().to_string())
        .unwrap_or_default();
    let msg = if text.is_empty() {
        status.canonical_reason().unwrap_or("error").to_lowercase()
    } else {
        text
    };
    let mut r = ApiError(status, msg).into_response();
    for (k, v) in parts.headers.iter() {
        if k != header::CONTENT_TYPE && k != header::CONTENT_LENGTH {
            r.headers_mut().insert(k, v.clone());
        }
    }
    r
}

/// Whether a request is a WebSocket upgrade.
fn is_upgrade(req: &Request) -> bool {
    req.method() == Method::GET
        && req
            .headers()
            .get(header::UPGRADE)
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.eq_ignore_ascii_case("websocket"))
}

/// The token on every `/api/` route; a WebSocket upgrade may carry a one-time ticket instead,
/// and its `Origin`, when sent, must be this server's.
pub async fn auth(State(s): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    if !req.uri().path().starts_with("/api/") {
        return next.run(req).await;
    }
    let upgrade = is_upgrade(&req);
    if upgrade {
        if let Some(origin) = req.headers().get(header::ORIGIN) {
            let ok = origin.to_str().ok().is_some_and(|o| {
                let host = o
                    .strip_prefix("http://")
                    .or_else(|| o.strip_prefix("https://"));
                host.is_some_and(|h| s.allowed_host(h))
            });
            if !ok {
                return ApiError(
                    StatusCode::FORBIDDEN,
                    "WebSocket connections are accepted only from this server's own page".into(),
                )
                .into_response();
            }
        }
    }
    let bearer = req
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok());
    let want = format!("Bearer {}", s.config.token);
    let token_ok = bearer.is_some_and(|b| same(b, &want));
    // A ticket opens a WebSocket route and nothing else.
    let ticket_ok = upgrade
        && crate::ws::is_route(req.uri().path())
        && req
            .uri()
            .query()
            .and_then(|q| q.split('&').find_map(|kv| kv.strip_prefix("ticket=")))
            .is_some_and(|t| s.take_ticket(t));
    if token_ok || ticket_ok {
        return next.run(req).await;
    }
    let msg = match (bearer, upgrade) {
        (Some(_), _) => "wrong bearer token: use the token `coplan serve` printed (or wrote to its --token-file)",
        (None, true) => "this WebSocket needs a ticket: POST /api/tickets with the bearer token, then connect with ?ticket=…",
        (None, false) => "this endpoint needs `Authorization: Bearer <token>`: the token `coplan serve` printed (or wrote to its --token-file)",
    };
    ApiError(StatusCode::UNAUTHORIZED, msg.into()).into_response()
}

/// Refuses, before reading anything, a body whose declared length is over the route's limit.
pub async fn length(req: Request, next: Next) -> Response {
    let limit = match req.uri().path() {
        "/api/speech/transcribe" => crate::MAX_AUDIO_BODY,
        "/api/scene" => crate::MAX_SCENE_BODY,
        _ => crate::MAX_JSON_BODY,
    };
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limit as u64) {
        let mut r = ApiError(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("the body is larger than this route's limit of {limit} bytes"),
        )
        .into_response();
        r.headers_mut()
            .insert(header::CONNECTION, HeaderValue::from_static("close"));
        return r;
    }
    next.run(req).await
}
