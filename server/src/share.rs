//! The share store: sequences saved by users, in SQLite, under random ids.
//!
//! Writes are one transaction each, with `synchronous = FULL` in WAL mode, so a share whose id was
//! returned survives a crash or `kill -9` right after. Ids are 128 random bits from the operating
//! system, written as 26 base-32 characters: not guessable by counting. Documents are validated
//! as [`Sequence`]s before they are stored, and stored byte for byte.
//!
//! Reads are served from memory: shares never change, so each one read or written is kept (up to
//! [`CACHE_BYTES`], oldest out first) with its gzip form, made once, which `GET` sends to clients
//! that accept gzip (every browser). A hot share costs no database read and no compression.

use std::collections::{HashMap, VecDeque};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path as UrlPath, State};
use axum::http::{HeaderMap, StatusCode};
use interdreamer_core::sequence::Sequence;
use rusqlite::{Connection, OptionalExtension, params};
use serde::Serialize;

use crate::{AppError, AppState};

/// The largest sequence `POST /api/share` accepts, in bytes.
pub const MAX_SHARE_BYTES: usize = 1 << 20;
/// How many bytes of shares (plain and gzip) the read cache keeps.
pub const CACHE_BYTES: usize = 64 << 20;
/// Characters in a share id.
pub const ID_CHARS: usize = 26;
const ALPHABET: &[u8; 32] = b"abcdefghijkmnpqrstuvwxyz23456789";

/// Errors of the store.
#[derive(Debug, thiserror::Error)]
pub enum ShareError {
    #[error("share database: {0}")]
    Db(#[from] rusqlite::Error),
    #[error("cannot create {path}: {source}")]
    Dir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("no randomness from the operating system: {0}")]
    Random(String),
    /// The quota of [`SharePolicy::share_quota`] is reached.
    #[error("the share store is full ({0} shares)")]
    Full(u64),
    #[error("the share store is unavailable (a writer panicked)")]
    Poisoned,
}

/// How long shares are kept and how many may be stored: the flags of `interdreamer serve`. Both
/// are off by default, since nothing a user shared should be lost unless the operator decides.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct SharePolicy {
    /// Delete shares older than this many days (checked at start and every hour; 0: keep all).
    #[arg(long, env = "INTERDREAMER_SHARE_MAX_AGE_DAYS", default_value_t = 0)]
    pub share_max_age_days: u32,
    /// The most shares stored at once; past it new shares get 507 (0: no quota).
    #[arg(long, env = "INTERDREAMER_SHARE_QUOTA", default_value_t = 0)]
    pub share_quota: u64,
}

/// How many read-only connections serve uncached reads, and so how many such reads run at once
/// (the rest wait their turn as tasks, not as threads).
pub const READ_CONNECTIONS: usize = 4;

/// The store (cheap to clone; used from blocking tasks): one writing connection, and
/// [`READ_CONNECTIONS`] read-only ones, so that reads never queue behind a write waiting for the
/// database's lock (WAL readers see the last commit while a writer works).
#[derive(Clone)]
pub struct ShareStore {
    conn: Arc<Mutex<Connection>>,
    readers: Arc<Vec<Mutex<Connection>>>,
    next_reader: Arc<std::sync::atomic::AtomicUsize>,
    /// One permit per read connection, taken before a read goes to a blocking thread.
    pub(crate) read_slots: Arc<tokio::sync::Semaphore>,
    cache: Arc<Mutex<ReadCache>>,
    policy: SharePolicy,
}

/// A stored document as it is sent: the bytes, and their gzip form.
#[derive(Debug, Clone)]
pub struct SharedDocument {
    pub json: Bytes,
    pub gzip: Bytes,
}

impl SharedDocument {
    fn new(json: &str) -> Self {
        let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        // Writing to a Vec cannot fail; if it somehow did, the plain form is sent instead.
        let gzip = encoder
            .write_all(json.as_bytes())
            .and_then(|()| encoder.finish())
            .map(Bytes::from)
            .unwrap_or_default();
        Self {
            json: Bytes::copy_from_slice(json.as_bytes()),
            gzip,
        }
    }

    fn size(&self) -> usize {
        self.json.len() + self.gzip.len()
    }
}

