//! `POST /api/t2m`: an adapter to an external text-to-motion model (MDM, MoMask, T2M-GPT behind
//! a small HTTP wrapper), fitted onto the default body's skeleton with the core's IK.
//!
//! The browser sends `{"text", "seed"?, "frames"?}`; the server forwards
//! `{"text", "seed", "fps": 30, "frames"}` to the configured URL (bounded time and answer size),
//! expects `{"fps": n, "joints": [[[x, y, z] × 22] × T]}` (or 66 numbers per frame: HumanML3D's
//! SMPL joints 0..22 in metres, Y up, facing +Z), resamples to 30 fps, fits, and answers the
//! fitted motion. The upstream URL never reaches the browser.

use std::time::Duration;

use axum::Json;
use axum::extract::State;
use axum::extract::rejection::JsonRejection;
use glam::Vec3;
use interdreamer_core::body::{BodyModel, HUMANML3D_JOINT_COUNT, Skeleton};
use interdreamer_core::motion::fit::{fit_error, fit_joint_positions, validate_joint_positions};
use interdreamer_core::motion::import::resample_joint_positions;
use interdreamer_core::motion::{FPS, MAX_FRAMES, MotionError};
use interdreamer_core::plan;
use serde::{Deserialize, Serialize};

use crate::{AppError, AppState};

/// The largest request body `/api/t2m` accepts.
pub const MAX_T2M_REQUEST_BYTES: usize = 16 * 1024;

/// The largest answer accepted from the text-to-motion service.
pub const MAX_T2M_RESPONSE_BYTES: usize = 8 * 1024 * 1024;

/// The default body, whose skeleton the motion is fitted onto (the same asset the web app loads).
const DEFAULT_BODY: &[u8] = include_bytes!("../../static/assets/body.bin");

/// Where and how to reach the text-to-motion service.
#[derive(Debug, Clone, clap::Args)]
pub struct T2mConfig {
    /// URL of an HTTP text-to-motion service (see the README for the protocol). Unset:
    /// `/api/t2m` answers 404.
    #[arg(id = "t2m_url", long = "t2m-url", env = "INTERDREAMER_T2M_URL")]
    pub url: Option<String>,
    /// Time limit for one text-to-motion request, seconds.
    #[arg(
        id = "t2m_timeout_s",
        long = "t2m-timeout-s",
        env = "INTERDREAMER_T2M_TIMEOUT_S",
        default_value_t = 120.0
    )]
    pub timeout_s: f64,
}

impl Default for T2mConfig {
    fn default() -> Self {
        Self {
            url: None,
            timeout_s: 120.0,
        }
    }
}

/// The configured text-to-motion client with the skeleton it fits onto.
pub struct T2mService {
    http: reqwest::Client,
    url: String,
    timeout: Duration,
    skeleton: Skeleton,
}

impl T2mService {
    /// The service for `config`, or `None` when no URL is set.
    pub fn new(config: &T2mConfig) -> anyhow::Result<Option<Self>> {
        let Some(url) = config.url.as_deref().filter(|u| !u.trim().is_empty()) else {
            return Ok(None);
        };
        if !(config.timeout_s.is_finite() && config.timeout_s > 0.0) {
            anyhow::bail!("--t2m-timeout-s must be a positive number of seconds");
        }
        let timeout = Duration::from_secs_f64(config.timeout_s.min(3600.0));
        let http = reqwest::Client::builder()
            .connect_timeout(timeout)
            .timeout(timeout)
            .build()?;
        let skeleton = BodyModel::from_bytes(DEFAULT_BODY)?.skeleton;
        Ok(Some(Self {
            http,
            url: url.trim().to_string(),
            timeout,
            skeleton,
        }))
    }
}

/// `POST /api/t2m` body.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct T2mRequest {
    text: String,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    frames: Option<u32>,
}

/// What is sent to the service.
#[derive(Serialize)]
struct UpstreamRequest<'a> {
    text: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    fps: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    frames: Option<u32>,
}

/// One frame of the service's answer: 22 `[x, y, z]` or 66 numbers.
#[derive(Deserialize)]
#[serde(untagged)]
enum UpstreamFrame {
    Nested(Vec<[f64; 3]>),
    Flat(Vec<f64>),
}

