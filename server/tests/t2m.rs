//! `POST /api/t2m` against a mock text-to-motion service on loopback that answers a known
//! motion (nested or flat joints, at 20 fps), garbage, HTTP 500, a wrong joint count, too much,
//! or never.

use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::extract::State;
use axum::http::{Request, StatusCode, header};
use axum::routing::post;
use axum::{Json, Router};
use glam::{Quat, Vec3};
use http_body_util::BodyExt;
use interdreamer_core::body::{BodyModel, Pose};
use interdreamer_server::planning::Planner;
use interdreamer_server::t2m::{T2mConfig, T2mService};
use interdreamer_server::{AppState, app};
use serde_json::{Value, json};
use tower::ServiceExt;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

/// Frames the mock answers, at [`SOURCE_FPS`].
const SOURCE_FRAMES: usize = 41;
const SOURCE_FPS: f64 = 20.0;

#[derive(Clone, Copy)]
enum Behaviour {
    Nested,
    Flat,
    Garbage,
    ServerError,
    WrongJointCount,
    Huge,
    Hang,
}

#[derive(Clone)]
struct Mock {
    behaviour: Behaviour,
    last_request: Arc<std::sync::Mutex<Option<Value>>>,
}

/// The known motion: the default body swinging its arms and bending its knees while walking
/// forwards, as HumanML3D joint positions.
fn known_joints() -> Vec<[Vec3; 22]> {
    let skeleton = BodyModel::from_bytes(BODY).unwrap().skeleton;
    (0..SOURCE_FRAMES)
        .map(|f| {
            let t = f as f32 / SOURCE_FPS as f32;
            let mut pose = Pose::rest();
            pose.root_translation = Vec3::new(0.0, 0.0, 0.8 * t);
            pose.local_rotations[1] = Quat::from_rotation_x(-0.5 * (4.0 * t).sin());
            pose.local_rotations[4] = Quat::from_rotation_x(0.6 + 0.3 * (4.0 * t).cos());
            pose.local_rotations[5] = Quat::from_rotation_x(0.4);
            pose.local_rotations[16] = Quat::from_rotation_z(-1.2);
            pose.local_rotations[17] = Quat::from_rotation_z(1.2);
            pose.local_rotations[18] = Quat::from_rotation_y(-0.8);
            skeleton.forward_kinematics(&pose).humanml3d_positions()
        })
        .collect()
}

async fn t2m(State(mock): State<Mock>, Json(request): Json<Value>) -> axum::response::Response {
    use axum::response::IntoResponse;
    *mock.last_request.lock().unwrap() = Some(request);
    let joints = known_joints();
    match mock.behaviour {
        Behaviour::Nested => {
            let frames: Vec<Vec<[f32; 3]>> = joints
                .iter()
                .map(|f| f.iter().map(|p| p.to_array()).collect())
                .collect();
            Json(json!({"fps": SOURCE_FPS, "joints": frames})).into_response()
        }
        Behaviour::Flat => {
            let frames: Vec<Vec<f32>> = joints
                .iter()
                .map(|f| f.iter().flat_map(|p| p.to_array()).collect())
                .collect();
            Json(json!({"fps": SOURCE_FPS, "joints": frames})).into_response()
        }
        Behaviour::Garbage => (StatusCode::OK, "<html>not json").into_response(),
        Behaviour::ServerError => (StatusCode::INTERNAL_SERVER_ERROR, "boom").into_response(),
        Behaviour::WrongJointCount => {
            let frame = vec![[0.0f32, 1.0, 0.0]; 21];
            Json(json!({"fps": 30, "joints": [frame]})).into_response()
        }
        Behaviour::Huge => (StatusCode::OK, "[".repeat(9 * 1024 * 1024)).into_response(),
        Behaviour::Hang => {
            tokio::time::sleep(Duration::from_secs(3600)).await;
            StatusCode::OK.into_response()
        }
    }
}

async fn start_mock(behaviour: Behaviour) -> (String, Mock) {
    let mock = Mock {
        behaviour,
        last_request: Arc::new(std::sync::Mutex::new(None)),
    };
    let router = Router::new()
        .route("/generate", post(t2m))
        .with_state(mock.clone());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });
    (format!("http://{addr}/generate"), mock)
}