/// Shares by id, oldest first out past [`CACHE_BYTES`].
#[derive(Default)]
struct ReadCache {
    by_id: HashMap<String, SharedDocument>,
    order: VecDeque<String>,
    bytes: usize,
}

impl ReadCache {
    fn insert(&mut self, id: &str, document: SharedDocument) {
        if self.by_id.contains_key(id) || document.size() > CACHE_BYTES {
            return;
        }
        self.bytes += document.size();
        self.by_id.insert(id.to_string(), document);
        self.order.push_back(id.to_string());
        while self.bytes > CACHE_BYTES {
            let Some(oldest) = self.order.pop_front() else {
                break;
            };
            if let Some(gone) = self.by_id.remove(&oldest) {
                self.bytes -= gone.size();
            }
        }
    }
}

/// A database location from `--database-url`: `sqlite://PATH`, `sqlite:PATH` or a plain path.
pub fn database_path(url: &str) -> PathBuf {
    let path = url
        .strip_prefix("sqlite://")
        .or_else(|| url.strip_prefix("sqlite:"))
        .unwrap_or(url);
    PathBuf::from(path)
}

/// A new random share id.
pub fn new_id() -> Result<String, ShareError> {
    let mut bytes = [0u8; 17];
    getrandom::fill(&mut bytes).map_err(|e| ShareError::Random(e.to_string()))?;
    // 26 characters of 5 bits = 130 bits drawn; all of them random.
    let mut bits: u128 = u128::from_le_bytes(bytes[..16].try_into().unwrap_or([0; 16]));
    let extra = bytes[16];
    let mut id = String::with_capacity(ID_CHARS);
    for i in 0..ID_CHARS {
        let v = if i < 25 {
            let v = (bits & 31) as usize;
            bits >>= 5;
            v
        } else {
            (bits as usize | ((extra as usize) << 3)) & 31
        };
        id.push(ALPHABET[v] as char);
    }
    Ok(id)
}

/// Whether `id` looks like one of ours (checked before touching the database).
pub fn is_valid_id(id: &str) -> bool {
    id.len() == ID_CHARS && id.bytes().all(|b| ALPHABET.contains(&b))
}

impl ShareStore {
    /// Opens (creating on first use) the database at `path`, and its folder.
    pub fn open(path: &Path) -> Result<Self, ShareError> {
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).map_err(|source| ShareError::Dir {
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let conn = Connection::open(path)?;
        conn.pragma_update(None, "journal_mode", "WAL")?;
        conn.pragma_update(None, "synchronous", "FULL")?;
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        conn.execute_batch(
            "CREATE TABLE IF NOT EXISTS shares (
                 id TEXT PRIMARY KEY NOT NULL,
                 created_unix_s INTEGER NOT NULL,
                 sequence TEXT NOT NULL
             ) STRICT;",
        )?;
        let readers = (0..READ_CONNECTIONS)
            .map(|_| {
                let reader = Connection::open_with_flags(
                    path,
                    rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY
                        | rusqlite::OpenFlags::SQLITE_OPEN_NO_MUTEX,
                )?;
                reader.busy_timeout(std::time::Duration::from_secs(5))?;
                Ok(Mutex::new(reader))
            })
            .collect::<Result<Vec<_>, ShareError>>()?;
        Ok(Self {
            conn: Arc::new(Mutex::new(conn)),
            readers: Arc::new(readers),
            next_reader: Arc::default(),
            read_slots: Arc::new(tokio::sync::Semaphore::new(READ_CONNECTIONS)),
            cache: Arc::default(),
            policy: SharePolicy::default(),
        })
    }

    /// This store under `policy`.
    pub fn with_policy(mut self, policy: SharePolicy) -> Self {
        self.policy = policy;
        self
    }

    /// How many shares are stored.
    pub fn count(&self) -> Result<u64, ShareError> {
        let conn = self.conn.lock().map_err(|_| ShareError::Poisoned)?;
        let n: i64 = conn.query_row("SELECT count(*) FROM shares", [], |r| r.get(0))?;
        Ok(u64::try_from(n).unwrap_or(0))
    }