#[derive(Deserialize)]
struct UpstreamAnswer {
    fps: f64,
    joints: Vec<UpstreamFrame>,
}

/// Mean and largest distance between the fitted and the service's joints, metres.
#[derive(Serialize)]
pub struct FitErrorM {
    mean: f32,
    max: f32,
}

/// `POST /api/t2m` answer: the fitted motion at 30 fps on the default body's skeleton.
#[derive(Serialize)]
pub struct T2mResponse {
    fps: u32,
    frames: usize,
    /// The 22 HumanML3D joints of the fitted motion (forward kinematics), metres, world frame.
    joints: Vec<[[f32; 3]; HUMANML3D_JOINT_COUNT]>,
    /// SMPL's 24 local joint rotations per frame, quaternions `[x, y, z, w]`.
    local_rotations: Vec<Vec<[f32; 4]>>,
    /// Root translation per frame (SMPL `transl`), metres.
    root_translation: Vec<[f32; 3]>,
    fit_error_m: FitErrorM,
}

/// Why a call to the service failed (the text is shown to the client; it never has the URL).
enum UpstreamFailure {
    Timeout(f64),
    Bad(String),
}

impl From<UpstreamFailure> for AppError {
    fn from(f: UpstreamFailure) -> Self {
        match f {
            UpstreamFailure::Timeout(s) => AppError::GatewayTimeout(format!(
                "the text-to-motion service did not answer within {s:.1} s"
            )),
            UpstreamFailure::Bad(msg) => {
                AppError::BadGateway(format!("text-to-motion service: {msg}"))
            }
        }
    }
}

fn from_http(error: reqwest::Error, timeout: Duration) -> UpstreamFailure {
    if error.is_timeout() {
        UpstreamFailure::Timeout(timeout.as_secs_f64())
    } else {
        UpstreamFailure::Bad(format!("cannot reach it: {}", error.without_url()))
    }
}

impl T2mService {
    async fn ask_once(&self, request: &UpstreamRequest<'_>) -> Result<Vec<u8>, UpstreamFailure> {
        let mut response = self
            .http
            .post(&self.url)
            .json(request)
            .send()
            .await
            .map_err(|e| from_http(e, self.timeout))?;
        let status = response.status();
        if !status.is_success() {
            return Err(UpstreamFailure::Bad(format!(
                "it answered HTTP {}",
                status.as_u16()
            )));
        }
        let mut body = Vec::new();
        while let Some(chunk) = response
            .chunk()
            .await
            .map_err(|e| from_http(e, self.timeout))?
        {
            if body.len() + chunk.len() > MAX_T2M_RESPONSE_BYTES {
                return Err(UpstreamFailure::Bad(format!(
                    "the answer is larger than {MAX_T2M_RESPONSE_BYTES} bytes"
                )));
            }
            body.extend_from_slice(&chunk);
        }
        Ok(body)
    }

    /// Asks the service within the time limit and returns its joints at 30 fps.
    async fn ask(
        &self,
        request: &UpstreamRequest<'_>,
    ) -> Result<Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, UpstreamFailure> {
        let body = match tokio::time::timeout(self.timeout, self.ask_once(request)).await {
            Ok(result) => result?,
            Err(_) => return Err(UpstreamFailure::Timeout(self.timeout.as_secs_f64())),
        };
        let answer: UpstreamAnswer = serde_json::from_slice(&body).map_err(|e| {
            UpstreamFailure::Bad(format!(
                "the answer is not {{\"fps\", \"joints\"}} JSON: {e}"
            ))
        })?;
        parse_joints(answer).map_err(UpstreamFailure::Bad)
    }
}

