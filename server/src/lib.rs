//! The InterDreamer server: the web app, the planning proxy, retrieval data and the share store.
//!
//! [`app`] builds the whole router from an [`AppState`]; `main` only parses flags and serves it,
//! so tests drive the real router with `tower::ServiceExt::oneshot`.

pub mod config;
pub mod error;
pub mod web;

use std::path::PathBuf;
use std::sync::Arc;

use axum::extract::State;
use axum::routing::get;
use axum::{Json, Router, middleware};
use serde::Serialize;
use tower_http::trace::TraceLayer;

pub use error::AppError;

/// Everything the handlers share.
#[derive(Clone)]
pub struct AppState {
    inner: Arc<StateInner>,
}

struct StateInner {
    web_root: PathBuf,
}

impl AppState {
    /// State serving the web app from `web_root`.
    pub fn new(web_root: impl Into<PathBuf>) -> Self {
        Self {
            inner: Arc::new(StateInner {
                web_root: web_root.into(),
            }),
        }
    }

    pub fn web_root(&self) -> &std::path::Path {
        &self.inner.web_root
    }
}

#[derive(Serialize)]
struct Health {
    status: &'static str,
    version: &'static str,
}

async fn healthz(State(_state): State<AppState>) -> Json<Health> {
    Json(Health {
        status: "ok",
        version: env!("CARGO_PKG_VERSION"),
    })
}

async fn api_not_found() -> AppError {
    AppError::NotFound("no such API route".into())
}

/// The API under `/api`. Unknown API routes answer 404 in JSON, never the HTML app.
fn api_routes() -> Router<AppState> {
    Router::new().fallback(api_not_found)
}

/// The whole application router.
pub fn app(state: AppState) -> Router {
    let static_files = web::static_files(state.web_root());
    Router::new()
        .route("/healthz", get(healthz))
        .nest("/api", api_routes())
        .with_state(state)
        .fallback_service(static_files)
        .layer(middleware::from_fn(web::security_headers))
        .layer(TraceLayer::new_for_http())
}
