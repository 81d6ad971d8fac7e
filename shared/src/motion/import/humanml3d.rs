//! HumanML3D joint positions: SMPL joints `0..22` per frame, metres, Y up, ground y = 0, the
//! person facing +Z at frame 0 (the `joints` array MDM and MoMask write with `np.save`).

use glam::Vec3;

use crate::body::{HUMANML3D_JOINT_COUNT, Skeleton};
use crate::dataset::npz::parse_npy;
use crate::motion::fit::{fit_joint_positions, validate_joint_positions};
use crate::motion::{FPS, HumanMotion, MAX_FRAMES, MotionError, MotionSource};

/// Highest frame rate accepted by [`resample_joint_positions`], frames per second.
pub const MAX_SOURCE_FPS: f32 = 1000.0;

/// How the values of a joints array are ordered.
#[derive(Clone, Copy)]
enum Layout {
    /// `(T, 22, 3)` or `(T, 66)`: a frame's joints together.
    FramesJointsAxes,
    /// `(22, 3, T)` (MDM): each coordinate's frames together.
    JointsAxesFrames,
}

impl Layout {
    /// Flat index of `(frame, joint, axis)` in an array of `frames` frames.
    fn index(self, frames: usize, f: usize, k: usize, a: usize) -> usize {
        match self {
            Layout::FramesJointsAxes => (f * HUMANML3D_JOINT_COUNT + k) * 3 + a,
            Layout::JointsAxesFrames => (k * 3 + a) * frames + f,
        }
    }
}

/// Reads a `.npy` of HumanML3D joint positions: float32 or float64, C order, shaped `(T, 22, 3)`
/// or `(T, 66)` (a frame's joints flattened), or MDM's per-sample layout `(22, 3, T)`. Leading
/// axes of length 1 (a batch of one) are dropped. Frames are returned as stored (no resampling).
pub fn read_npy(bytes: &[u8]) -> Result<Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, MotionError> {
    let array = parse_npy(bytes, "joints").map_err(|e| MotionError::Import(e.to_string()))?;
    if !array.is_float {
        return Err(MotionError::Import(
            "joints: need float32 or float64 positions, found an integer array".into(),
        ));
    }
    let mut shape: &[usize] = &array.shape;
    while let [1, rest @ ..] = shape
        && rest.len() >= 2
    {
        shape = rest;
    }
    let j = HUMANML3D_JOINT_COUNT;
    let (frames, layout) = match *shape {
        [t, jj, 3] if jj == j => (t, Layout::FramesJointsAxes),
        [t, n] if n == 3 * j => (t, Layout::FramesJointsAxes),
        [jj, 3, t] if jj == j => (t, Layout::JointsAxesFrames),
        _ => {
            return Err(MotionError::Import(format!(
                "joints: shape {:?} is not (frames, 22, 3), (frames, 66) or (22, 3, frames)",
                array.shape
            )));
        }
    };
    if frames == 0 {
        return Err(MotionError::Import(
            "joints: the array has no frames".into(),
        ));
    }
    if frames > MAX_FRAMES {
        return Err(MotionError::TooLong { frames });
    }
    let mut out = Vec::with_capacity(frames);
    for f in 0..frames {
        let mut frame = [Vec3::ZERO; HUMANML3D_JOINT_COUNT];
        for (k, p) in frame.iter_mut().enumerate() {
            let mut v = [0.0f32; 3];
            for (a, c) in v.iter_mut().enumerate() {
                let value = array
                    .data
                    .get(layout.index(frames, f, k, a))
                    .copied()
                    .ok_or_else(|| {
                        MotionError::Import("joints: data shorter than its shape".into())
                    })?;
                *c = value as f32;
            }
            *p = Vec3::from_array(v);
            if !p.is_finite() {
                return Err(MotionError::Import(format!(
                    "joints: frame {f}, joint {k} is not a finite number"
                )));
            }
        }
        out.push(frame);
    }
    Ok(out)
}

