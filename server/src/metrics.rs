//! Prometheus metrics at `GET /metrics` (text format 0.0.4): requests by route and status, a
//! latency histogram, share-store errors and open connections. One set per process, so the
//! connection loop, the handlers and the share store all count into it.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicI64, AtomicU64, Ordering};
use std::sync::{LazyLock, Mutex};
use std::time::Instant;

use axum::extract::Request;
use axum::http::header;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

/// Upper bounds of the latency histogram's buckets, seconds.
const BUCKETS_S: [f64; 10] = [0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5];

/// The process's counters.
pub struct Metrics {
    requests: Mutex<BTreeMap<(&'static str, u16), u64>>,
    latency_buckets: [AtomicU64; BUCKETS_S.len()],
    latency_count: AtomicU64,
    latency_sum_us: AtomicU64,
    share_store_errors: AtomicU64,
    open_connections: AtomicI64,
}

/// The one set of metrics.
pub static METRICS: LazyLock<Metrics> = LazyLock::new(|| Metrics {
    requests: Mutex::new(BTreeMap::new()),
    latency_buckets: Default::default(),
    latency_count: AtomicU64::new(0),
    latency_sum_us: AtomicU64::new(0),
    share_store_errors: AtomicU64::new(0),
    open_connections: AtomicI64::new(0),
});

/// The route label of `path`: the API route's first two segments, `/healthz`, `/metrics`, or
/// `static` for the web app (a bounded set, whatever clients ask for).
pub fn route_of(path: &str) -> &'static str {
    const API: [&str; 6] = [
        "/api/plan",
        "/api/share",
        "/api/config",
        "/api/t2m",
        "/api/retrieval",
        "/api/other",
    ];
    if let Some(rest) = path.strip_prefix("/api/") {
        let first = rest.split('/').next().unwrap_or_default();
        return API
            .iter()
            .find(|r| r.strip_prefix("/api/") == Some(first))
            .copied()
            .unwrap_or("/api/other");
    }
    match path {
        "/healthz" => "/healthz",
        "/metrics" => "/metrics",
        _ => "static",
    }
}

impl Metrics {
    fn observe(&self, route: &'static str, status: u16, seconds: f64) {
        if let Ok(mut requests) = self.requests.lock() {
            *requests.entry((route, status)).or_insert(0) += 1;
        }
        for (bucket, bound) in self.latency_buckets.iter().zip(BUCKETS_S) {
            if seconds <= bound {
                bucket.fetch_add(1, Ordering::Relaxed);
            }
        }
        self.latency_count.fetch_add(1, Ordering::Relaxed);
        self.latency_sum_us
            .fetch_add((seconds * 1e6) as u64, Ordering::Relaxed);
    }

    /// A share-store operation failed.
    pub fn share_store_error(&self) {
        self.share_store_errors.fetch_add(1, Ordering::Relaxed);
    }

    /// A connection was accepted (`+1`) or closed (`-1`).
    pub fn connections(&self, delta: i64) {
        self.open_connections.fetch_add(delta, Ordering::Relaxed);
    }

    /// The metrics in Prometheus text format.
    pub fn render(&self) -> String {
        let mut out = String::new();
        out.push_str(
            "# HELP interdreamer_http_requests_total HTTP requests by route and status.\n",
        );
        out.push_str("# TYPE interdreamer_http_requests_total counter\n");
        if let Ok(requests) = self.requests.lock() {
            for ((route, status), n) in requests.iter() {
                let _ = writeln!(
                    out,
                    "interdreamer_http_requests_total{{route=\"{route}\",status=\"{status}\"}} {n}"
                );
            }
        }
        out.push_str(
            "# HELP interdreamer_http_request_duration_seconds Time to the response's head.\n",
        );
        out.push_str("# TYPE interdreamer_http_request_duration_seconds histogram\n");
        for (bucket, bound) in self.latency_buckets.iter().zip(BUCKETS_S) {
            let _ = writeln!(
                out,
                "interdreamer_http_request_duration_seconds_bucket{{le=\"{bound}\"}} {}",
                bucket.load(Ordering::Relaxed)
            );
        }
        let count = self.latency_count.load(Ordering::Relaxed);
        let _ = writeln!(
            out,
            "interdreamer_http_request_duration_seconds_bucket{{le=\"+Inf\"}} {count}"
        );
        let _ = writeln!(
            out,
            "interdreamer_http_request_duration_seconds_sum {}",
            self.latency_sum_us.load(Ordering::Relaxed) as f64 / 1e6
        );
        let _ = writeln!(
            out,
            "interdreamer_http_request_duration_seconds_count {count}"
        );
        out.push_str(
            "# HELP interdreamer_share_store_errors_total Failed share-store operations.\n",
        );
        out.push_str("# TYPE interdreamer_share_store_errors_total counter\n");
        let _ = writeln!(
            out,
            "interdreamer_share_store_errors_total {}",
            self.share_store_errors.load(Ordering::Relaxed)
        );
        out.push_str("# HELP interdreamer_open_connections Connections open now.\n");
        out.push_str("# TYPE interdreamer_open_connections gauge\n");
        let _ = writeln!(
            out,
            "interdreamer_open_connections {}",
            self.open_connections.load(Ordering::Relaxed)
        );
        out
    }
}

/// The middleware that counts every request and times it.
pub async fn record(request: Request, next: Next) -> Response {
    let route = route_of(request.uri().path());
    let start = Instant::now();
    let response = next.run(request).await;
    METRICS.observe(
        route,
        response.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    response
}

/// `GET /metrics`.
pub async fn handler() -> Response {
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        METRICS.render(),
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn routes_are_a_bounded_set() {
        assert_eq!(route_of("/api/share/abc"), "/api/share");
        assert_eq!(route_of("/api/plan"), "/api/plan");
        assert_eq!(route_of("/api/whatever/x"), "/api/other");
        assert_eq!(route_of("/pkg/app.0123456789abcdef.js"), "static");
        assert_eq!(route_of("/healthz"), "/healthz");
    }
}
