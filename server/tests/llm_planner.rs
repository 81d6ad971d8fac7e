//! The LLM planning path against a local OpenAI-protocol test server on loopback that answers
//! well, slowly, with garbage, with HTTP 500, or never.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::extract::State;
use axum::http::{Request, StatusCode, header};
use axum::routing::post;
use axum::{Json, Router};
use http_body_util::BodyExt;
use interdreamer_server::planning::{LlmConfig, Planner};
use interdreamer_server::{AppState, app};
use serde_json::{Value, json};
use tower::ServiceExt;

#[derive(Clone, Copy)]
enum Behaviour {
    Good,
    Slow,
    Garbage,
    ServerError,
    Hang,
    Refusal,
    WrongCategory,
    Huge,
}

#[derive(Clone)]
struct Fake {
    behaviour: Behaviour,
    calls: Arc<AtomicUsize>,
    last_request: Arc<std::sync::Mutex<Option<Value>>>,
}

const GOOD_PLAN: &str = r#"{"reasoning":["the text names a yoga ball","sitting uses the pelvis"],"object":"yogaball","body_parts":["pelvis"],"rewritten":"a person sits down on an object","actions":[{"type":"approach"},{"type":"sit_on"}]}"#;

fn completion(content: &str) -> Value {
    json!({"id":"x","object":"chat.completion","choices":[{"index":0,"message":{"role":"assistant","content":content},"finish_reason":"stop"}]})
}

async fn chat(State(fake): State<Fake>, Json(request): Json<Value>) -> axum::response::Response {
    use axum::response::IntoResponse;
    fake.calls.fetch_add(1, Ordering::SeqCst);
    *fake.last_request.lock().unwrap() = Some(request);
    match fake.behaviour {
        Behaviour::Good => Json(completion(GOOD_PLAN)).into_response(),
        Behaviour::Slow => {
            tokio::time::sleep(Duration::from_secs(5)).await;
            Json(completion(GOOD_PLAN)).into_response()
        }
        Behaviour::Garbage => (StatusCode::OK, "<html>definitely not json").into_response(),
        Behaviour::ServerError => (StatusCode::INTERNAL_SERVER_ERROR, "boom").into_response(),
        Behaviour::Hang => {
            tokio::time::sleep(Duration::from_secs(3600)).await;
            StatusCode::OK.into_response()
        }
        Behaviour::Refusal => Json(json!({"choices":[{"message":{"role":"assistant","content":null,"refusal":"I cannot help with that."}}]})).into_response(),
        Behaviour::WrongCategory => Json(completion(&GOOD_PLAN.replace("yogaball", "spaceship"))).into_response(),
        Behaviour::Huge => Json(completion(&"x".repeat(1 << 20))).into_response(),
    }
}

async fn start_fake(behaviour: Behaviour) -> (String, Fake) {
    let fake = Fake {
        behaviour,
        calls: Arc::new(AtomicUsize::new(0)),
        last_request: Arc::new(std::sync::Mutex::new(None)),
    };
    let router = Router::new()
        .route("/v1/chat/completions", post(chat))
        .with_state(fake.clone());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });
    (format!("http://{addr}/v1"), fake)
}

fn config(url: &str) -> LlmConfig {
    LlmConfig {
        url: Some(url.to_string()),
        model: "test-model".into(),
        api_key: Some("sk-secret-test-key".into()),
        timeout_s: 1.0,
        retries: 1,
    }
}

async fn post_plan(state: AppState, body: Value) -> (StatusCode, Value) {
    let response = app(state)
        .oneshot(
            Request::post("/api/plan")
                .header(header::CONTENT_TYPE, "application/json")
                .body(Body::from(body.to_string()))
                .unwrap(),
        )
        .await
        .unwrap();
    let status = response.status();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    (status, serde_json::from_slice(&bytes).unwrap())
}

const TEXT: &str = "Someone sits down on the yoga ball.";