/// Resamples joint-position frames from `source_fps` to [`FPS`] by linear interpolation
/// between neighbouring frames (the frame at time 0 is kept; the clip's duration from first
/// to last frame is kept up to one output frame). Identity when `source_fps` is [`FPS`].
pub fn resample_joint_positions(
    joints: &[[Vec3; HUMANML3D_JOINT_COUNT]],
    source_fps: f32,
) -> Result<Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, MotionError> {
    if !(source_fps.is_finite() && source_fps > 0.0 && source_fps <= MAX_SOURCE_FPS) {
        return Err(MotionError::Import(format!(
            "frame rate {source_fps} is not in (0, {MAX_SOURCE_FPS}] frames per second"
        )));
    }
    if joints.is_empty() {
        return Err(MotionError::Import("the motion has no frames".into()));
    }
    if source_fps == FPS as f32 {
        return Ok(joints.to_vec());
    }
    let count = resampled_frame_count(joints.len(), 1.0 / f64::from(source_fps))?;
    let step = f64::from(source_fps) / f64::from(FPS);
    let last = joints.len().saturating_sub(1);
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let (i, w) = source_position(k, step, last);
        let Some(a) = joints.get(i).or(joints.last()).copied() else {
            break;
        };
        let b = joints.get(i + 1).copied().unwrap_or(a);
        let mut frame = a;
        for (p, q) in frame.iter_mut().zip(&b) {
            *p = p.lerp(*q, w);
        }
        out.push(frame);
    }
    Ok(out)
}

/// Number of [`FPS`] frames covering `frames` source frames `frame_time_s` apart: the output
/// runs from time 0 to the last source frame's time, rounded down to a whole output frame.
pub(crate) fn resampled_frame_count(
    frames: usize,
    frame_time_s: f64,
) -> Result<usize, MotionError> {
    let span = frames.saturating_sub(1) as f64 * frame_time_s * f64::from(FPS);
    // Tolerate frame times written with few digits (".0083333" for 1/120 s).
    let count = (span + 1e-3).floor() + 1.0;
    if !(count.is_finite() && count >= 1.0) {
        return Err(MotionError::Import("bad frame timing".into()));
    }
    if count > MAX_FRAMES as f64 {
        return Err(MotionError::TooLong {
            frames: count as usize,
        });
    }
    Ok(count as usize)
}

/// The source frame index and blend weight for output frame `k`, `step` source frames per
/// output frame; positions within 1e-3 of a source frame snap to it.
pub(crate) fn source_position(k: usize, step: f64, last: usize) -> (usize, f32) {
    let x = (k as f64 * step).min(last as f64);
    let mut i = x.floor();
    let mut w = x - i;
    if w > 1.0 - 1e-3 {
        i += 1.0;
        w = 0.0;
    } else if w < 1e-3 {
        w = 0.0;
    }
    ((i as usize).min(last), w as f32)
}

/// The frame rate of HumanML3D and of the models trained on it (MDM, MoMask, ...).
pub const HUMANML3D_FPS: f32 = 20.0;

/// Reads a HumanML3D `.npy` (see [`read_npy`]) recorded at `source_fps` (HumanML3D's own files and
/// the models trained on them use [`HUMANML3D_FPS`]), resamples it to [`FPS`] and fits it onto
/// `skeleton` with [`fit_joint_positions`].
pub fn import_humanml3d_npy(
    skeleton: &Skeleton,
    bytes: &[u8],
    source_fps: f32,
) -> Result<HumanMotion, MotionError> {
    let joints = read_npy(bytes)?;
    validate_joint_positions(&joints)?;
    let joints = resample_joint_positions(&joints, source_fps)?;
    let mut motion = fit_joint_positions(skeleton, &joints)?;
    motion.source = MotionSource::HumanMl3d;
    Ok(motion)
}
