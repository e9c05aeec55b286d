//! One TCP connection: HTTP/1.1 through hyper, one request per connection, with hyper's own
//! answers made like the server's. hyper answers a request it cannot parse (a bad request line
//! or header, headers or a target too large) itself, before any middleware runs, with a bare
//! status line; [`Guarded`] sees that the service never ran and writes instead the server's JSON
//! error with the security headers. Keep-alive is off so that this holds for every request: on
//! a kept-alive connection a second, unparseable request would follow a served one.

use std::io;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpStream;

/// Largest request head (request line and headers), bytes.
pub const MAX_HEAD: usize = 64 * 1024;

/// Serves `stream` with `app`: at most one request, its headers within `header_timeout`.
pub async fn serve(stream: TcpStream, app: axum::Router, header_timeout: Duration) {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use hyper_util::service::TowerToHyperService;
    use tower::ServiceExt;

    let served = Arc::new(AtomicBool::new(false));
    let seen = served.clone();
    let service = app.map_request(move |req: axum::http::Request<hyper::body::Incoming>| {
        seen.store(true, Ordering::SeqCst);
        req.map(axum::body::Body::new)
    });
    let io = TokioIo::new(Guarded {
        inner: stream,
        served,
        rewrite: Rewrite::Undecided,
    });
    let _ = hyper::server::conn::http1::Builder::new()
        .timer(TokioTimer::new())
        .header_read_timeout(header_timeout)
        // A request's head (its line and headers) must fit in 64 KiB: 431 beyond.
        .max_buf_size(MAX_HEAD)
        .keep_alive(false)
        .serve_connection(io, TowerToHyperService::new(service))
        .with_upgrades()
        .await;
}

/// What [`Guarded`] does with what hyper writes.
enum Rewrite {
    /// Nothing written yet.
    Undecided,
    /// The service answered: bytes pass through.
    Pass,
    /// hyper answered on its own: its bytes are dropped, ours (from `.1` on) go out instead.
    Replace(Vec<u8>, usize),
}

/// The connection's stream, rewriting hyper's own error answers (see the module).
struct Guarded {
    inner: TcpStream,
    served: Arc<AtomicBool>,
    rewrite: Rewrite,
}

/// The server's answer in place of hyper's bare `status`: JSON, the security headers, closed.
fn own_answer(status: u16) -> Vec<u8> {
    let code =
        axum::http::StatusCode::from_u16(status).unwrap_or(axum::http::StatusCode::BAD_REQUEST);
    let reason = code.canonical_reason().unwrap_or("Bad Request");
    let body = serde_json::json!({
        "error": format!("the server could not read this request: {}", reason.to_lowercase())
    })
    .to_string();
    let mut head = format!("HTTP/1.1 {} {reason}\r\n", code.as_u16());
    for (k, v) in crate::guard::security_headers(None) {
        head.push_str(&format!("{k}: {}\r\n", v.to_str().unwrap_or("")));
    }
    head.push_str(&format!(
        "content-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
        body.len()
    ));
    head.into_bytes()
}

impl Guarded {
    /// Sends what is left of our own answer.
    fn poll_replacement(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        if let Rewrite::Replace(bytes, at) = &mut self.rewrite {
            while *at < bytes.len() {
                let n = std::task::ready!(Pin::new(&mut self.inner).poll_write(cx, &bytes[*at..]))?;
                if n == 0 {
                    return Poll::Ready(Err(io::ErrorKind::WriteZero.into()));
                }
                *at += n;
            }
        }
        Poll::Ready(Ok(()))
    }
}

impl AsyncRead for Guarded {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_read(cx, buf)
    }
}

impl AsyncWrite for Guarded {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let me = &mut *self;
        if let Rewrite::Undecided = me.rewrite {
            me.rewrite = if me.served.load(Ordering::SeqCst) {
                Rewrite::Pass
            } else {
                // "HTTP/1.1 400 Bad Request\r\n…": hyper's own answer.
                let status = std::str::from_utf8(buf.get(9..12).unwrap_or(b""))
                    .ok()
                    .and_then(|c| c.parse().ok())
                    .unwrap_or(400);
                Rewrite::Replace(own_answer(status), 0)
            };
        }
        match me.rewrite {
            Rewrite::Pass => Pin::new(&mut me.inner).poll_write(cx, buf),
            _ => {
                std::task::ready!(me.poll_replacement(cx))?;
                Poll::Ready(Ok(buf.len()))
            }
        }
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        std::task::ready!(self.poll_replacement(cx))?;
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        std::task::ready!(self.poll_replacement(cx))?;
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}
