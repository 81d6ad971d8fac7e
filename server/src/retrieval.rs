//! Retrieval data: `GET /api/retrieval/{category}` and `GET /api/retrieval/class/{class}` serve
//! the part of the contact-map database (`assets/retrieval/contact_maps.idcm` under the web root)
//! that a client needs for one object, so that the browser fetches only that
//! ([`ContactMapDb::subset_for`]): the category's records, or, for a category with none and for
//! custom objects, the records of every category of the class. The answer is the database's own
//! binary format; a category or class with no records answers an empty database.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use axum::extract::{Path as UrlPath, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use interdreamer_core::object::{ObjectClass, by_id};
use interdreamer_core::retrieval::ContactMapDb;

use crate::{AppError, AppState};

/// The database's path under the web root.
pub const DB_PATH: &str = "assets/retrieval/contact_maps.idcm";

/// The database, read on first use.
#[derive(Default)]
pub struct RetrievalData {
    db: OnceLock<Arc<ContactMapDb>>,
}

impl RetrievalData {
    async fn get(&self, web_root: &std::path::Path) -> Result<Arc<ContactMapDb>, AppError> {
        if let Some(db) = self.db.get() {
            return Ok(db.clone());
        }
        let path: PathBuf = web_root.join(DB_PATH);
        let bytes = tokio::fs::read(&path).await.map_err(|e| {
            tracing::warn!(path = %path.display(), error = %e, "contact maps missing");
            AppError::Unavailable("the contact maps are not installed on this server".into())
        })?;
        let db = ContactMapDb::decode(&bytes)
            .map_err(|e| AppError::Internal(anyhow::anyhow!("{}: {e}", path.display())))?;
        Ok(self.db.get_or_init(|| Arc::new(db)).clone())
    }
}

fn binary(db: &ContactMapDb) -> Result<Response, AppError> {
    let bytes = db
        .encode()
        .map_err(|e| AppError::Internal(anyhow::anyhow!("{e}")))?;
    let mut response = bytes.into_response();
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/octet-stream"),
    );
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    Ok(response)
}

/// `GET /api/retrieval/{category}`.
pub async fn for_category(
    State(state): State<AppState>,
    UrlPath(category): UrlPath<String>,
) -> Result<Response, AppError> {
    let entry = by_id(&category)
        .ok_or_else(|| AppError::NotFound(format!("unknown object category `{category}`")))?;
    let db = state.retrieval().get(state.web_root()).await?;
    binary(&db.subset_for(Some(entry.id), entry.class))
}

/// `GET /api/retrieval/class/{class}` (custom objects).
pub async fn for_class(
    State(state): State<AppState>,
    UrlPath(class): UrlPath<String>,
) -> Result<Response, AppError> {
    let class: ObjectClass = serde_json::from_value(serde_json::Value::String(class.clone()))
        .map_err(|_| AppError::NotFound(format!("unknown object class `{class}`")))?;
    let db = state.retrieval().get(state.web_root()).await?;
    binary(&db.subset_for(None, class))
}