    /// Deletes the shares the policy's age limit has passed at `now_unix_s`; how many went.
    pub fn expire(&self, now_unix_s: i64) -> Result<usize, ShareError> {
        if self.policy.share_max_age_days == 0 {
            return Ok(0);
        }
        let oldest = now_unix_s - i64::from(self.policy.share_max_age_days) * 86_400;
        let conn = self.conn.lock().map_err(|_| ShareError::Poisoned)?;
        let gone = conn.execute(
            "DELETE FROM shares WHERE created_unix_s < ?1",
            params![oldest],
        )?;
        drop(conn);
        if gone > 0
            && let Ok(mut cache) = self.cache.lock()
        {
            *cache = ReadCache::default();
        }
        Ok(gone)
    }

    /// Stores a document (already validated) and returns its new id once it is durable.
    pub fn insert(&self, json: &str) -> Result<String, ShareError> {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs() as i64);
        let mut conn = self.conn.lock().map_err(|_| ShareError::Poisoned)?;
        if self.policy.share_quota > 0 {
            let n: i64 = conn.query_row("SELECT count(*) FROM shares", [], |r| r.get(0))?;
            if u64::try_from(n).unwrap_or(0) >= self.policy.share_quota {
                return Err(ShareError::Full(self.policy.share_quota));
            }
        }
        loop {
            let id = new_id()?;
            let tx = conn.transaction()?;
            let inserted = tx.execute(
                "INSERT OR IGNORE INTO shares (id, created_unix_s, sequence) VALUES (?1, ?2, ?3)",
                params![id, now, json],
            )?;
            tx.commit()?;
            if inserted == 1 {
                drop(conn);
                if let Ok(mut cache) = self.cache.lock() {
                    cache.insert(&id, SharedDocument::new(json));
                }
                return Ok(id);
            }
            // A collision of 128 random bits: draw again.
        }
    }

    /// The document stored under `id`, as it is sent (from the read cache, or read and cached).
    pub fn document(&self, id: &str) -> Result<Option<SharedDocument>, ShareError> {
        if let Some(hit) = self
            .cache
            .lock()
            .ok()
            .and_then(|c| c.by_id.get(id).cloned())
        {
            return Ok(Some(hit));
        }
        let Some(json) = self.get(id)? else {
            return Ok(None);
        };
        let document = SharedDocument::new(&json);
        if let Ok(mut cache) = self.cache.lock() {
            cache.insert(id, document.clone());
        }
        Ok(Some(document))
    }

    /// The document stored under `id`, read from the database by a free read connection.
    pub fn get(&self, id: &str) -> Result<Option<String>, ShareError> {
        use std::sync::atomic::Ordering;
        let n = self.readers.len();
        let start = self.next_reader.fetch_add(1, Ordering::Relaxed);
        let free = (0..n).find_map(|k| self.readers.get((start + k) % n)?.try_lock().ok());
        let conn = match free {
            Some(conn) => conn,
            None => self
                .readers
                .get(start % n.max(1))
                .ok_or(ShareError::Poisoned)?
                .lock()
                .map_err(|_| ShareError::Poisoned)?,
        };
        Ok(conn
            .query_row(
                "SELECT sequence FROM shares WHERE id = ?1",
                params![id],
                |r| r.get::<_, String>(0),
            )
            .optional()?)
    }
}

impl From<ShareError> for AppError {
    fn from(e: ShareError) -> Self {
        if let ShareError::Full(_) = e {
            return AppError::InsufficientStorage(e.to_string());
        }
        crate::metrics::METRICS.share_store_error();
        AppError::Internal(anyhow::Error::new(e))
    }
}

#[derive(Serialize)]
pub struct Created {
    pub id: String,
    /// Where the app opens it.
    pub url: String,
}

fn store(state: &AppState) -> Result<ShareStore, AppError> {
    state
        .share_store()
        .cloned()
        .ok_or_else(|| AppError::NotFound("sharing is not configured on this server".into()))
}

