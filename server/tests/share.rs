//! The share store and its routes: validated sequences stored under random ids, fetched back
//! byte for byte, size limits, persistence across reopening, and concurrent writers.

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use interdreamer_core::body::BodyModel;
use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
use interdreamer_core::object::by_id;
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::sequence::{Generator, Sequence};
use interdreamer_server::planning::Planner;
use interdreamer_server::share::{self, ID_CHARS, MAX_SHARE_BYTES, ShareStore};
use interdreamer_server::{AppState, app};
use tower::ServiceExt;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn sequence_json(prompt: &str, seed: u64) -> String {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let rig = Rig::for_body(&body).unwrap();
    let plan = plan_builtin(prompt).unwrap();
    let spec = ObjectSpec::from_category(by_id(plan.object_id()).unwrap());
    let motion = synthesize(&plan, &rig, &spec, seed).unwrap();
    let generator = Generator {
        name: "interdreamer".into(),
        version: "test".into(),
        object_motion: "intended".into(),
        initial_object_pose: None,
    };
    Sequence::from_motion(prompt, seed, &plan, &motion, &body.name, generator)
        .unwrap()
        .to_json()
}

fn state(dir: &std::path::Path) -> AppState {
    std::fs::write(
        dir.join("index.html"),
        "<!doctype html><title>InterDreamer</title>",
    )
    .unwrap();
    let store = ShareStore::open(&dir.join("data/shares.db")).unwrap();
    AppState::with_all(dir, Planner::builtin_only(), None, Some(store))
}

async fn send(state: &AppState, request: Request<Body>) -> (StatusCode, Vec<u8>) {
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status();
    (
        status,
        response
            .into_body()
            .collect()
            .await
            .unwrap()
            .to_bytes()
            .to_vec(),
    )
}

fn post(body: impl Into<Body>) -> Request<Body> {
    Request::post("/api/share")
        .header(header::CONTENT_TYPE, "application/json")
        .body(body.into())
        .unwrap()
}

fn get(uri: &str) -> Request<Body> {
    Request::get(uri).body(Body::empty()).unwrap()
}

#[tokio::test]
async fn a_shared_sequence_comes_back_byte_for_byte_under_a_random_id() {
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    let json = sequence_json("a person walks forward 2 meters and sits on the chair", 1);
    let (status, body) = send(&state, post(json.clone())).await;
    assert_eq!(
        status,
        StatusCode::CREATED,
        "{}",
        String::from_utf8_lossy(&body)
    );
    let created: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let id = created["id"].as_str().unwrap().to_string();
    assert_eq!(id.len(), ID_CHARS);
    assert!(share::is_valid_id(&id));
    assert_eq!(created["url"], format!("/s/{id}"));
    let (status, back) = send(&state, get(&format!("/api/share/{id}"))).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(back, json.as_bytes());
    // The same document shared twice gets two different ids.
    let (_, again) = send(&state, post(json.clone())).await;
    let again: serde_json::Value = serde_json::from_slice(&again).unwrap();
    assert_ne!(again["id"], created["id"]);
    // The app page opens for the share link.
    let (status, page) = send(&state, get(&format!("/s/{id}"))).await;
    assert_eq!(status, StatusCode::OK);
    assert!(String::from_utf8_lossy(&page).contains("InterDreamer"));
}