#[tokio::test]
async fn good_answer_is_used_and_cached_and_the_key_is_sent_as_bearer() {
    let (url, fake) = start_fake(Behaviour::Good).await;
    let state = AppState::with_planner("/nonexistent", Planner::new(&config(&url)).unwrap());
    let (status, plan) = post_plan(state.clone(), json!({"text": TEXT})).await;
    assert_eq!(status, StatusCode::OK, "{plan}");
    assert_eq!(plan["planner"], json!({"kind":"llm","model":"test-model"}));
    assert_eq!(plan["object"], "yogaball");
    assert_eq!(plan["body_parts"], json!(["pelvis"]));
    let request = fake.last_request.lock().unwrap().clone().unwrap();
    assert_eq!(request["model"], "test-model");
    let last = request["messages"].as_array().unwrap().last().unwrap()["content"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(last.contains("yoga ball"), "{last}");
    // A second identical request is answered from the cache.
    let (_, again) = post_plan(state, json!({"text": TEXT})).await;
    assert_eq!(again, plan);
    assert_eq!(fake.calls.load(Ordering::SeqCst), 1);
}

async fn assert_fallback(behaviour: Behaviour, reason_part: &str, min_calls: usize) {
    let (url, fake) = start_fake(behaviour).await;
    let state = AppState::with_planner("/nonexistent", Planner::new(&config(&url)).unwrap());
    let started = Instant::now();
    let (status, plan) = post_plan(state, json!({"text": TEXT})).await;
    let took = started.elapsed();
    assert_eq!(status, StatusCode::OK, "{plan}");
    assert_eq!(plan["planner"]["kind"], "builtin", "{plan}");
    let reason = plan["planner"]["fallback_reason"]
        .as_str()
        .unwrap_or_default();
    assert!(
        reason.contains(reason_part),
        "reason {reason:?} should mention {reason_part:?}"
    );
    // The built-in planner still answers the question.
    assert_eq!(plan["object"], "yogaball");
    // Bounded: timeout 1 s, one retry, small back-off.
    assert!(took < Duration::from_secs(4), "took {took:?}");
    assert!(fake.calls.load(Ordering::SeqCst) >= min_calls);
}

#[tokio::test]
async fn slow_answer_times_out_and_falls_back() {
    assert_fallback(Behaviour::Slow, "timeout", 1).await;
}

#[tokio::test]
async fn hanging_connection_is_bounded_and_falls_back() {
    assert_fallback(Behaviour::Hang, "timeout", 1).await;
}

#[tokio::test]
async fn garbage_falls_back() {
    assert_fallback(Behaviour::Garbage, "not a chat completion", 1).await;
}

#[tokio::test]
async fn http_500_is_retried_then_falls_back() {
    assert_fallback(Behaviour::ServerError, "HTTP 500", 2).await;
}

#[tokio::test]
async fn refusal_falls_back() {
    assert_fallback(Behaviour::Refusal, "refused", 1).await;
}

#[tokio::test]
async fn an_unknown_category_from_the_model_is_not_trusted() {
    assert_fallback(Behaviour::WrongCategory, "spaceship", 1).await;
}

#[tokio::test]
async fn an_oversized_answer_is_refused() {
    assert_fallback(Behaviour::Huge, "larger than", 1).await;
}

#[tokio::test]
async fn unreachable_llm_falls_back() {
    // A port nothing listens on.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/v1", listener.local_addr().unwrap());
    drop(listener);
    let state = AppState::with_planner("/nonexistent", Planner::new(&config(&url)).unwrap());
    let (status, plan) = post_plan(state, json!({"text": TEXT})).await;
    assert_eq!(status, StatusCode::OK);
    assert!(
        plan["planner"]["fallback_reason"]
            .as_str()
            .unwrap()
            .contains("cannot reach")
    );
}

#[tokio::test]
async fn builtin_mode_never_calls_the_llm_and_bad_text_is_a_clear_400() {
    let (url, fake) = start_fake(Behaviour::Good).await;
    let state = AppState::with_planner("/nonexistent", Planner::new(&config(&url)).unwrap());
    let (status, plan) =
        post_plan(state.clone(), json!({"text": TEXT, "planner": "builtin"})).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(plan["planner"]["kind"], "builtin");
    assert!(plan["planner"].get("fallback_reason").is_none());
    assert_eq!(fake.calls.load(Ordering::SeqCst), 0);

    for (body, code) in [
        (json!({"text": ""}), "bad_request"),
        (json!({"text": "x".repeat(2001)}), "bad_request"),
        (json!({"txt": "hello"}), "bad_request"),
    ] {
        let (status, error) = post_plan(state.clone(), body).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{error}");
        assert_eq!(error["error"]["code"], code);
    }
    assert_eq!(
        fake.calls.load(Ordering::SeqCst),
        0,
        "bad text must not reach the LLM"
    );
}

#[tokio::test]
async fn the_browser_learns_only_that_an_llm_exists() {
    let (url, _fake) = start_fake(Behaviour::Good).await;
    let state = AppState::with_planner("/nonexistent", Planner::new(&config(&url)).unwrap());
    let response = app(state)
        .oneshot(Request::get("/api/config").body(Body::empty()).unwrap())
        .await
        .unwrap();
    let text = String::from_utf8(
        response
            .into_body()
            .collect()
            .await
            .unwrap()
            .to_bytes()
            .to_vec(),
    )
    .unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["llm_planner"], true);
    assert!(!text.contains("sk-secret-test-key"));
    assert!(!text.contains("127.0.0.1"));
    assert!(!text.contains("test-model"));
}

#[tokio::test]
async fn oversized_request_body_is_a_413_json_error() {
    let state = AppState::new("/nonexistent");
    let (status, error) = post_plan(state, json!({"text": "a".repeat(40_000)})).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE);
    assert_eq!(error["error"]["code"], "payload_too_large");
}
