//! The messages between the page and its generation worker. Each message is a JSON text; the
//! frames travel beside it as one flat `f32` array (poses, then object poses) and the contact
//! labels as one flat `u32` array, which copy cheaply between threads.
//!
//! Platform-free so that the encoding is tested natively.

use glam::{Quat, Vec3};
use interdreamer_core::body::{JOINT_COUNT, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::StepSpan;
use interdreamer_core::plan::Plan;
use interdreamer_core::sequence::FrameContacts;
use serde::{Deserialize, Serialize};

/// Floats per pose: a quaternion per joint, then the root translation.
pub const POSE_FLOATS: usize = JOINT_COUNT * 4 + 3;
/// Floats per object pose: the rotation quaternion, then the translation.
pub const TRANSFORM_FLOATS: usize = 7;

/// What the page asks of the worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ToWorker {
    /// Generate the sequence of `plan` (Plan JSON) for `prompt` with `seed`. A newer request
    /// supersedes an older one still running.
    Generate {
        ticket: u64,
        prompt: String,
        plan: String,
        seed: u64,
    },
}

/// What the worker tells the page. Every message but `Ready` names the request it answers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum FromWorker {
    /// The worker listens.
    Ready,
    /// The stages run so far (key, milliseconds of work), the one under way, and how many
    /// frames are final of how many.
    Stages {
        ticket: u64,
        stages: Vec<(String, f64)>,
        running: Option<String>,
        settled: usize,
        frames: usize,
    },
    /// Where the object's pose at first contact came from: a contact-map record, `intended`
    /// (the motion's placement) or `unavailable: why`.
    Retrieval { ticket: u64, source: String },
    /// The motion exists: its frame count, its steps (action index, first frame, end frame) and
    /// how many frames are final. The payload holds every frame as it stands.
    Motion {
        ticket: u64,
        frames: usize,
        steps: Vec<[usize; 3]>,
        settled: usize,
    },
    /// Frames `start..start + count` are final; the payload holds them.
    Frames {
        ticket: u64,
        start: usize,
        count: usize,
    },
    /// The sequence (the JSON of `docs/sequence.md`) of `frames` frames, its fingerprint, the
    /// synthesised motion's fingerprint, and the wall time from the request to the sequence,
    /// milliseconds. The payload holds its contact labels ([`pack_contacts`]).
    Done {
        ticket: u64,
        sequence: String,
        frames: usize,
        fingerprint: String,
        synthesis_fingerprint: String,
        elapsed_ms: f64,
    },
    /// The quality check of the sequence: `ok`, `fail` or `unavailable`, the failures as JSON,
    /// and the status phrase.
    Quality {
        ticket: u64,
        verdict: String,
        failures: String,
        phrase: String,
    },
    /// The request failed.
    Failed { ticket: u64, message: String },
}

impl ToWorker {
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    pub fn from_json(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("a malformed request to the worker: {e}"))
    }
}

impl FromWorker {
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    pub fn from_json(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("a malformed message from the worker: {e}"))
    }
}

/// The steps as `Motion` carries them.
pub fn steps_to_wire(steps: &[StepSpan]) -> Vec<[usize; 3]> {
    steps
        .iter()
        .map(|s| [s.action_index, s.start_frame, s.end_frame])
        .collect()
}

/// The steps of `Motion`, named by the plan's actions; a step naming no action of the plan is an
/// error.
pub fn steps_from_wire(steps: &[[usize; 3]], plan: &Plan) -> Result<Vec<StepSpan>, String> {
    steps
        .iter()
        .map(|&[action_index, start_frame, end_frame]| {
            let action = plan
                .actions
                .get(action_index)
                .ok_or_else(|| format!("step {action_index} is not in the plan"))?;
            Ok(StepSpan {
                action_index,
                kind: action.kind(),
                start_frame,
                end_frame,
            })
        })
        .collect()
}

