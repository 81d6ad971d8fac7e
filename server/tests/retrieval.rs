//! `GET /api/retrieval/{category}` and `/api/retrieval/class/{class}`: the part of the committed
//! contact-map database one object needs, in the database's own format.

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use interdreamer_core::object::ObjectClass;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_server::{AppState, app};
use tower::ServiceExt;

const COMMITTED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/retrieval/contact_maps.idcm"
);

/// A web root holding the committed database, as `cargo xtask build-web` lays it out.
fn web_root(with_db: bool) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("index.html"), "<!doctype html>").unwrap();
    if with_db {
        let target = dir.path().join("assets/retrieval");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::copy(COMMITTED, target.join("contact_maps.idcm")).unwrap();
    }
    dir
}

async fn get(state: &AppState, uri: &str) -> (StatusCode, Option<String>, Vec<u8>) {
    let request = Request::get(uri).body(Body::empty()).unwrap();
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status();
    let content_type = response
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(str::to_string);
    let body = response.into_body().collect().await.unwrap().to_bytes();
    (status, content_type, body.to_vec())
}

#[tokio::test]
async fn a_category_gets_its_own_records_and_an_unseen_one_its_class() {
    let root = web_root(true);
    let state = AppState::new(root.path());
    let whole = ContactMapDb::decode(&std::fs::read(COMMITTED).unwrap()).unwrap();

    let (status, content_type, body) = get(&state, "/api/retrieval/boxsmall").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(content_type.as_deref(), Some("application/octet-stream"));
    let db = ContactMapDb::decode(&body).expect("the answer is a database");
    assert_eq!(db.categories.len(), 1);
    assert_eq!(db.categories[0], *whole.category("boxsmall").unwrap());
    assert!(body.len() < std::fs::metadata(COMMITTED).unwrap().len() as usize / 5);

    // boxmedium has no records of its own (held out of training): every two-handed category's.
    assert!(whole.category("boxmedium").is_none());
    let (status, _, body) = get(&state, "/api/retrieval/boxmedium").await;
    assert_eq!(status, StatusCode::OK);
    let db = ContactMapDb::decode(&body).unwrap();
    assert!(db.categories.len() >= 2);
    assert!(
        db.categories
            .iter()
            .all(|c| c.class == ObjectClass::TwoHanded && !c.records.is_empty())
    );

    // Custom objects ask by class.
    let (status, _, body) = get(&state, "/api/retrieval/class/sittable").await;
    assert_eq!(status, StatusCode::OK);
    let db = ContactMapDb::decode(&body).unwrap();
    assert!(!db.categories.is_empty());
    assert!(
        db.categories
            .iter()
            .all(|c| c.class == ObjectClass::Sittable)
    );
}

#[tokio::test]
async fn unknown_names_and_a_missing_database_are_clear_json_errors() {
    let root = web_root(true);
    let state = AppState::new(root.path());
    for uri in [
        "/api/retrieval/no-such-thing",
        "/api/retrieval/class/flying",
        "/api/retrieval/..%2F..%2Fetc%2Fpasswd",
    ] {
        let (status, content_type, body) = get(&state, uri).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{uri}");
        assert_eq!(content_type.as_deref(), Some("application/json"), "{uri}");
        let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert!(
            v["error"]["message"].as_str().unwrap().contains("unknown"),
            "{v}"
        );
    }
    let empty = web_root(false);
    let state = AppState::new(empty.path());
    let (status, _, body) = get(&state, "/api/retrieval/boxsmall").await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    let v: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert!(
        v["error"]["message"]
            .as_str()
            .unwrap()
            .contains("contact maps")
    );
}
