//! The HTTP shell: routes, static files, compression, cache and security headers.

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use interdreamer_server::{AppState, app};
use tower::ServiceExt;

const WASM_BYTES: &[u8] = b"\0asm\x01\0\0\0 a fake module body that is long enough";

/// A web root like the one `cargo xtask build-web` writes, with a pre-compressed wasm.
fn web_root() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let pkg = dir.path().join("pkg");
    std::fs::create_dir_all(&pkg).unwrap();
    std::fs::write(
        dir.path().join("index.html"),
        "<!doctype html><title>InterDreamer</title>",
    )
    .unwrap();
    std::fs::write(pkg.join("app_bg.0123456789abcdef.wasm"), WASM_BYTES).unwrap();
    // The .br sibling has different bytes, so a test can tell which one was served.
    std::fs::write(pkg.join("app_bg.0123456789abcdef.wasm.br"), b"BROTLI-BYTES").unwrap();
    std::fs::write(pkg.join("app_bg.0123456789abcdef.wasm.gz"), b"GZIP-BYTES").unwrap();
    std::fs::write(pkg.join("app.0123456789abcdef.js"), "export default 1;").unwrap();
    std::fs::write(dir.path().join("sw.js"), "const CACHE = 'interdreamer-x';").unwrap();
    dir
}

async fn get(
    root: &std::path::Path,
    uri: &str,
    accept_encoding: Option<&str>,
) -> axum::response::Response {
    let mut request = Request::builder().uri(uri);
    if let Some(enc) = accept_encoding {
        request = request.header(header::ACCEPT_ENCODING, enc);
    }
    app(AppState::new(root))
        .oneshot(request.body(Body::empty()).unwrap())
        .await
        .unwrap()
}

async fn body_bytes(response: axum::response::Response) -> Vec<u8> {
    response
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec()
}

#[tokio::test]
async fn healthz_answers_ok_json() {
    let root = web_root();
    let response = get(root.path(), "/healthz", None).await;
    assert_eq!(response.status(), StatusCode::OK);
    let json: serde_json::Value = serde_json::from_slice(&body_bytes(response).await).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["version"], env!("CARGO_PKG_VERSION"));
}

#[tokio::test]
async fn unknown_api_route_is_a_json_404() {
    let root = web_root();
    let response = get(root.path(), "/api/no-such-thing", None).await;
    assert_eq!(response.status(), StatusCode::NOT_FOUND);
    assert!(
        response.headers()[header::CONTENT_TYPE]
            .to_str()
            .unwrap()
            .starts_with("application/json")
    );
    let json: serde_json::Value = serde_json::from_slice(&body_bytes(response).await).unwrap();
    assert_eq!(json["error"]["code"], "not_found");
    assert!(json["error"]["message"].as_str().unwrap().contains("API"));
}

#[tokio::test]
async fn wasm_has_its_mime_type_and_uncompressed_bytes_without_accept_encoding() {
    let root = web_root();
    let response = get(root.path(), "/pkg/app_bg.0123456789abcdef.wasm", None).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()[header::CONTENT_TYPE], "application/wasm");
    assert!(response.headers().get(header::CONTENT_ENCODING).is_none());
    assert_eq!(body_bytes(response).await, WASM_BYTES);
}

#[tokio::test]
async fn brotli_copy_is_served_when_accepted() {
    let root = web_root();
    let response = get(
        root.path(),
        "/pkg/app_bg.0123456789abcdef.wasm",
        Some("gzip, deflate, br"),
    )
    .await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()[header::CONTENT_ENCODING], "br");
    assert_eq!(response.headers()[header::CONTENT_TYPE], "application/wasm");
    assert_eq!(body_bytes(response).await, b"BROTLI-BYTES");

    let response = get(
        root.path(),
        "/pkg/app_bg.0123456789abcdef.wasm",
        Some("gzip"),
    )
    .await;
    assert_eq!(response.headers()[header::CONTENT_ENCODING], "gzip");
    assert_eq!(body_bytes(response).await, b"GZIP-BYTES");
}

#[tokio::test]
async fn security_headers_are_on_every_response() {
    let root = web_root();
    for uri in [
        "/",
        "/healthz",
        "/api/missing",
        "/pkg/app.0123456789abcdef.js",
    ] {
        let response = get(root.path(), uri, None).await;
        let h = response.headers();
        let csp = h[header::CONTENT_SECURITY_POLICY].to_str().unwrap();
        assert!(
            csp.contains("script-src 'self' 'wasm-unsafe-eval'"),
            "{uri}: {csp}"
        );
        assert!(!csp.contains("'unsafe-inline'"), "{uri}");
        assert!(!csp.contains("'unsafe-eval'"), "{uri}");
        assert!(csp.contains("object-src 'none'"), "{uri}");
        assert!(csp.contains("frame-ancestors 'none'"), "{uri}");
        assert_eq!(h[header::X_CONTENT_TYPE_OPTIONS], "nosniff", "{uri}");
        assert_eq!(h[header::X_FRAME_OPTIONS], "DENY", "{uri}");
        assert_eq!(h[header::REFERRER_POLICY], "no-referrer", "{uri}");
    }
}

#[tokio::test]
async fn cache_headers_are_immutable_for_hashed_files_and_no_cache_for_index() {
    let root = web_root();
    let response = get(root.path(), "/pkg/app.0123456789abcdef.js", None).await;
    assert_eq!(
        response.headers()[header::CACHE_CONTROL],
        "public, max-age=31536000, immutable"
    );
    let ct = response.headers()[header::CONTENT_TYPE]
        .to_str()
        .unwrap()
        .to_string();
    assert!(ct.contains("javascript"), "{ct}");

    for uri in ["/", "/index.html"] {
        let response = get(root.path(), uri, None).await;
        assert_eq!(response.status(), StatusCode::OK, "{uri}");
        assert_eq!(
            response.headers()[header::CACHE_CONTROL],
            "no-cache",
            "{uri}"
        );
        let body = body_bytes(response).await;
        assert!(String::from_utf8(body).unwrap().contains("InterDreamer"));
    }
}