#[tokio::test]
async fn bad_shares_get_clear_json_errors() {
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    let check = |status: StatusCode, body: &[u8], want: StatusCode| {
        assert_eq!(status, want, "{}", String::from_utf8_lossy(body));
        let v: serde_json::Value = serde_json::from_slice(body).expect("a JSON error");
        assert!(v["error"]["message"].is_string());
    };
    let (s, b) = send(&state, post("not json")).await;
    check(s, &b, StatusCode::BAD_REQUEST);
    let (s, b) = send(&state, post(r#"{"version":1}"#)).await;
    check(s, &b, StatusCode::BAD_REQUEST);
    let mut wrong: serde_json::Value =
        serde_json::from_str(&sequence_json("a person kicks the ball", 2)).unwrap();
    wrong["human"][0]["rotations"][0] = serde_json::json!([0.0, 0.0, 0.0, 3.0]);
    let (s, b) = send(&state, post(wrong.to_string())).await;
    check(s, &b, StatusCode::BAD_REQUEST);
    let (s, b) = send(&state, post(vec![b' '; MAX_SHARE_BYTES + 1])).await;
    check(s, &b, StatusCode::PAYLOAD_TOO_LARGE);
    for uri in [
        "/api/share/abc",
        "/api/share/aaaaaaaaaaaaaaaaaaaaaaaaaa",
        "/api/share/..%2F..%2Fetc%2Fpasswd",
    ] {
        let (s, b) = send(&state, get(uri)).await;
        check(s, &b, StatusCode::NOT_FOUND);
    }
    // Without a store the routes say so.
    let bare = AppState::new(dir.path());
    let (s, b) = send(&bare, post(sequence_json("a person kicks the ball", 2))).await;
    check(s, &b, StatusCode::NOT_FOUND);
}

#[test]
fn shares_survive_reopening_and_concurrent_writers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nested/dir/shares.db");
    let json = sequence_json(
        "a person picks up the small box and carries it to the left",
        3,
    );
    let mut ids = Vec::new();
    {
        let store = ShareStore::open(&path).unwrap();
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..6)
                .map(|_| {
                    let store = store.clone();
                    let json = &json;
                    scope.spawn(move || {
                        (0..10)
                            .map(|_| store.insert(json).unwrap())
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for h in handles {
                ids.extend(h.join().unwrap());
            }
        });
    }
    assert_eq!(ids.len(), 60);
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), 60, "ids repeat");
    let reopened = ShareStore::open(&path).unwrap();
    for id in &ids {
        assert_eq!(reopened.get(id).unwrap().as_deref(), Some(json.as_str()));
    }
    assert_eq!(reopened.get("zzzzzzzzzzzzzzzzzzzzzzzzzz").unwrap(), None);
    assert_eq!(
        share::database_path("sqlite://data/x.db"),
        std::path::PathBuf::from("data/x.db")
    );
    assert_eq!(
        share::database_path("/tmp/y.db"),
        std::path::PathBuf::from("/tmp/y.db")
    );
}

#[tokio::test]
async fn a_share_is_sent_gzip_encoded_to_clients_that_accept_it_and_decodes_to_the_same_bytes() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    let json = sequence_json(
        "a person picks up the small box with both hands and carries it to the left",
        3,
    );
    let (status, body) = send(&state, post(json.clone())).await;
    assert_eq!(status, StatusCode::CREATED);
    let id = serde_json::from_slice::<serde_json::Value>(&body).unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    // From a fresh store too (the read cache empty), so both paths are covered.
    let reopened = AppState::with_all(
        dir.path(),
        Planner::builtin_only(),
        None,
        Some(ShareStore::open(&dir.path().join("data/shares.db")).unwrap()),
    );
    for state in [&state, &reopened] {
        for _ in 0..2 {
            let request = Request::get(format!("/api/share/{id}"))
                .header(header::ACCEPT_ENCODING, "br;q=1, gzip;q=0.8")
                .body(Body::empty())
                .unwrap();
            let response = app(state.clone()).oneshot(request).await.unwrap();
            assert_eq!(response.status(), StatusCode::OK);
            assert_eq!(response.headers()[header::CONTENT_ENCODING], "gzip");
            assert_eq!(response.headers()[header::VARY], "accept-encoding");
            let gz = response.into_body().collect().await.unwrap().to_bytes();
            assert!(gz.len() * 3 < json.len(), "{} of {}", gz.len(), json.len());
            let mut plain = String::new();
            flate2::read::GzDecoder::new(&gz[..])
                .read_to_string(&mut plain)
                .unwrap();
            assert_eq!(plain, json);
        }
        // No gzip asked for (or refused with q=0): the bytes as stored.
        for accept in [None, Some("gzip;q=0, identity")] {
            let mut request = Request::get(format!("/api/share/{id}"));
            if let Some(accept) = accept {
                request = request.header(header::ACCEPT_ENCODING, accept);
            }
            let response = app(state.clone())
                .oneshot(request.body(Body::empty()).unwrap())
                .await
                .unwrap();
            assert!(response.headers().get(header::CONTENT_ENCODING).is_none());
            let bytes = response.into_body().collect().await.unwrap().to_bytes();
            assert_eq!(bytes, json.as_bytes());
        }
    }
    assert!(share::accepts_gzip("deflate, gzip"));
    assert!(share::accepts_gzip("*"));
    assert!(!share::accepts_gzip("gzip;q=0"));
    assert!(!share::accepts_gzip("br, deflate"));
}

