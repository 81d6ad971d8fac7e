//! The static web app: pre-compressed files, MIME types, cache and security headers.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use axum::Router;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use tower_http::services::{ServeDir, ServeFile};

use crate::AppError;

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

/// Serves `web_root`, preferring `.br` and `.gz` siblings when the client accepts them. A path
/// that names a file (its last segment has an extension, or a content hash) which is not there,
/// and any traversal attempt, get 404 with `no-store`; other paths are the app's routes and get
/// `index.html`.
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
    let root = Arc::new(web_root.to_path_buf());
    Router::new()
        .fallback_service(serve_dir)
        .layer(middleware::from_fn(cache_headers))
        .layer(middleware::from_fn_with_state(root, missing_files))
}

/// 404 for [`names_a_missing_file`] paths: a deploy must never let browsers and CDNs cache the
/// app's HTML under a script's name for a year. A path whose percent-escapes are not UTF-8 is a
/// JSON 400, like every other error.
async fn missing_files(State(root): State<Arc<PathBuf>>, request: Request, next: Next) -> Response {
    if String::from_utf8(percent_decoded(request.uri().path())).is_err() {
        return AppError::BadRequest("the path is not UTF-8".into()).into_response();
    }
    if names_a_missing_file(&root, request.uri().path()) {
        let mut response = AppError::NotFound("no such file".into()).into_response();
        response
            .headers_mut()
            .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
        return response;
    }
    next.run(request).await
}

/// The bytes `path` stands for, its `%XX` escapes decoded (a malformed escape stays as written).
fn percent_decoded(path: &str) -> Vec<u8> {
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (b, hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            _ => {
                out.push(b);
                i += 1;
            }
        }
    }
    out
}

/// Whether `path` asks for a file that `root` does not hold, or tries to leave `root`. A path
/// with an empty segment (`//assets`) counts as leaving: a redirect to it would read as another
/// host.
fn names_a_missing_file(root: &Path, path: &str) -> bool {
    if path.starts_with("//") || path.contains("/./") {
        return true;
    }
    let segments: Vec<&str> = path.split('/').filter(|s| !s.is_empty()).collect();
    let traversal = segments.iter().any(|s| {
        let lower = s.to_ascii_lowercase();
        *s == ".." || lower.contains("%2e%2e") || lower.contains("%2f") || s.contains('\\')
    });
    if traversal {
        return true;
    }
    let Some(last) = segments.last() else {
        return false;
    };
    let names_a_file = is_content_hashed(path) || last.contains('.');
    names_a_file && !root.join(segments.join("/")).is_file()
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