fn state_for(url: &str) -> AppState {
    let config = T2mConfig {
        url: Some(url.to_string()),
        timeout_s: 1.0,
    };
    let service = T2mService::new(&config).unwrap();
    assert!(service.is_some());
    AppState::with_services("/nonexistent", Planner::builtin_only(), service)
}

async fn call(
    state: AppState,
    method: &str,
    uri: &str,
    body: Option<Value>,
) -> (StatusCode, Value) {
    let mut request = Request::builder().method(method).uri(uri);
    if body.is_some() {
        request = request.header(header::CONTENT_TYPE, "application/json");
    }
    let body = body.map_or(Body::empty(), |b| Body::from(b.to_string()));
    let response = app(state)
        .oneshot(request.body(body).unwrap())
        .await
        .unwrap();
    let status = response.status();
    let bytes = response.into_body().collect().await.unwrap().to_bytes();
    (status, serde_json::from_slice(&bytes).unwrap())
}

fn vec3(v: &Value) -> Vec3 {
    let a: Vec<f32> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    assert_eq!(a.len(), 3);
    Vec3::new(a[0], a[1], a[2])
}

async fn assert_fits_known_motion(behaviour: Behaviour) {
    let (url, mock) = start_mock(behaviour).await;
    let (status, answer) = call(
        state_for(&url),
        "POST",
        "/api/t2m",
        Some(json!({"text": "a person walks forward", "seed": 7, "frames": 60})),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{answer}");
    // The request is forwarded as documented.
    let sent = mock.last_request.lock().unwrap().clone().unwrap();
    assert_eq!(
        sent,
        json!({"text": "a person walks forward", "seed": 7, "fps": 30, "frames": 60})
    );
    // 2 s at 20 fps (41 frames) -> 61 frames at 30 fps.
    assert_eq!(answer["fps"], 30);
    let frames = answer["frames"].as_u64().unwrap() as usize;
    assert_eq!(frames, 61);
    let joints = answer["joints"].as_array().unwrap();
    let rotations = answer["local_rotations"].as_array().unwrap();
    let roots = answer["root_translation"].as_array().unwrap();
    assert_eq!((joints.len(), rotations.len(), roots.len()), (61, 61, 61));
    for (frame, q) in joints.iter().zip(rotations) {
        assert_eq!(frame.as_array().unwrap().len(), 22);
        let q = q.as_array().unwrap();
        assert_eq!(q.len(), 24);
        for quat in q {
            let n: f64 = quat
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_f64().unwrap().powi(2))
                .sum();
            assert!((n - 1.0).abs() < 1e-4);
        }
    }
    // Every third output frame is a source frame (every second): the fit lands on it.
    let known = known_joints();
    for k in (0..61).step_by(3) {
        let source = &known[k / 3 * 2];
        let fitted = joints[k].as_array().unwrap();
        for (p, q) in fitted.iter().zip(source) {
            assert!(vec3(p).distance(*q) < 0.01, "frame {k}: {} vs {q}", vec3(p));
        }
    }
    // The root walks forwards 0.8 m/s.
    let last = vec3(&roots[60]);
    assert!((last.z - 1.6).abs() < 0.01, "{last}");
    let mean = answer["fit_error_m"]["mean"].as_f64().unwrap();
    let max = answer["fit_error_m"]["max"].as_f64().unwrap();
    assert!(mean < 0.005 && max < 0.02 && mean <= max, "{mean} {max}");
}

#[tokio::test]
async fn known_motion_is_fitted_and_answered() {
    assert_fits_known_motion(Behaviour::Nested).await;
}

#[tokio::test]
async fn flat_66_number_frames_are_accepted() {
    assert_fits_known_motion(Behaviour::Flat).await;
}