/// Converts and checks the service's joints, resampled to [`FPS`].
fn parse_joints(answer: UpstreamAnswer) -> Result<Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, String> {
    if !(answer.fps.is_finite() && answer.fps > 0.0) {
        return Err(format!("fps {} is not a positive number", answer.fps));
    }
    if answer.joints.is_empty() {
        return Err("the motion has no frames".into());
    }
    if answer.joints.len() > MAX_FRAMES * 8 {
        return Err(format!("{} frames are too many", answer.joints.len()));
    }
    let mut frames = Vec::with_capacity(answer.joints.len());
    for (f, frame) in answer.joints.iter().enumerate() {
        let mut out = [Vec3::ZERO; HUMANML3D_JOINT_COUNT];
        match frame {
            UpstreamFrame::Nested(points) if points.len() == HUMANML3D_JOINT_COUNT => {
                for (o, p) in out.iter_mut().zip(points) {
                    *o = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
                }
            }
            UpstreamFrame::Flat(values) if values.len() == 3 * HUMANML3D_JOINT_COUNT => {
                for (o, p) in out.iter_mut().zip(values.chunks_exact(3)) {
                    *o = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
                }
            }
            _ => {
                return Err(format!(
                    "frame {f} does not have 22 [x, y, z] joints (or 66 numbers)"
                ));
            }
        }
        frames.push(out);
    }
    let resampled = resample_joint_positions(&frames, answer.fps as f32).map_err(motion_text)?;
    validate_joint_positions(&resampled).map_err(motion_text)?;
    Ok(resampled)
}

fn motion_text(e: MotionError) -> String {
    e.to_string()
}

fn json_rejection(rejection: JsonRejection) -> AppError {
    if rejection.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
        AppError::PayloadTooLarge {
            limit_bytes: MAX_T2M_REQUEST_BYTES,
        }
    } else {
        AppError::BadRequest(format!("invalid JSON body: {}", rejection.body_text()))
    }
}

/// Fits the service's joints and shapes the answer (CPU work, run off the async threads).
fn fit_answer(
    skeleton: &Skeleton,
    joints: &[[Vec3; HUMANML3D_JOINT_COUNT]],
) -> Result<T2mResponse, MotionError> {
    let motion = fit_joint_positions(skeleton, joints)?;
    let residual = fit_error(skeleton, joints, &motion)?;
    let mut fitted = Vec::with_capacity(motion.poses.len());
    let mut local_rotations = Vec::with_capacity(motion.poses.len());
    let mut root_translation = Vec::with_capacity(motion.poses.len());
    for pose in &motion.poses {
        let fk = skeleton.forward_kinematics(pose);
        fitted.push(fk.humanml3d_positions().map(|p| p.to_array()));
        local_rotations.push(pose.local_rotations.iter().map(|q| q.to_array()).collect());
        root_translation.push(pose.root_translation.to_array());
    }
    Ok(T2mResponse {
        fps: FPS,
        frames: motion.poses.len(),
        joints: fitted,
        local_rotations,
        root_translation,
        fit_error_m: FitErrorM {
            mean: residual.mean_m,
            max: residual.max_m,
        },
    })
}

/// `POST /api/t2m`.
pub async fn handler(
    State(state): State<AppState>,
    body: Result<Json<T2mRequest>, JsonRejection>,
) -> Result<Json<T2mResponse>, AppError> {
    let Some(service) = state.t2m() else {
        return Err(AppError::NotFound(
            "no text-to-motion service is configured on this server".into(),
        ));
    };
    let Json(request) = body.map_err(json_rejection)?;
    plan::check_text(&request.text).map_err(|e| AppError::BadRequest(e.to_string()))?;
    if let Some(frames) = request.frames
        && (frames == 0 || frames as usize > MAX_FRAMES)
    {
        return Err(AppError::BadRequest(format!(
            "frames must be between 1 and {MAX_FRAMES}"
        )));
    }
    let upstream = UpstreamRequest {
        text: &request.text,
        seed: request.seed,
        fps: FPS,
        frames: request.frames,
    };
    let joints = service.ask(&upstream).await.map_err(|failure| {
        let error = AppError::from(failure);
        tracing::warn!(%error, "text-to-motion request failed");
        error
    })?;
    let skeleton = service.skeleton.clone();
    let answer = tokio::task::spawn_blocking(move || fit_answer(&skeleton, &joints))
        .await
        .map_err(|e| AppError::Internal(anyhow::anyhow!("fit task failed: {e}")))?;
    answer
        .map(Json)
        .map_err(|e| AppError::BadGateway(format!("text-to-motion service: {e}")))
}
