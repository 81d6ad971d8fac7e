//! Every input limit of the API, over the limit: a clear 4xx JSON error (`error.code`,
//! `error.message`), never a panic, a hang or a 5xx.

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use interdreamer_core::plan::MAX_TEXT_CHARS;
use interdreamer_server::planning::Planner;
use interdreamer_server::share::{MAX_SHARE_BYTES, ShareStore};
use interdreamer_server::{AppState, MAX_PLAN_REQUEST_BYTES, app};
use tower::ServiceExt;

fn state(dir: &std::path::Path) -> AppState {
    std::fs::write(dir.join("index.html"), "<!doctype html>").unwrap();
    let store = ShareStore::open(&dir.join("shares.db")).unwrap();
    AppState::with_all(dir, Planner::builtin_only(), None, Some(store))
}

async fn post(
    state: &AppState,
    uri: &str,
    body: impl Into<Body>,
) -> (StatusCode, serde_json::Value) {
    let request = Request::post(uri)
        .header(header::CONTENT_TYPE, "application/json")
        .body(body.into())
        .unwrap();
    let response = app(state.clone()).oneshot(request).await.unwrap();
    let status = response.status();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    let json = serde_json::from_slice(&bytes)
        .unwrap_or_else(|_| panic!("{uri}: not JSON: {}", String::from_utf8_lossy(&bytes)));
    (status, json)
}

/// A JSON value nested `depth` arrays deep.
fn nested(depth: usize) -> String {
    format!("{}{}", "[".repeat(depth), "]".repeat(depth))
}

#[tokio::test]
async fn the_longest_text_fits_the_body_limit_however_it_is_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let start = "a person kicks the ball ";
    let emoji = MAX_TEXT_CHARS - start.chars().count();
    // Each emoji as a JSON-escaped surrogate pair: 12 bytes for one character.
    let body = format!(r#"{{"text":"{start}{}"}}"#, r"\ud83d\ude00".repeat(emoji));
    assert!(body.len() > 16 * 1024, "{} bytes", body.len());
    let text: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(
        text["text"].as_str().unwrap().chars().count(),
        MAX_TEXT_CHARS
    );
    let (status, json) = post(&state(dir.path()), "/api/plan", body).await;
    assert_eq!(status, StatusCode::OK, "{json}");
}

#[tokio::test]
async fn each_over_limit_input_gets_a_clear_4xx_json_error() {
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    let long_text = "a person kicks the ball ".repeat(MAX_TEXT_CHARS / 20);
    assert!(long_text.chars().count() > MAX_TEXT_CHARS);
    let cases: Vec<(&str, &str, Vec<u8>, StatusCode, &str)> = vec![
        (
            "plan body over its size limit",
            "/api/plan",
            format!(r#"{{"text":"{}"}}"#, "a".repeat(MAX_PLAN_REQUEST_BYTES)).into_bytes(),
            StatusCode::PAYLOAD_TOO_LARGE,
            "larger than",
        ),
        (
            "prompt over the text limit",
            "/api/plan",
            serde_json::json!({ "text": long_text })
                .to_string()
                .into_bytes(),
            StatusCode::BAD_REQUEST,
            "characters",
        ),
        (
            "plan body nested too deep",
            "/api/plan",
            format!(r#"{{"text":{}}}"#, nested(4_000)).into_bytes(),
            StatusCode::BAD_REQUEST,
            "invalid JSON",
        ),
        (
            "plan body with an unknown field",
            "/api/plan",
            br#"{"text":"a person kicks the ball","temperature":2}"#.to_vec(),
            StatusCode::BAD_REQUEST,
            "unknown field",
        ),
        (
            "share over its size limit",
            "/api/share",
            vec![b' '; MAX_SHARE_BYTES + 1],
            StatusCode::PAYLOAD_TOO_LARGE,
            "larger than",
        ),
        (
            "share nested too deep",
            "/api/share",
            format!(r#"{{"version":1,"prompt":{}}}"#, nested(200_000)).into_bytes(),
            StatusCode::BAD_REQUEST,
            "not a sequence document",
        ),
        (
            "share that is not UTF-8",
            "/api/share",
            vec![0xff, 0xfe, b'{'],
            StatusCode::BAD_REQUEST,
            "UTF-8",
        ),
    ];
    for (what, uri, body, want, says) in cases {
        let (status, json) = post(&state, uri, body).await;
        assert_eq!(status, want, "{what}: {json}");
        let message = json["error"]["message"].as_str().unwrap_or_default();
        assert!(json["error"]["code"].is_string(), "{what}: {json}");
        assert!(message.contains(says), "{what}: {message}");
    }
}

#[tokio::test]
async fn a_share_with_a_prompt_over_the_text_limit_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let state = state(dir.path());
    // A real sequence document, with its prompt made too long.
    let body = interdreamer_core::body::BodyModel::from_bytes(include_bytes!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../static/assets/body.bin"
    )))
    .unwrap();
    let rig = interdreamer_core::motion::Rig::for_body(&body).unwrap();
    let plan = interdreamer_core::plan::plan_builtin("a person kicks the ball").unwrap();
    let spec = interdreamer_core::motion::ObjectSpec::from_category(
        interdreamer_core::object::by_id(plan.object_id()).unwrap(),
    );
    let motion = interdreamer_core::motion::synthesize(&plan, &rig, &spec, 1).unwrap();
    let generator = interdreamer_core::sequence::Generator {
        name: "interdreamer".into(),
        version: "test".into(),
        object_motion: "intended".into(),
        initial_object_pose: None,
    };
    let sequence = interdreamer_core::sequence::Sequence::from_motion(
        "a person kicks the ball",
        1,
        &plan,
        &motion,
        &body.name,
        generator,
    )
    .unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&sequence.to_json()).unwrap();
    doc["prompt"] = "x".repeat(MAX_TEXT_CHARS + 1).into();
    let (status, json) = post(&state, "/api/share", doc.to_string()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{json}");
    assert!(
        json["error"]["message"]
            .as_str()
            .unwrap()
            .contains("prompt is longer than")
    );
}