#[tokio::test]
async fn not_configured_is_404_and_config_says_so() {
    let state = AppState::new("/nonexistent");
    let (status, body) = call(
        state.clone(),
        "POST",
        "/api/t2m",
        Some(json!({"text": "a person walks"})),
    )
    .await;
    assert_eq!(status, StatusCode::NOT_FOUND, "{body}");
    assert_eq!(body["error"]["code"], "not_found");
    let (_, config) = call(state, "GET", "/api/config", None).await;
    assert_eq!(config["t2m"], false);
}

#[tokio::test]
async fn config_reports_t2m_without_the_url() {
    let (url, _) = start_mock(Behaviour::Nested).await;
    let (status, config) = call(state_for(&url), "GET", "/api/config", None).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(config["t2m"], true);
    assert!(!config.to_string().contains("127.0.0.1"), "{config}");
}

async fn assert_upstream_error(behaviour: Behaviour, status: StatusCode, part: &str) {
    let (url, _) = start_mock(behaviour).await;
    let started = Instant::now();
    let (got, body) = call(
        state_for(&url),
        "POST",
        "/api/t2m",
        Some(json!({"text": "a person waves"})),
    )
    .await;
    assert_eq!(got, status, "{body}");
    let message = body["error"]["message"].as_str().unwrap();
    assert!(
        message.contains(part),
        "{message:?} should mention {part:?}"
    );
    // The browser never learns where the service is.
    assert!(!message.contains("127.0.0.1") && !message.contains("/generate"));
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[tokio::test]
async fn malformed_answers_are_502() {
    assert_upstream_error(Behaviour::Garbage, StatusCode::BAD_GATEWAY, "JSON").await;
    assert_upstream_error(Behaviour::ServerError, StatusCode::BAD_GATEWAY, "HTTP 500").await;
    assert_upstream_error(Behaviour::WrongJointCount, StatusCode::BAD_GATEWAY, "22").await;
    assert_upstream_error(Behaviour::Huge, StatusCode::BAD_GATEWAY, "larger than").await;
}

#[tokio::test]
async fn hanging_service_is_a_bounded_504() {
    let started = Instant::now();
    assert_upstream_error(Behaviour::Hang, StatusCode::GATEWAY_TIMEOUT, "1.0 s").await;
    assert!(started.elapsed() >= Duration::from_millis(900));
}

#[tokio::test]
async fn unreachable_service_is_502() {
    // A port nothing listens on (bound, then released).
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    drop(listener);
    let (status, body) = call(
        state_for(&format!("http://{addr}/generate")),
        "POST",
        "/api/t2m",
        Some(json!({"text": "a person waves"})),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_GATEWAY, "{body}");
    assert!(!body.to_string().contains(&addr.to_string()));
}

#[tokio::test]
async fn bad_requests_are_400() {
    let (url, mock) = start_mock(Behaviour::Nested).await;
    for body in [
        json!({"text": ""}),
        json!({"text": "a person walks", "frames": 0}),
        json!({"text": "a person walks", "frames": 1_000_000}),
        json!({"text": "a person walks", "speed": 3}),
        json!({"seed": 3}),
    ] {
        let (status, answer) = call(state_for(&url), "POST", "/api/t2m", Some(body.clone())).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{body} -> {answer}");
        assert_eq!(answer["error"]["code"], "bad_request");
    }
    // None of them reached the service.
    assert!(mock.last_request.lock().unwrap().is_none());
}

#[test]
fn serve_flags_parse_beside_the_llm_flags() {
    use clap::{Args, FromArgMatches};
    let command =
        interdreamer_server::config::ServeConfig::augment_args(clap::Command::new("serve"));
    command.clone().debug_assert();
    let matches = command
        .try_get_matches_from([
            "serve",
            "--t2m-url",
            "http://127.0.0.1:9/generate",
            "--t2m-timeout-s",
            "2.5",
            "--llm-url",
            "http://127.0.0.1:9/v1",
        ])
        .unwrap();
    let config = interdreamer_server::config::ServeConfig::from_arg_matches(&matches).unwrap();
    assert_eq!(
        config.t2m.url.as_deref(),
        Some("http://127.0.0.1:9/generate")
    );
    assert_eq!(config.t2m.timeout_s, 2.5);
    assert_eq!(config.llm.url.as_deref(), Some("http://127.0.0.1:9/v1"));
}
