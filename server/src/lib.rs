//! The InterDreamer server: the web app, the planning proxy, retrieval data and the share store.
//!
//! [`app`] builds the whole router from an [`AppState`]; `main` only parses flags and serves it,
//! so tests drive the real router with `tower::ServiceExt::oneshot`.

pub mod config;
pub mod error;
pub mod listen;
pub mod meaning;
pub mod metrics;
pub mod planning;
pub mod rate_limit;
pub mod retrieval;
pub mod share;
pub mod t2m;
pub mod web;

use std::path::PathBuf;
use std::sync::Arc;

use axum::extract::State;
use axum::extract::rejection::JsonRejection;
use axum::routing::{get, post};
use axum::{Json, Router, middleware};
use interdreamer_core::plan::{Plan, PlanError};
use serde::{Deserialize, Serialize};
use tower_http::trace::TraceLayer;

pub use error::AppError;
use planning::{Planner, PlannerChoice};

/// The largest request body `/api/plan` accepts: the longest text the planner takes
/// ([`interdreamer_core::plan::MAX_TEXT_CHARS`]), every character an emoji JSON-escaped as a
/// surrogate pair (`\ud83d\ude00`, 12 bytes), fits with room for the other fields, so the body
/// limit never refuses a text the text limit allows.
pub const MAX_PLAN_REQUEST_BYTES: usize = 32 * 1024;

/// Everything the handlers share.
#[derive(Clone)]
pub struct AppState {
    inner: Arc<StateInner>,
}

struct StateInner {
    web_root: PathBuf,
    planner: Planner,
    t2m: Option<t2m::T2mService>,
    share: Option<share::ShareStore>,
    retrieval: retrieval::RetrievalData,
}

impl AppState {
    /// State serving the web app from `web_root`, with the built-in planner only.
    pub fn new(web_root: impl Into<PathBuf>) -> Self {
        Self::with_planner(web_root, Planner::builtin_only())
    }

    /// State with a configured planner (built-in, or an LLM with fallback).
    pub fn with_planner(web_root: impl Into<PathBuf>, planner: Planner) -> Self {
        Self::with_services(web_root, planner, None)
    }

    /// State with a configured planner and, optionally, a text-to-motion service.
    pub fn with_services(
        web_root: impl Into<PathBuf>,
        planner: Planner,
        t2m: Option<t2m::T2mService>,
    ) -> Self {
        Self::with_all(web_root, planner, t2m, None)
    }

    /// State with every service: planner, optional text-to-motion and optional share store.
    pub fn with_all(
        web_root: impl Into<PathBuf>,
        planner: Planner,
        t2m: Option<t2m::T2mService>,
        share: Option<share::ShareStore>,
    ) -> Self {
        Self {
            inner: Arc::new(StateInner {
                web_root: web_root.into(),
                planner,
                t2m,
                share,
                retrieval: retrieval::RetrievalData::default(),
            }),
        }
    }

    /// The share store, when one is configured.
    pub fn share_store(&self) -> Option<&share::ShareStore> {
        self.inner.share.as_ref()
    }

    /// The text-to-motion service, when one is configured.
    pub fn t2m(&self) -> Option<&t2m::T2mService> {
        self.inner.t2m.as_ref()
    }

    pub fn planner(&self) -> &Planner {
        &self.inner.planner
    }

    /// The contact maps, read from the web root on first use.
    pub fn retrieval(&self) -> &retrieval::RetrievalData {
        &self.inner.retrieval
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

async fn api_method_not_allowed() -> AppError {
    AppError::MethodNotAllowed("this API route does not take that method".into())
}

/// What the browser may know about the server: whether LLM planning and text-to-motion are
/// available. Never the LLM's URL, model or key, nor the text-to-motion URL.
#[derive(Serialize)]
struct PublicConfig {
    version: &'static str,
    llm_planner: bool,
    t2m: bool,
}

async fn public_config(State(state): State<AppState>) -> Json<PublicConfig> {
    Json(PublicConfig {
        version: env!("CARGO_PKG_VERSION"),
        llm_planner: state.planner().llm_configured(),
        t2m: state.t2m().is_some(),
    })
}

/// `POST /api/plan` body.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanRequest {
    text: String,
    #[serde(default)]
    planner: PlannerChoice,
}

impl From<PlanError> for AppError {
    fn from(e: PlanError) -> Self {
        AppError::BadRequest(e.to_string())
    }
}

fn json_rejection(rejection: JsonRejection) -> AppError {
    if rejection.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
        AppError::PayloadTooLarge {
            limit_bytes: MAX_PLAN_REQUEST_BYTES,
        }
    } else {
        AppError::BadRequest(format!("invalid JSON body: {}", rejection.body_text()))
    }
}

async fn plan_text(
    State(state): State<AppState>,
    body: Result<Json<PlanRequest>, JsonRejection>,
) -> Result<Json<Plan>, AppError> {
    let Json(request) = body.map_err(json_rejection)?;
    Ok(Json(
        state.planner().plan(&request.text, request.planner).await?,
    ))
}

/// `route` behind `limiter`'s rate limit, when there is one.
fn limited(
    route: axum::routing::MethodRouter<AppState>,
    limiter: &Option<Arc<rate_limit::RateLimiter>>,
) -> axum::routing::MethodRouter<AppState> {
    match limiter {
        Some(limiter) => route.layer(middleware::from_fn_with_state(
            limiter.clone(),
            rate_limit::limit,
        )),
        None => route,
    }
}

/// The API under `/api`. Unknown API routes answer 404 in JSON, never the HTML app.
fn api_routes(limits: &rate_limit::RateLimits) -> Router<AppState> {
    Router::new()
        .route("/config", get(public_config))
        .route(
            "/plan",
            limited(
                post(plan_text).layer(axum::extract::DefaultBodyLimit::max(MAX_PLAN_REQUEST_BYTES)),
                &limits.plan,
            ),
        )
        .route(
            "/t2m",
            post(t2m::handler).layer(axum::extract::DefaultBodyLimit::max(
                t2m::MAX_T2M_REQUEST_BYTES,
            )),
        )
        .route(
            "/share",
            limited(
                post(share::create)
                    .layer(axum::extract::DefaultBodyLimit::max(share::MAX_SHARE_BYTES)),
                &limits.share,
            ),
        )
        .route("/share/{id}", get(share::fetch))
        .route("/retrieval/class/{class}", get(retrieval::for_class))
        .route("/retrieval/{category}", get(retrieval::for_category))
        .fallback(api_not_found)
        .method_not_allowed_fallback(api_method_not_allowed)
}

/// The whole application router, without rate limits (see [`app_with_limits`]).
pub fn app(state: AppState) -> Router {
    app_with_limits(state, rate_limit::RateLimits::none())
}

/// The whole application router, with `limits` on planning and sharing. Serve it with
/// [`listen::serve`] (or `into_make_service_with_connect_info::<SocketAddr>()`) so that the limits
/// see each client.
pub fn app_with_limits(state: AppState, limits: rate_limit::RateLimits) -> Router {
    let static_files = web::static_files(state.web_root());
    Router::new()
        .route("/healthz", get(healthz))
        .route("/metrics", get(metrics::handler))
        .nest("/api", api_routes(&limits))
        .with_state(state)
        .fallback_service(static_files)
        .layer(middleware::from_fn(web::security_headers))
        .layer(middleware::from_fn(metrics::record))
        .layer(TraceLayer::new_for_http())
}