/// `poses` and `world_from_object` (the same length, or empty for a motion without an object) as
/// one flat array.
pub fn pack_frames(poses: &[Pose], world_from_object: &[RigidTransform]) -> Vec<f32> {
    let mut out = Vec::with_capacity(poses.len() * (POSE_FLOATS + TRANSFORM_FLOATS));
    for pose in poses {
        for q in &pose.local_rotations {
            out.extend_from_slice(&q.to_array());
        }
        out.extend_from_slice(&pose.root_translation.to_array());
    }
    for t in world_from_object {
        out.extend_from_slice(&t.rotation.to_array());
        out.extend_from_slice(&t.translation.to_array());
    }
    out
}

/// The `count` poses and object poses (none for a motion without an object) of
/// [`pack_frames`], bit for bit.
pub fn unpack_frames(
    data: &[f32],
    count: usize,
) -> Result<(Vec<Pose>, Vec<RigidTransform>), String> {
    let with_object = count * (POSE_FLOATS + TRANSFORM_FLOATS);
    let body_only = count * POSE_FLOATS;
    if data.len() != with_object && data.len() != body_only {
        return Err(format!(
            "{count} frames need {with_object} numbers ({body_only} without an object), the \
             worker sent {}",
            data.len()
        ));
    }
    let (pose_data, transform_data) = data.split_at(count * POSE_FLOATS);
    let poses = pose_data
        .chunks_exact(POSE_FLOATS)
        .map(|c| {
            let mut pose = Pose::rest();
            for (slot, q) in pose.local_rotations.iter_mut().zip(c.chunks_exact(4)) {
                *slot = Quat::from_xyzw(q[0], q[1], q[2], q[3]);
            }
            let t = &c[JOINT_COUNT * 4..];
            pose.root_translation = Vec3::new(t[0], t[1], t[2]);
            pose
        })
        .collect();
    let transforms = transform_data
        .chunks_exact(TRANSFORM_FLOATS)
        .map(|c| RigidTransform {
            rotation: Quat::from_xyzw(c[0], c[1], c[2], c[3]),
            translation: Vec3::new(c[4], c[5], c[6]),
        })
        .collect();
    Ok((poses, transforms))
}

/// Each frame's contact labels as one flat array: per frame the number of body vertices, the
/// number of object points, then both lists.
pub fn pack_contacts(contacts: &[FrameContacts]) -> Vec<u32> {
    let mut out = Vec::new();
    for c in contacts {
        out.push(u32::try_from(c.human_vertices.len()).unwrap_or(u32::MAX));
        out.push(u32::try_from(c.object_points.len()).unwrap_or(u32::MAX));
        out.extend_from_slice(&c.human_vertices);
        out.extend_from_slice(&c.object_points);
    }
    out
}

