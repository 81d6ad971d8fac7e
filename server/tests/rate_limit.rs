//! Per-client rate limits on `POST /api/plan` and `POST /api/share`: 429 with `Retry-After` and a
//! JSON error over the limit, a bucket per client address, reads never limited, and
//! `X-Forwarded-For` used only when trusted.

use std::net::SocketAddr;

use axum::Router;
use axum::body::Body;
use axum::extract::ConnectInfo;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use interdreamer_server::planning::Planner;
use interdreamer_server::rate_limit::{RateLimitConfig, RateLimits};
use interdreamer_server::share::ShareStore;
use interdreamer_server::{AppState, app_with_limits};
use tower::ServiceExt;

fn config(plan: (u32, u32), share: (u32, u32), trust_forwarded_for: bool) -> RateLimitConfig {
    RateLimitConfig {
        plan_rate_per_min: plan.0,
        plan_burst: plan.1,
        share_rate_per_min: share.0,
        share_burst: share.1,
        trust_forwarded_for,
    }
}

fn router(dir: &std::path::Path, limits: &RateLimitConfig) -> Router {
    std::fs::write(dir.join("index.html"), "<!doctype html>").unwrap();
    let store = ShareStore::open(&dir.join("shares.db")).unwrap();
    let state = AppState::with_all(dir, Planner::builtin_only(), None, Some(store));
    app_with_limits(state, RateLimits::from_config(limits))
}

/// Sends `request` as if from `peer`; returns the status, the Retry-After header and the body.
async fn send(
    app: &Router,
    peer: &str,
    mut request: Request<Body>,
) -> (StatusCode, Option<u64>, serde_json::Value) {
    let peer: SocketAddr = peer.parse().unwrap();
    request.extensions_mut().insert(ConnectInfo(peer));
    let response = app.clone().oneshot(request).await.unwrap();
    let status = response.status();
    let retry = response
        .headers()
        .get(header::RETRY_AFTER)
        .map(|v| v.to_str().unwrap().parse().unwrap());
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    let body = serde_json::from_slice(&bytes).unwrap_or(serde_json::Value::Null);
    (status, retry, body)
}

fn plan(text: &str) -> Request<Body> {
    Request::post("/api/plan")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(serde_json::json!({ "text": text }).to_string()))
        .unwrap()
}

#[tokio::test]
async fn planning_over_the_limit_is_a_429_with_retry_after_per_client() {
    let dir = tempfile::tempdir().unwrap();
    // 2 a minute, bursts of 3.
    let app = router(dir.path(), &config((2, 3), (0, 0), false));
    for _ in 0..3 {
        let (status, retry, _) = send(&app, "10.0.0.1:5000", plan("a person kicks the ball")).await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(retry, None);
    }
    let (status, retry, body) = send(&app, "10.0.0.1:5001", plan("a person kicks the ball")).await;
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS);
    // One token comes back every 30 s.
    let retry = retry.expect("no Retry-After");
    assert!((1..=30).contains(&retry), "{retry}");
    assert_eq!(body["error"]["code"], "rate_limited");
    assert!(
        body["error"]["message"]
            .as_str()
            .unwrap()
            .contains("retry after")
    );
    // Another address is another client; the config route is not limited at all.
    let (status, _, _) = send(&app, "10.0.0.2:5000", plan("a person kicks the ball")).await;
    assert_eq!(status, StatusCode::OK);
    for _ in 0..10 {
        let request = Request::get("/api/config").body(Body::empty()).unwrap();
        assert_eq!(send(&app, "10.0.0.1:5000", request).await.0, StatusCode::OK);
    }
}

#[tokio::test]
async fn sharing_is_limited_but_reading_shares_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let app = router(dir.path(), &config((0, 0), (1, 2), false));
    // Bodies that fail validation still spend a token: the limit is on requests, not on
    // stored rows (a flood of bad bodies costs parsing too).
    for _ in 0..2 {
        let request = Request::post("/api/share")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from("{}"))
            .unwrap();
        assert_eq!(
            send(&app, "192.0.2.7:1", request).await.0,
            StatusCode::BAD_REQUEST
        );
    }
    let request = Request::post("/api/share")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from("{}"))
        .unwrap();
    let (status, retry, _) = send(&app, "192.0.2.7:1", request).await;
    assert_eq!(status, StatusCode::TOO_MANY_REQUESTS);
    assert_eq!(retry, Some(60));
    for _ in 0..20 {
        let request = Request::get("/api/share/abcdefghijkmnpqrstuvwxyz23")
            .body(Body::empty())
            .unwrap();
        assert_eq!(
            send(&app, "192.0.2.7:1", request).await.0,
            StatusCode::NOT_FOUND
        );
    }
    // Planning has no limit in this config.
    for _ in 0..5 {
        assert_eq!(
            send(&app, "192.0.2.7:1", plan("a person kicks the ball"))
                .await
                .0,
            StatusCode::OK
        );
    }
}

#[tokio::test]
async fn forwarded_for_picks_the_client_only_when_trusted() {
    let forwarded = |client: &str| {
        let mut request = plan("a person kicks the ball");
        request.headers_mut().insert(
            "x-forwarded-for",
            format!("203.0.113.9, {client}").parse().unwrap(),
        );
        request
    };
    // Not trusted: every request from the proxy's address is one client, whatever the header.
    let dir = tempfile::tempdir().unwrap();
    let app = router(dir.path(), &config((1, 1), (0, 0), false));
    assert_eq!(
        send(&app, "127.0.0.1:1", forwarded("198.51.100.1")).await.0,
        StatusCode::OK
    );
    assert_eq!(
        send(&app, "127.0.0.1:1", forwarded("198.51.100.2")).await.0,
        StatusCode::TOO_MANY_REQUESTS
    );
    // Trusted: the last entry (the one the proxy added) is the client.
    let dir = tempfile::tempdir().unwrap();
    let app = router(dir.path(), &config((1, 1), (0, 0), true));
    assert_eq!(
        send(&app, "127.0.0.1:1", forwarded("198.51.100.1")).await.0,
        StatusCode::OK
    );
    assert_eq!(
        send(&app, "127.0.0.1:1", forwarded("198.51.100.2")).await.0,
        StatusCode::OK
    );
    assert_eq!(
        send(&app, "127.0.0.1:1", forwarded("198.51.100.1")).await.0,
        StatusCode::TOO_MANY_REQUESTS
    );
}