#[tokio::test]
async fn the_service_worker_is_javascript_at_the_root_and_always_revalidated() {
    // A browser only updates its worker when it sees a new /sw.js: never cache it as immutable.
    let root = web_root();
    let response = get(root.path(), "/sw.js", None).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()[header::CACHE_CONTROL], "no-cache");
    let ct = response.headers()[header::CONTENT_TYPE].to_str().unwrap();
    assert!(ct.contains("javascript"), "{ct}");
    assert!(
        String::from_utf8(body_bytes(response).await)
            .unwrap()
            .contains("interdreamer-x")
    );
}

#[tokio::test]
async fn unknown_app_paths_fall_back_to_the_app_and_traversal_is_refused() {
    let root = web_root();
    // Client-side routes (e.g. /s/{id} later) load the app shell.
    let response = get(root.path(), "/some/app/route", None).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert!(
        String::from_utf8(body_bytes(response).await)
            .unwrap()
            .contains("InterDreamer")
    );
    // A secret next to the web root must never be reachable.
    std::fs::write(
        root.path().parent().unwrap().join("secret.txt"),
        "TOP-SECRET",
    )
    .ok();
    for uri in [
        "/../secret.txt",
        "/pkg/../../secret.txt",
        "/%2e%2e/secret.txt",
    ] {
        let response = get(root.path(), uri, None).await;
        assert_eq!(response.status(), StatusCode::NOT_FOUND, "{uri}");
        let body = String::from_utf8_lossy(&body_bytes(response).await).to_string();
        assert!(!body.contains("TOP-SECRET"), "{uri}");
    }
}

#[tokio::test]
async fn a_missing_file_is_404_with_no_cache_not_the_app_under_its_name() {
    let root = web_root();
    for uri in [
        "/pkg/interdreamer_web.0123456789abcdef.js",
        "/pkg/interdreamer_web_bg.0123456789abcdef.wasm",
        "/assets/objects/nothing.idob",
        "/favicon.png",
    ] {
        let response = get(root.path(), uri, None).await;
        assert_eq!(response.status(), StatusCode::NOT_FOUND, "{uri}");
        let cache = response
            .headers()
            .get(header::CACHE_CONTROL)
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_string();
        assert!(
            !cache.contains("immutable") && !cache.contains("max-age"),
            "{uri}: {cache}"
        );
        let body = String::from_utf8(body_bytes(response).await).unwrap();
        assert!(!body.contains("InterDreamer"), "{uri}: the app shell");
    }
    // A file that is there is still served.
    let response = get(root.path(), "/index.html", None).await;
    assert_eq!(response.status(), StatusCode::OK);
}

#[tokio::test]
async fn odd_paths_and_methods_get_json_errors_and_never_an_open_redirect() {
    let root = web_root();
    // "//assets" would be redirected to "//assets/", another host to a browser.
    for uri in ["//assets", "//evil.example/x", "/%ff%fe", "/assets/./x.js"] {
        let response = get(root.path(), uri, None).await;
        assert!(
            response.status().is_client_error(),
            "{uri}: {}",
            response.status()
        );
        assert!(response.headers().get(header::LOCATION).is_none(), "{uri}");
        let content_type = response
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_string();
        assert!(
            content_type.starts_with("application/json"),
            "{uri}: {content_type}"
        );
    }
    // A route with the wrong method: 405 with a JSON body.
    let request = Request::delete("/api/plan").body(Body::empty()).unwrap();
    let response = app(AppState::new(root.path()))
        .oneshot(request)
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::METHOD_NOT_ALLOWED);
    let body: serde_json::Value = serde_json::from_slice(&body_bytes(response).await).unwrap();
    assert_eq!(body["error"]["code"], "method_not_allowed");
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status_in_prometheus_text() {
    let root = web_root();
    let count = |text: &str, line_start: &str| -> u64 {
        text.lines()
            .find_map(|l| l.strip_prefix(line_start))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or(0)
    };
    let metrics = || async {
        let response = get(root.path(), "/metrics", None).await;
        assert_eq!(response.status(), StatusCode::OK);
        let content_type = response.headers()[header::CONTENT_TYPE]
            .to_str()
            .unwrap()
            .to_string();
        assert!(
            content_type.starts_with("text/plain; version=0.0.4"),
            "{content_type}"
        );
        String::from_utf8(body_bytes(response).await).unwrap()
    };
    let ok = r#"interdreamer_http_requests_total{route="/healthz",status="200"} "#;
    let missing = r#"interdreamer_http_requests_total{route="/api/other",status="404"} "#;
    let before = metrics().await;
    for _ in 0..3 {
        get(root.path(), "/healthz", None).await;
    }
    get(root.path(), "/api/nothing/here", None).await;
    let after = metrics().await;
    // Other tests of this binary run at the same time: at least this test's requests.
    assert!(count(&after, ok) >= count(&before, ok) + 3, "{after}");
    assert!(count(&after, missing) > count(&before, missing), "{after}");
    let total = count(&after, "interdreamer_http_request_duration_seconds_count ");
    let inf = count(
        &after,
        r#"interdreamer_http_request_duration_seconds_bucket{le="+Inf"} "#,
    );
    assert!(total >= 4 && inf == total, "{after}");
    assert!(after.contains("# TYPE interdreamer_open_connections gauge"));
    assert!(after.contains("interdreamer_share_store_errors_total "));
}