/// Refuses a share another site's page could make from its visitors' browsers: the body must be
/// declared JSON (a cross-site form can only send form types and `text/plain`; a cross-site
/// `fetch` with JSON needs a CORS preflight this server never grants), and an `Origin`, when the
/// browser sends one, must be this server's own host.
pub fn check_same_site(headers: &HeaderMap) -> Result<(), AppError> {
    let content_type = headers
        .get(axum::http::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default();
    let essence = content_type.split(';').next().unwrap_or_default().trim();
    if !essence.eq_ignore_ascii_case("application/json") {
        return Err(AppError::UnsupportedMediaType(
            "a share is sent as Content-Type: application/json".into(),
        ));
    }
    if let Some(origin) = headers
        .get(axum::http::header::ORIGIN)
        .and_then(|v| v.to_str().ok())
    {
        let host = headers
            .get(axum::http::header::HOST)
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default();
        let origin_host = origin.split_once("://").map_or("", |(_, h)| h);
        if host.is_empty() || !origin_host.eq_ignore_ascii_case(host) {
            return Err(AppError::Forbidden(
                "shares are made from this site's own page".into(),
            ));
        }
    }
    Ok(())
}

/// `POST /api/share`: validates and stores a sequence; `201 {"id", "url"}`.
pub async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, axum::extract::rejection::BytesRejection>,
) -> Result<(StatusCode, Json<Created>), AppError> {
    check_same_site(&headers)?;
    let body = body.map_err(|r| {
        if r.status() == StatusCode::PAYLOAD_TOO_LARGE {
            AppError::PayloadTooLarge {
                limit_bytes: MAX_SHARE_BYTES,
            }
        } else {
            AppError::BadRequest(format!("cannot read the body: {}", r.body_text()))
        }
    })?;
    if body.len() > MAX_SHARE_BYTES {
        return Err(AppError::PayloadTooLarge {
            limit_bytes: MAX_SHARE_BYTES,
        });
    }
    let text = std::str::from_utf8(&body)
        .map_err(|_| AppError::BadRequest("the sequence is not UTF-8 text".into()))?;
    Sequence::from_json(text).map_err(|e| AppError::BadRequest(e.to_string()))?;
    let store = store(&state)?;
    let json = text.to_string();
    let id = tokio::task::spawn_blocking(move || store.insert(&json))
        .await
        .map_err(|e| AppError::Internal(anyhow::anyhow!("share writer: {e}")))??;
    let url = format!("/s/{id}");
    Ok((StatusCode::CREATED, Json(Created { id, url })))
}

/// Whether an `Accept-Encoding` value allows gzip (`gzip`, not `gzip;q=0`).
pub fn accepts_gzip(accept_encoding: &str) -> bool {
    accept_encoding.split(',').any(|item| {
        let mut parts = item.split(';');
        let name = parts.next().unwrap_or_default().trim();
        let refused = parts.any(|p| {
            p.trim()
                .strip_prefix("q=")
                .and_then(|q| q.trim().parse::<f32>().ok())
                .is_some_and(|q| q <= 0.0)
        });
        (name.eq_ignore_ascii_case("gzip") || name == "*") && !refused
    })
}

/// `GET /api/share/{id}`: the stored sequence, byte for byte (gzip-encoded for clients that
/// accept it).
pub async fn fetch(
    State(state): State<AppState>,
    UrlPath(id): UrlPath<String>,
    headers: axum::http::HeaderMap,
) -> Result<axum::response::Response, AppError> {
    use axum::http::header;
    use axum::response::IntoResponse;
    if !is_valid_id(&id) {
        return Err(AppError::NotFound("no such share".into()));
    }
    let store = store(&state)?;
    let found = match store
        .cache
        .lock()
        .ok()
        .and_then(|c| c.by_id.get(&id).cloned())
    {
        Some(hit) => Some(hit),
        None => {
            // At most one blocking read per read connection; the rest wait here as tasks.
            let slot = store
                .read_slots
                .clone()
                .acquire_owned()
                .await
                .map_err(|e| AppError::Internal(anyhow::anyhow!("share reader: {e}")))?;
            tokio::task::spawn_blocking(move || {
                let found = store.document(&id);
                drop(slot);
                found
            })
            .await
            .map_err(|e| AppError::Internal(anyhow::anyhow!("share reader: {e}")))??
        }
    };
    let Some(document) = found else {
        return Err(AppError::NotFound("no such share".into()));
    };
    let gzip = headers
        .get(header::ACCEPT_ENCODING)
        .and_then(|v| v.to_str().ok())
        .is_some_and(accepts_gzip)
        && !document.gzip.is_empty();
    let vary = (header::VARY, "accept-encoding");
    let json = (header::CONTENT_TYPE, "application/json");
    Ok(if gzip {
        (
            [json, vary, (header::CONTENT_ENCODING, "gzip")],
            document.gzip,
        )
            .into_response()
    } else {
        ([json, vary], document.json).into_response()
    })
}
