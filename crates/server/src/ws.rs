//! WebSocket limits. The server reads nothing from a client's socket but pings and closes, so a
//! message or frame over [`MAX_MESSAGE`] bytes closes the socket before its payload is read (a
//! watcher once made the server buffer 60 MiB messages), and at most
//! `ServerConfig::max_sockets` sockets are open at once (429 beyond, until one closes). Which
//! routes a ticket may open is [`is_route`]'s, checked by `guard::auth`.

use std::future::Future;

use axum::extract::ws::{WebSocket, WebSocketUpgrade};
use axum::http::StatusCode;
use axum::response::Response;

use crate::app::AppState;
use crate::guard::ApiError;

/// Largest message, and frame, read from a client, bytes.
pub const MAX_MESSAGE: usize = 4096;

/// Whether `path` is a WebSocket route (`/api/missions/{id}/ws`, `/api/sims/{id}/ws`): the only
/// routes a ticket opens.
pub fn is_route(path: &str) -> bool {
    let mut parts = path.split('/');
    matches!(
        (parts.next(), parts.next(), parts.next(), parts.next(), parts.next(), parts.next()),
        (Some(""), Some("api"), Some("missions" | "sims"), Some(id), Some("ws"), None)
            if !id.is_empty() && id.bytes().all(|b| b.is_ascii_digit())
    )
}

/// Upgrades to a socket that runs `serve`, counted against the cap for as long as it is open.
pub fn upgrade<F, Fut>(s: &AppState, ws: WebSocketUpgrade, serve: F) -> Result<Response, ApiError>
where
    F: FnOnce(WebSocket) -> Fut + Send + 'static,
    Fut: Future<Output = ()> + Send + 'static,
{
    let permit = s.sockets.clone().try_acquire_owned().map_err(|_| {
        ApiError(
            StatusCode::TOO_MANY_REQUESTS,
            format!(
                "{} WebSockets are already open (the limit): close one first",
                s.config.max_sockets
            ),
        )
    })?;
    Ok(ws
        .max_message_size(MAX_MESSAGE)
        .max_frame_size(MAX_MESSAGE)
        .on_upgrade(move |socket| async move {
            serve(socket).await;
            drop(permit);
        }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_stream_routes_are_websocket_routes() {
        assert!(is_route("/api/missions/12/ws"));
        assert!(is_route("/api/sims/3/ws"));
        for p in [
            "/api/scene",
            "/api/config",
            "/api/missions/12",
            "/api/missions/12/ws/",
            "/api/missions//ws",
            "/api/missions/x/ws",
            "/api/other/1/ws",
        ] {
            assert!(!is_route(p), "{p}");
        }
    }
}
