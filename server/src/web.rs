//! The static web app: pre-compressed files, MIME types, cache and security headers.

use std::path::Path;

use axum::Router;
use axum::extract::Request;
use axum::http::{HeaderValue, header};
use axum::middleware::{self, Next};
use axum::response::Response;
use tower_http::services::{ServeDir, ServeFile};

/// The Content-Security-Policy of every response. Scripts only from our origin; wasm compilation
/// is allowed by `'wasm-unsafe-eval'` (not `'unsafe-eval'`); no inline scripts or styles, no
/// plugins, no framing.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; \
style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; worker-src 'self'; \
object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// Cache policy for content-hashed files (`name.<16 hex digits>.ext`).
pub const CACHE_IMMUTABLE: &str = "public, max-age=31536000, immutable";
/// Cache policy for everything else: always revalidate.
pub const CACHE_REVALIDATE: &str = "no-cache";

/// Serves `web_root`, preferring `.br` and `.gz` siblings when the client accepts them.
pub fn static_files(web_root: &Path) -> Router {
    let index = web_root.join("index.html");
    let serve_dir = ServeDir::new(web_root)
        .precompressed_br()
        .precompressed_gzip()
        .fallback(
            ServeFile::new(&index)
                .precompressed_br()
                .precompressed_gzip(),
        );
    Router::new()
        .fallback_service(serve_dir)
        .layer(middleware::from_fn(cache_headers))
}

/// True for file names that carry a content hash: a `.`-separated part of exactly 16 hex digits.
pub fn is_content_hashed(path: &str) -> bool {
    let file_name = path.rsplit('/').next().unwrap_or(path);
    file_name
        .split('.')
        .skip(1)
        .any(|part| part.len() == 16 && part.bytes().all(|b| b.is_ascii_hexdigit()))
}

async fn cache_headers(request: Request, next: Next) -> Response {
    let immutable = is_content_hashed(request.uri().path());
    let mut response = next.run(request).await;
    if response.status().is_success() {
        let policy = if immutable {
            CACHE_IMMUTABLE
        } else {
            CACHE_REVALIDATE
        };
        response
            .headers_mut()
            .insert(header::CACHE_CONTROL, HeaderValue::from_static(policy));
    }
    response
}

/// Adds the security headers to every response, API and static alike.
pub async fn security_headers(request: Request, next: Next) -> Response {
    let mut response = next.run(request).await;
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CONTENT_SECURITY_POLICY),
    );
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    headers.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    headers.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    headers.insert(
        "cross-origin-opener-policy",
        HeaderValue::from_static("same-origin"),
    );
    headers.insert(
        "permissions-policy",
        HeaderValue::from_static("camera=(), microphone=(), geolocation=()"),
    );
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashed_names_are_recognised() {
        assert!(is_content_hashed(
            "/pkg/interdreamer_web_bg.0123456789abcdef.wasm"
        ));
        assert!(is_content_hashed("boot.a1b2c3d4e5f60718.js"));
        assert!(!is_content_hashed("/index.html"));
        assert!(!is_content_hashed("/pkg/app.0123.js"));
        assert!(!is_content_hashed("/assets/0123456789abcdef"));
        assert!(!is_content_hashed("/pkg/app.0123456789abcdeg.js"));
    }
}