#[tokio::test]
async fn another_sites_page_cannot_make_shares_from_its_visitors_browsers() {
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    let json = sequence_json("a person kicks the ball", 3);
    let request = |content_type: Option<&str>, origin: Option<&str>| {
        let mut r = Request::post("/api/share").header(header::HOST, "interdreamer.example");
        if let Some(t) = content_type {
            r = r.header(header::CONTENT_TYPE, t);
        }
        if let Some(o) = origin {
            r = r.header(header::ORIGIN, o);
        }
        r.body(Body::from(json.clone())).unwrap()
    };
    // What a cross-site form can send: no JSON type, so no share.
    for t in [
        None,
        Some("text/plain"),
        Some("application/x-www-form-urlencoded"),
    ] {
        let (status, body) = send(&state, request(t, None)).await;
        assert_eq!(status, StatusCode::UNSUPPORTED_MEDIA_TYPE, "{t:?}");
        let error: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(error["error"]["code"], "unsupported_media_type");
    }
    // Another site's origin is refused; the site's own page and clients without an Origin
    // (curl, the CLI) are not.
    let json_type = Some("application/json; charset=utf-8");
    let (status, _) = send(&state, request(json_type, Some("https://evil.example"))).await;
    assert_eq!(status, StatusCode::FORBIDDEN);
    for origin in [Some("https://interdreamer.example"), None] {
        let (status, body) = send(&state, request(json_type, origin)).await;
        assert_eq!(
            status,
            StatusCode::CREATED,
            "{origin:?}: {}",
            String::from_utf8_lossy(&body)
        );
    }
}

#[test]
fn reads_do_not_queue_behind_a_write_that_waits_for_the_database() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("shares.db");
    let store = ShareStore::open(&db).unwrap();
    let json = sequence_json("a person kicks the ball", 5);
    let id = store.insert(&json).unwrap();
    // Another process holds the write lock, so the next insert waits (up to the 5 s busy
    // timeout) with the writing connection.
    let other = rusqlite::Connection::open(&db).unwrap();
    other.execute_batch("BEGIN IMMEDIATE").unwrap();
    let writer = {
        let store = store.clone();
        let json = json.clone();
        std::thread::spawn(move || store.insert(&json))
    };
    std::thread::sleep(std::time::Duration::from_millis(300));
    let start = std::time::Instant::now();
    let back = store.get(&id).unwrap();
    let took = start.elapsed();
    assert_eq!(back.as_deref(), Some(json.as_str()));
    assert!(took < std::time::Duration::from_secs(1), "{took:?}");
    other.execute_batch("COMMIT").unwrap();
    assert!(writer.join().unwrap().is_ok());
}

#[tokio::test]
async fn the_quota_refuses_new_shares_with_507_and_expiry_deletes_only_old_ones() {
    use interdreamer_server::share::SharePolicy;
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("index.html"), "<!doctype html>").unwrap();
    let db = dir.path().join("shares.db");
    let policy = SharePolicy {
        share_max_age_days: 30,
        share_quota: 2,
    };
    let store = ShareStore::open(&db).unwrap().with_policy(policy);
    let state = AppState::with_all(
        dir.path(),
        Planner::builtin_only(),
        None,
        Some(store.clone()),
    );
    let json = sequence_json("a person kicks the ball", 7);
    let mut ids = Vec::new();
    for _ in 0..2 {
        let (status, body) = send(&state, post(json.clone())).await;
        assert_eq!(status, StatusCode::CREATED);
        let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
        ids.push(v["id"].as_str().unwrap().to_string());
    }
    let (status, body) = send(&state, post(json.clone())).await;
    assert_eq!(status, StatusCode::INSUFFICIENT_STORAGE);
    let error: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(error["error"]["code"], "store_full");
    // The first share is 40 days old: expiry at 30 days deletes it and keeps the other.
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs() as i64;
    rusqlite::Connection::open(&db)
        .unwrap()
        .execute(
            "UPDATE shares SET created_unix_s = ?1 WHERE id = ?2",
            rusqlite::params![now - 40 * 86_400, ids[0]],
        )
        .unwrap();
    assert_eq!(store.expire(now).unwrap(), 1);
    assert_eq!(store.count().unwrap(), 1);
    let (status, _) = send(&state, get(&format!("/api/share/{}", ids[0]))).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    let (status, _) = send(&state, get(&format!("/api/share/{}", ids[1]))).await;
    assert_eq!(status, StatusCode::OK);
    // Room again under the quota.
    let (status, _) = send(&state, post(json)).await;
    assert_eq!(status, StatusCode::CREATED);
    // Without a policy nothing expires.
    let keep = ShareStore::open(&dir.path().join("keep.db")).unwrap();
    keep.insert("{}").unwrap();
    assert_eq!(keep.expire(now + 100 * 365 * 86_400).unwrap(), 0);
}