/// The `frames` frames' labels of [`pack_contacts`].
pub fn unpack_contacts(data: &[u32], frames: usize) -> Result<Vec<FrameContacts>, String> {
    let mut out = Vec::with_capacity(frames);
    let mut rest = data;
    for f in 0..frames {
        let short = || format!("the contact labels end before frame {f}");
        let (&[h, o], tail) = rest.split_first_chunk::<2>().ok_or_else(short)?;
        let (h, o) = (h as usize, o as usize);
        if h.checked_add(o).is_none_or(|n| tail.len() < n) {
            return Err(short());
        }
        let (human, tail) = tail.split_at(h);
        let (object, tail) = tail.split_at(o);
        out.push(FrameContacts {
            human_vertices: human.to_vec(),
            object_points: object.to_vec(),
        });
        rest = tail;
    }
    if !rest.is_empty() {
        return Err(format!(
            "{} numbers follow the last frame's contact labels",
            rest.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use interdreamer_core::plan::plan_builtin;

    #[test]
    fn frames_round_trip_bit_for_bit() {
        let mut a = Pose::rest();
        a.local_rotations[3] = Quat::from_rotation_x(0.3);
        a.local_rotations[23] = Quat::from_xyzw(0.1, -0.2, 0.3, 0.9).normalize();
        a.root_translation = Vec3::new(0.1, -1e-7, 3.25);
        let mut b = Pose::rest();
        b.root_translation = Vec3::new(f32::MIN_POSITIVE, 2.0, -0.5);
        let t = [
            RigidTransform::new(Quat::from_rotation_y(1.2), Vec3::new(0.5, 0.2, -1.0)),
            RigidTransform::IDENTITY,
        ];
        let data = pack_frames(&[a, b], &t);
        assert_eq!(data.len(), 2 * (POSE_FLOATS + TRANSFORM_FLOATS));
        let (poses, transforms) = unpack_frames(&data, 2).expect("unpacks");
        assert_eq!(poses, vec![a, b]);
        assert_eq!(transforms, t.to_vec());
        assert!(
            unpack_frames(&data, 3).is_err(),
            "a short payload is an error"
        );
        assert!(unpack_frames(&data[1..], 2).is_err());
        assert_eq!(unpack_frames(&[], 0), Ok((Vec::new(), Vec::new())));
        // A motion without an object has no object poses.
        let body_only = pack_frames(&[a, b], &[]);
        assert_eq!(body_only.len(), 2 * POSE_FLOATS);
        assert_eq!(unpack_frames(&body_only, 2), Ok((vec![a, b], Vec::new())));
    }

    #[test]
    fn messages_round_trip_and_bad_ones_are_errors() {
        let request = ToWorker::Generate {
            ticket: 7,
            prompt: "a person waves".into(),
            plan: "{}".into(),
            seed: u64::MAX,
        };
        assert_eq!(ToWorker::from_json(&request.to_json()), Ok(request));
        let done = FromWorker::Done {
            ticket: 3,
            sequence: "{\"a\":1}".into(),
            frames: 2,
            fingerprint: "11ee".into(),
            synthesis_fingerprint: "00ff".into(),
            elapsed_ms: 12.5,
        };
        assert_eq!(FromWorker::from_json(&done.to_json()), Ok(done));
        let stages = FromWorker::Stages {
            ticket: 1,
            stages: vec![("object".into(), 1.5)],
            running: Some("motion".into()),
            settled: 0,
            frames: 0,
        };
        assert_eq!(FromWorker::from_json(&stages.to_json()), Ok(stages));
        assert!(FromWorker::from_json("{\"type\":\"nope\"}").is_err());
        assert!(ToWorker::from_json("").is_err());
    }

    #[test]
    fn steps_take_their_names_from_the_plan() {
        let plan = plan_builtin("a person picks up the small box and puts it down").expect("plan");
        let wire = [[0, 0, 30], [1, 30, 61]];
        let steps = steps_from_wire(&wire, &plan).expect("steps");
        assert_eq!(steps[0].kind, plan.actions[0].kind());
        assert_eq!(steps[1].kind, plan.actions[1].kind());
        assert_eq!((steps[1].start_frame, steps[1].end_frame), (30, 61));
        assert_eq!(steps_to_wire(&steps), wire.to_vec());
        assert!(steps_from_wire(&[[9, 0, 1]], &plan).is_err());
    }

    #[test]
    fn contact_labels_round_trip_and_a_bad_payload_is_an_error() {
        let contacts = vec![
            FrameContacts {
                human_vertices: vec![3, 9, 12],
                object_points: vec![0],
            },
            FrameContacts::default(),
            FrameContacts {
                human_vertices: Vec::new(),
                object_points: vec![7, 8],
            },
        ];
        let data = pack_contacts(&contacts);
        assert_eq!(data.len(), 3 * 2 + 3 + 1 + 2);
        assert_eq!(unpack_contacts(&data, 3), Ok(contacts));
        assert!(unpack_contacts(&data, 4).is_err(), "a missing frame");
        assert!(unpack_contacts(&data, 2).is_err(), "a frame too many");
        assert!(
            unpack_contacts(&data[..data.len() - 1], 3).is_err(),
            "a short list"
        );
        assert!(
            unpack_contacts(&[u32::MAX, 0], 1).is_err(),
            "a count past the end"
        );
        assert_eq!(unpack_contacts(&[], 0), Ok(Vec::new()));
    }
}
