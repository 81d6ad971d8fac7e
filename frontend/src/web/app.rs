//! Start-up and the event and render loops.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::{HtmlCanvasElement, KeyboardEvent, PointerEvent, WheelEvent};

use glam::Vec3;
use interdreamer_core::body::{BodyModel, JOINT_COUNT, Pose};
use interdreamer_core::geometry::{RigidTransform, TriMesh};
use interdreamer_core::motion::{FPS, HumanMotion, ObjectSpec};
use interdreamer_core::object::{self, ObjectModel};
use interdreamer_core::optim::OptimConfig;
use interdreamer_core::pipeline;
use interdreamer_core::plan::Plan;
use interdreamer_core::sequence::{FrameContacts, Sequence};

use super::dom;
use super::fetch;
use super::gpu::{self, Tier};
use super::history::{History, NewEntry};
use super::history_panel;
use super::plan_card;
use super::quality;
use super::renderer::{Layer, Renderer};
use super::retrieval::{PageContactMaps, fetch_maps};
use super::world::PageWorldModels;
use crate::camera::OrbitCamera;
use crate::frame_stats::FrameStats;
use crate::motion_view;
use crate::playback::{Playback, TimelineKey};
use crate::scene::{
    self, BodyColoring, BodySkinner, MeshData, OBJECT_TRAJECTORY_COLOR, ObjectShape,
    SKELETON_COLOR, TRAJECTORY_COLOR, Vertex,
};
use crate::seed;
use crate::stages::StageTimes;

/// Where the object picker puts the object: beside the body, on its left.
const OBJECT_PLACEMENT: Vec3 = Vec3::new(0.95, 0.0, 0.25);
/// Linear RGB of objects.
const OBJECT_COLOR: [f32; 3] = [0.22, 0.42, 0.72];

/// Frames presented before the page says "frame drawn" (a WebGPU canvas may show nothing for the
/// very first presented frame in headless browsers).
const FRAMES_BEFORE_DRAWN_SIGNAL: u32 = 3;

/// Seed of the motion synthesiser unless the page URL gives `?seed=`.
const DEFAULT_MOTION_SEED: u64 = 1;

/// Mesh slots in the renderer: the body, the object (empty when none), the skeleton overlay,
/// the pelvis and object trajectories and the contact points (each empty while its toggle is
/// off).
const BODY_SLOT: usize = 0;
const OBJECT_SLOT: usize = 1;
const SKELETON_SLOT: usize = 2;
const TRAJECTORY_SLOT: usize = 3;
const CONTACT_SLOT: usize = 4;

/// Width of the trajectory strip on the ground, metres.
const TRAJECTORY_WIDTH: f32 = 0.05;
/// Height of the trajectory strip above the ground, metres (clear of the grid's depth).
const TRAJECTORY_LIFT: f32 = 0.006;

/// A synthesised motion being played.
struct MotionPlayer {
    motion: HumanMotion,
    /// World position of the pelvis in each frame (the follow camera's goal, the trajectory).
    pelvis_path: Vec<Vec3>,
    /// World position of the object's box centre in each frame (its trajectory).
    object_path: Vec<Vec3>,
    /// What touches in each frame (empty when the motion has no contact labels).
    contacts: Vec<FrameContacts>,
    /// The object's surface samples (object frame), which `contacts` index.
    object_samples: Vec<Vec3>,
    playback: Playback,
    /// The frame whose body and object are in the GPU buffers.
    uploaded: Option<usize>,
}

/// The timeline controls under the viewport.
struct Timeline {
    play: web_sys::HtmlButtonElement,
    step_back: web_sys::HtmlButtonElement,
    step_forward: web_sys::HtmlButtonElement,
    scrub: web_sys::HtmlInputElement,
    speed: web_sys::HtmlSelectElement,
    looping: web_sys::HtmlInputElement,
}

impl Timeline {
    fn find() -> Result<Self, String> {
        Ok(Self {
            play: dom::element("play-pause")?,
            step_back: dom::element("step-back")?,
            step_forward: dom::element("step-forward")?,
            scrub: dom::element("scrub")?,
            speed: dom::element("speed")?,
            looping: dom::element("loop")?,
        })
    }

    /// The speed chosen in the speed menu (1 when it cannot be read).
    fn chosen_speed(&self) -> f64 {
        self.speed.value().parse::<f64>().unwrap_or(1.0)
    }

    /// Shows `player`'s state: the play button's label, the slider range and position, the
    /// readout.
    fn show(&self, player: &MotionPlayer, frame: usize) {
        let playing = player.playback.is_playing();
        self.play.set_disabled(false);
        self.step_back.set_disabled(false);
        self.step_forward.set_disabled(false);
        self.play
            .set_text_content(Some(if playing { "Pause" } else { "Play" }));
        let last = player.playback.frame_count().saturating_sub(1);
        self.scrub.set_disabled(false);
        if self.scrub.max() != last.to_string() {
            self.scrub.set_max(&last.to_string());
        }
        self.scrub.set_value_as_number(frame as f64);
        dom::set_text("time-readout", &motion_view::readout(&player.motion, frame));
    }

    /// Disables the controls: there is no motion to play.
    fn clear(&self, readout: &str) {
        self.play.set_disabled(true);
        self.step_back.set_disabled(true);
        self.step_forward.set_disabled(true);
        self.play.set_text_content(Some("Play"));
        self.scrub.set_disabled(true);
        self.scrub.set_max("0");
        self.scrub.set_value_as_number(0.0);
        dom::set_text("time-readout", readout);
    }
}

struct Viewer {
    renderer: Renderer,
    camera: OrbitCamera,
    /// Where a double-click puts the camera: the default view, or the view framing the motion.
    home_camera: OrbitCamera,
    dirty: bool,
    frames_presented: u32,
    drag_from: Option<(f32, f32)>,
    body: Rc<BodyModel>,
    coloring: BodyColoring,
    skinner: BodySkinner,
    /// The object shown (by the picker or the motion): its id and shape in the object frame.
    object: Option<(String, ObjectShape)>,
    /// The motion being played, if one was generated.
    motion: Option<MotionPlayer>,
    /// Counts motion requests; a finished synthesis is used only while it is the newest.
    motion_request: u64,
    /// The world models, fetched on the first generation.
    world: Option<Rc<PageWorldModels>>,
    /// The contact maps of each object category generated with so far.
    contact_maps: PageContactMaps,
    /// The object of the last generation, with its grid SDF built, for the next one.
    last_object: Option<ObjectModel>,
    /// The sequence shown (generated or opened from a link), as JSON, for the Share button.
    sequence_json: Option<String>,
    timeline: Timeline,
    /// A `data-*` value to set on `<body>` once the next frame is presented.
    signal_after_frame: Option<(&'static str, String)>,
    /// The motion frame to report in `data-motion-frame` once the next frame is presented.
    motion_frame_after_present: Option<usize>,
    /// Follow mode: the camera target follows the pelvis (else the fixed framing).
    follow: bool,
    /// Put the follow camera straight on the pelvis next tick (after a seek), not smoothly.
    follow_snap: bool,
    /// Whether the skeleton overlay, the trajectories and the contact points are drawn.
    show_skeleton: bool,
    show_trajectory: bool,
    show_contacts: bool,
    /// A generation to keep in the local history once its first frame is presented (the
    /// thumbnail is taken from that frame).
    history_pending: Option<(NewEntry, String)>,
    /// The page clock at the last tick, seconds.
    last_tick_s: f64,
    /// Work and present intervals of the frames presented while a motion plays, written to
    /// `data-frame-stats` a window at a time (the playback benchmark reads it).
    frame_stats: FrameStats,
    /// The page clock at the last present during playback, seconds (`None` when not playing).
    last_present_s: Option<f64>,
}

impl Viewer {
    /// The motion frame whose pose is shown (the playback position), if a motion is loaded.
    fn motion_frame(&self) -> Option<usize> {
        self.motion.as_ref().map(|p| p.playback.frame())
    }

    /// The body pose to draw: the motion's pose at the playback position, else the rest pose.
    fn current_pose(&self) -> Pose {
        self.motion
            .as_ref()
            .and_then(|p| p.motion.poses.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(Pose::rest)
    }

    /// Where the object is drawn: its intended pose in the motion's current frame, else beside
    /// the body.
    fn current_world_from_object(&self) -> RigidTransform {
        self.motion
            .as_ref()
            .and_then(|p| p.motion.intended_world_from_object.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(|| RigidTransform::from_translation(OBJECT_PLACEMENT))
    }

    /// World positions of the 24 joints in the pose drawn.
    fn current_joints(&self) -> [Vec3; JOINT_COUNT] {
        self.body
            .forward_kinematics(&self.current_pose())
            .world_positions
    }

    /// Where the follow camera aims: the pelvis in the frame shown.
    fn follow_goal(&self) -> Vec3 {
        self.motion
            .as_ref()
            .and_then(|p| p.pelvis_path.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(|| self.current_joints()[0])
    }

    /// Switches between the follow camera and the fixed framing.
    fn set_follow(&mut self, follow: bool) {
        self.follow = follow;
        self.camera = if follow {
            self.home_camera.following(self.follow_goal())
        } else {
            self.home_camera
        };
        self.dirty = true;
    }

    /// The contact overlay of the motion's `frame`: the touching body vertices (red) and object
    /// points (blue) in the world. Sets `data-contact-points` to `<body>,<object>` counts.
    fn contact_mesh(&self, frame: usize) -> MeshData {
        let Some(player) = self.motion.as_ref() else {
            return MeshData::default();
        };
        let (Some(contacts), Some(pose), Some(world_from_object)) = (
            player.contacts.get(frame),
            player.motion.poses.get(frame),
            player.motion.intended_world_from_object.get(frame),
        ) else {
            dom::set_body_data("contactPoints", "0,0");
            return MeshData::default();
        };
        let joints = self.body.forward_kinematics(pose);
        let human: Vec<Vec3> = contacts
            .human_vertices
            .iter()
            .filter_map(|&v| self.body.contact.skin_vertex(&joints, v as usize))
            .collect();
        let object: Vec<Vec3> = contacts
            .object_points
            .iter()
            .filter_map(|&i| player.object_samples.get(i as usize))
            .map(|p| world_from_object.transform_point(*p))
            .collect();
        dom::set_body_data(
            "contactPoints",
            &format!("{},{}", human.len(), object.len()),
        );
        scene::contact_points_mesh(&human, &object)
    }

    /// Re-uploads the drawn meshes after the body colouring, the object, the motion or a view
    /// toggle changed.
    fn rebuild_scene(&mut self) -> Result<(), String> {
        let pose = self.current_pose();
        let joints = self.current_joints();
        let body = self
            .skinner
            .skin(&self.body, &pose)
            .map_err(|e| format!("cannot pose the body: {e}"))?;
        let mut meshes = vec![
            (scene_mesh(body, self.body.render.indices()), Layer::Lit),
            (
                self.object
                    .as_ref()
                    .map_or_else(MeshData::default, |(_, shape)| {
                        shape.mesh_at(&self.current_world_from_object())
                    }),
                Layer::Lit,
            ),
        ];
        meshes.push((
            if self.show_skeleton {
                scene::skeleton_mesh(&joints, SKELETON_COLOR)
            } else {
                MeshData::default()
            },
            Layer::Overlay,
        ));
        meshes.push((
            match (&self.motion, self.show_trajectory) {
                (Some(player), true) => {
                    let mut strips = scene::trajectory_strip(
                        &player.pelvis_path,
                        TRAJECTORY_WIDTH,
                        TRAJECTORY_LIFT,
                        TRAJECTORY_COLOR,
                    );
                    // The object's path a little higher, so that it shows where they overlap.
                    strips.append(&scene::trajectory_strip(
                        &player.object_path,
                        TRAJECTORY_WIDTH,
                        2.0 * TRAJECTORY_LIFT,
                        OBJECT_TRAJECTORY_COLOR,
                    ));
                    strips
                }
                _ => MeshData::default(),
            },
            Layer::Flat,
        ));
        meshes.push((
            match self.motion_frame() {
                Some(frame) if self.show_contacts => self.contact_mesh(frame),
                _ => MeshData::default(),
            },
            Layer::Overlay,
        ));
        debug_assert_eq!(meshes.len(), CONTACT_SLOT + 1);
        debug_assert_eq!(meshes.get(SKELETON_SLOT).map(|m| m.1), Some(Layer::Overlay));
        debug_assert_eq!(meshes.get(TRAJECTORY_SLOT).map(|m| m.1), Some(Layer::Flat));
        self.renderer.set_meshes(&meshes);
        self.dirty = true;
        let frame = self.motion_frame();
        if let (Some(player), Some(frame)) = (self.motion.as_mut(), frame) {
            player.uploaded = Some(frame);
            self.timeline.show(player, frame);
            self.motion_frame_after_present = Some(frame);
        }
        Ok(())
    }

    /// Re-skins the body and moves the object to the motion's `frame`, in the existing buffers.
    fn upload_motion_frame(&mut self, frame: usize) -> Result<(), String> {
        let Some(player) = self.motion.as_mut() else {
            return Ok(());
        };
        let Some(pose) = player.motion.poses.get(frame) else {
            return Err(format!("the motion has no frame {frame}"));
        };
        let joints = self.body.forward_kinematics(pose).world_positions;
        let body = self
            .skinner
            .skin(&self.body, pose)
            .map_err(|e| format!("cannot pose the body: {e}"))?;
        self.renderer.update_vertices(BODY_SLOT, body)?;
        if self.show_skeleton {
            let skeleton = scene::skeleton_mesh(&joints, SKELETON_COLOR);
            self.renderer
                .update_vertices(SKELETON_SLOT, &skeleton.vertices)?;
        }
        if let (Some((_, shape)), Some(world_from_object)) = (
            &self.object,
            player.motion.intended_world_from_object.get(frame),
        ) {
            self.renderer
                .update_vertices(OBJECT_SLOT, &shape.vertices_at(world_from_object))?;
        }
        player.uploaded = Some(frame);
        if self.show_contacts {
            let contacts = self.contact_mesh(frame);
            self.renderer
                .set_mesh(CONTACT_SLOT, &contacts, Layer::Overlay)?;
        }
        let Some(player) = self.motion.as_mut() else {
            return Ok(());
        };
        self.timeline.show(player, frame);
        self.motion_frame_after_present = Some(frame);
        self.dirty = true;
        Ok(())
    }

    /// Plays `motion` with `object` (the plan's object) and its per-frame `contacts` (may be
    /// empty): frames the camera on it, uploads its first frame and sets the page's motion
    /// signals.
    fn install_motion(
        &mut self,
        object: &ObjectModel,
        spec: &ObjectSpec,
        motion: HumanMotion,
        contacts: Vec<FrameContacts>,
        autoplay: bool,
    ) -> Result<(), String> {
        let mut playback = Playback::new(motion.frame_count(), f64::from(FPS));
        playback.set_speed(self.timeline.chosen_speed());
        playback.set_looping(self.timeline.looping.checked());
        if autoplay {
            playback.play();
        }
        playback.advance(dom::now_s());
        if let Some((lo, hi)) = motion_view::motion_bounds(&motion, spec) {
            let (w, h) = self.renderer.size();
            self.home_camera = OrbitCamera::framing(lo, hi, w as f32 / h.max(1) as f32);
            self.camera = self.home_camera;
        }
        let pelvis_path = motion
            .poses
            .iter()
            .map(|pose| self.body.forward_kinematics(pose).world_positions[0])
            .collect();
        let object_centre = object.mesh.aabb().center();
        let object_path = motion
            .intended_world_from_object
            .iter()
            .map(|t| t.transform_point(object_centre))
            .collect();
        dom::set_body_data("motionFrames", &motion.frame_count().to_string());
        dom::set_body_data("motionSteps", &motion_view::step_list(&motion));
        dom::set_body_data("motionSpans", &motion_view::span_list(&motion));
        dom::set_body_data("motionFingerprint", &motion.fingerprint());
        self.object = Some((
            object.id.clone(),
            ObjectShape::new(&object.mesh, OBJECT_COLOR),
        ));
        self.motion = Some(MotionPlayer {
            motion,
            pelvis_path,
            object_path,
            contacts,
            object_samples: object.sample_points(),
            playback,
            uploaded: None,
        });
        if self.follow {
            self.set_follow(true);
        }
        self.rebuild_scene()
    }

    /// Plays a generated sequence with `object`: sets `data-sequence-fingerprint`,
    /// `data-contact-frames` and `window.interdreamerSequence` (the JSON, for the tests).
    /// Returns a status line.
    fn install_generated(
        &mut self,
        generated: pipeline::Generated,
        object: &ObjectModel,
        seed: u64,
        elapsed_ms: f64,
        autoplay: bool,
    ) -> Result<String, String> {
        if generated.motion.poses.is_empty() {
            return Err("the generated sequence has no frames".to_string());
        }
        let touching = generated
            .sequence
            .contacts
            .iter()
            .filter(|c| !c.human_vertices.is_empty())
            .count();
        let summary = format!(
            "Generated {} frames ({:.1} s), seed {seed}, in {elapsed_ms:.0} ms; the body touches the object in {touching} frames",
            generated.motion.frame_count(),
            generated.motion.duration_s()
        );
        dom::set_body_data("sequenceFingerprint", &generated.sequence.fingerprint());
        dom::set_body_data("contactFrames", &touching.to_string());
        let json = generated.sequence.to_json();
        dom::set_window_string("interdreamerSequence", &json);
        if let Some(link) = regenerate_url(&generated.sequence.prompt, generated.sequence.seed) {
            dom::set_body_data("regenerateUrl", &link);
        }
        self.history_pending = Some((
            NewEntry {
                prompt: generated.sequence.prompt.clone(),
                seed: generated.sequence.seed,
                object: generated.sequence.object.clone(),
                frames: generated.sequence.frame_count() as u32,
                created_ms: js_sys::Date::now(),
                thumbnail: String::new(),
            },
            json.clone(),
        ));
        self.sequence_json = Some(json);
        set_share_enabled(true);
        let spec = ObjectSpec::from_model(object);
        let fingerprint = generated.synthesis_fingerprint.clone();
        let contacts = generated.sequence.contacts.clone();
        self.install_motion(object, &spec, generated.motion, contacts, autoplay)?;
        // The synthesised motion's fingerprint (install_motion sets the played one's).
        dom::set_body_data("motionFingerprint", &fingerprint);
        Ok(summary)
    }
}

impl Viewer {
    /// Plays a stored sequence (a share link, a history entry) with its object: its prompt and
    /// seed fill the form (as text, never as HTML), its plan fills the card, and
    /// `data-sequence-fingerprint` is set. Stops any generation under way. Returns its frame
    /// count.
    fn show_sequence(
        &mut self,
        sequence: &Sequence,
        object: &ObjectModel,
        autoplay: bool,
    ) -> Result<usize, String> {
        if let Ok(text_box) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") {
            text_box.set_value(&sequence.prompt);
        }
        if let Ok(seed) = dom::element::<web_sys::HtmlInputElement>("seed") {
            seed.set_value(&sequence.seed.to_string());
        }
        dom::set_body_data("planObject", &sequence.plan.object);
        plan_card::show(&crate::plan_view::PlanView::new(&sequence.plan))?;
        self.motion_request = self.motion_request.wrapping_add(1);
        show_cancel(false);
        let spec = ObjectSpec::from_model(object);
        self.install_motion(
            object,
            &spec,
            sequence.to_motion(),
            sequence.contacts.clone(),
            autoplay,
        )?;
        dom::set_body_data("sequenceFingerprint", &sequence.fingerprint());
        let json = sequence.to_json();
        dom::set_window_string("interdreamerSequence", &json);
        self.sequence_json = Some(json);
        set_share_enabled(true);
        Ok(sequence.frame_count())
    }
}

thread_local! {
    /// The local history, opened on first use.
    static HISTORY: RefCell<Option<Rc<History>>> = const { RefCell::new(None) };
}

/// The local history (opened once).
async fn history() -> Result<Rc<History>, String> {
    if let Some(open) = HISTORY.with(|h| h.borrow().clone()) {
        return Ok(open);
    }
    let opened = Rc::new(History::open().await?);
    HISTORY.with(|h| *h.borrow_mut() = Some(opened.clone()));
    Ok(opened)
}

/// Lists the local history in its panel; a failure is said in the panel's note and in
/// `data-history-error`.
async fn refresh_history() {
    let listed = match history().await {
        Ok(h) => h.list().await,
        Err(e) => Err(e),
    };
    let shown = listed.and_then(|entries| history_panel::show(&entries, js_sys::Date::now()));
    if let Err(message) = shown {
        dom::set_text("history-empty", &message);
        dom::set_body_data("historyError", &message);
    }
}

/// Keeps a generation in the local history (pushing the oldest out past 50) and relists.
async fn keep_in_history(entry: NewEntry, json: String) {
    let kept = match history().await {
        Ok(h) => h.add(entry, &json).await,
        Err(e) => Err(e),
    };
    match kept {
        Ok(id) => dom::set_body_data("historyLast", &id.to_string()),
        Err(message) => {
            let message = format!("this generation was not kept in the local history: {message}");
            dom::set_body_data("historyError", &message);
            dom::set_text("status", &message);
        }
    }
    refresh_history().await;
}

/// A 160×90 JPEG `data:` URL of the canvas, cropped to fill. Called right after a frame is
/// presented, in the same task, while the canvas still holds it.
fn capture_thumbnail(source: &HtmlCanvasElement) -> Result<String, String> {
    const W: f64 = 160.0;
    const H: f64 = 90.0;
    let canvas: HtmlCanvasElement = dom::document()?
        .create_element("canvas")
        .map_err(|_| "cannot create a canvas")?
        .dyn_into()
        .map_err(|_| "not a canvas")?;
    canvas.set_width(W as u32);
    canvas.set_height(H as u32);
    let context: web_sys::CanvasRenderingContext2d = canvas
        .get_context("2d")
        .ok()
        .flatten()
        .ok_or("no 2D canvas")?
        .dyn_into()
        .map_err(|_| "not a 2D context")?;
    let (sw, sh) = (f64::from(source.width()), f64::from(source.height()));
    if sw < 1.0 || sh < 1.0 {
        return Err("the canvas is empty".to_string());
    }
    let scale = (W / sw).max(H / sh);
    let (cw, ch) = (W / scale, H / scale);
    context
        .draw_image_with_html_canvas_element_and_sw_and_sh_and_dx_and_dy_and_dw_and_dh(
            source,
            (sw - cw) / 2.0,
            (sh - ch) / 2.0,
            cw,
            ch,
            0.0,
            0.0,
            W,
            H,
        )
        .map_err(|_| "cannot draw the canvas")?;
    canvas
        .to_data_url_with_type_and_encoder_options("image/jpeg", &JsValue::from_f64(0.8))
        .map_err(|_| "cannot encode the thumbnail".to_string())
}

/// The History button and panel: shows and hides the panel, and opens or deletes an entry.
/// Opening sets `data-history-opened` to its id once it plays.
fn install_history(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let toggle: web_sys::HtmlButtonElement = dom::element("history-toggle")?;
    let t = toggle.clone();
    listen(&toggle.into(), "click", false, move |_: web_sys::Event| {
        let Ok(panel) = dom::element::<web_sys::HtmlElement>("history") else {
            return;
        };
        let open = panel.hidden();
        panel.set_hidden(!open);
        let _ = t.set_attribute("aria-expanded", if open { "true" } else { "false" });
        if open {
            wasm_bindgen_futures::spawn_local(refresh_history());
        }
    })?;
    let list: web_sys::EventTarget = dom::element::<web_sys::HtmlElement>("history-list")?.into();
    let v = viewer.clone();
    listen(&list, "click", false, move |event: web_sys::Event| {
        let Some((action, id)) = history_panel::clicked(&event) else {
            return;
        };
        let v = v.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let done = match action.as_str() {
                "delete" => delete_from_history(id).await,
                _ => open_from_history(&v, id).await,
            };
            if let Err(message) = done {
                dom::set_text("status", &message);
                dom::set_body_data("historyError", &message);
            }
        });
    })?;
    wasm_bindgen_futures::spawn_local(refresh_history());
    Ok(())
}

async fn delete_from_history(id: u32) -> Result<(), String> {
    history().await?.delete(id).await?;
    refresh_history().await;
    dom::set_text("status", "Removed from the history.");
    Ok(())
}

async fn open_from_history(viewer: &Rc<RefCell<Viewer>>, id: u32) -> Result<(), String> {
    let json = history()
        .await?
        .sequence(id)
        .await?
        .ok_or_else(|| "this history entry is gone".to_string())?;
    let sequence = Sequence::from_json(&json)
        .map_err(|e| format!("this history entry cannot be opened: {e}"))?;
    let object = load_object_model(&sequence.object).await?;
    let autoplay = dom::query_param("autoplay").as_deref() != Some("0");
    let frames = viewer
        .borrow_mut()
        .show_sequence(&sequence, &object, autoplay)?;
    dom::set_body_data("historyOpened", &id.to_string());
    dom::set_text(
        "status",
        &format!(
            "From your history: {frames} frames, seed {}.",
            sequence.seed
        ),
    );
    Ok(())
}

/// A body mesh to upload from skinned vertices and the render mesh's triangles.
fn scene_mesh(vertices: &[Vertex], indices: &[u32]) -> MeshData {
    MeshData {
        vertices: vertices.to_vec(),
        indices: indices.to_vec(),
    }
}

async fn load_body() -> Result<BodyModel, String> {
    let bytes = fetch::bytes("/assets/body.bin").await?;
    BodyModel::from_bytes(&bytes).map_err(|e| format!("the body asset is invalid: {e}"))
}

async fn load_object(id: &str) -> Result<TriMesh, String> {
    if object::by_id(id).is_none() {
        return Err(format!("unknown object `{id}`"));
    }
    let bytes = fetch::bytes(&format!("/assets/objects/{id}.idob")).await?;
    let asset =
        object::decode_asset(&bytes).map_err(|e| format!("the {id} asset is invalid: {e}"))?;
    if asset.id != id {
        return Err(format!("the {id} asset holds `{}`", asset.id));
    }
    Ok(asset.mesh)
}

/// A catalogue object with its exact SDF and surface samples, for the motion and the pipeline.
async fn load_object_model(id: &str) -> Result<ObjectModel, String> {
    if object::by_id(id).is_none() {
        return Err(format!("unknown object `{id}`"));
    }
    let bytes = fetch::bytes(&format!("/assets/objects/{id}.idob")).await?;
    ObjectModel::builtin(id, &bytes).map_err(|e| format!("the {id} asset is invalid: {e}"))
}

pub async fn run() -> Result<(), String> {
    dom::set_body_data("frameDrawn", "0");
    let canvas: HtmlCanvasElement = dom::element("viewport")?;
    let forced = match dom::query_param("backend").as_deref() {
        Some("webgl2") => Some(Tier::WebGl2),
        Some("webgpu") => Some(Tier::WebGpu),
        _ => None,
    };
    let gpu = match gpu::start(canvas, forced).await {
        Ok(gpu) => gpu,
        Err(message) => {
            dom::set_body_data("backend", "none");
            return Err(message);
        }
    };
    dom::set_body_data("backend", gpu.tier.name());
    dom::set_text(
        "backend-label",
        match gpu.tier {
            Tier::WebGpu => "WebGPU",
            Tier::WebGl2 => "WebGL2",
        },
    );
    let (width, height) = canvas_pixel_size(&gpu.canvas)?;
    let renderer = Renderer::new(gpu, width, height)?;
    let body = load_body().await?;
    let coloring = match dom::query_param("view").as_deref() {
        Some("parts") => BodyColoring::Parts,
        _ => BodyColoring::Skin,
    };
    if let Ok(toggle) = dom::element::<web_sys::HtmlInputElement>("show-parts") {
        toggle.set_checked(coloring == BodyColoring::Parts);
    }
    let skinner = BodySkinner::new(&body, coloring);
    let viewer = Rc::new(RefCell::new(Viewer {
        renderer,
        camera: OrbitCamera::default(),
        home_camera: OrbitCamera::default(),
        dirty: true,
        frames_presented: 0,
        drag_from: None,
        body: Rc::new(body),
        coloring,
        skinner,
        object: None,
        motion: None,
        motion_request: 0,
        world: None,
        contact_maps: PageContactMaps::default(),
        last_object: None,
        sequence_json: None,
        timeline: Timeline::find()?,
        signal_after_frame: None,
        motion_frame_after_present: None,
        follow: false,
        follow_snap: false,
        show_skeleton: false,
        show_trajectory: false,
        show_contacts: false,
        history_pending: None,
        last_tick_s: dom::now_s(),
        frame_stats: FrameStats::default(),
        last_present_s: None,
    }));
    viewer.borrow_mut().rebuild_scene()?;
    install_input(&viewer)?;
    install_prompt(&viewer)?;
    install_cancel(&viewer)?;
    install_share(&viewer)?;
    install_export(&viewer)?;
    install_seed(&viewer)?;
    install_examples(&viewer)?;
    install_debug_controls(&viewer)?;
    install_timeline(&viewer)?;
    install_view_toggles(&viewer)?;
    install_history(&viewer)?;
    install_keyboard(&viewer)?;
    wasm_bindgen_futures::spawn_local(async {
        check_server().await;
    });
    open_shared_link(&viewer);
    open_regenerate_link(&viewer);
    start_render_loop(viewer)?;
    Ok(())
}

/// The debug view: body-part colours and an object picker over the whole catalogue.
fn install_debug_controls(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let toggle: web_sys::HtmlInputElement = dom::element("show-parts")?;
    let v = viewer.clone();
    let t = toggle.clone();
    listen(&toggle.into(), "change", true, move |_: web_sys::Event| {
        let mut v = v.borrow_mut();
        v.coloring = if t.checked() {
            BodyColoring::Parts
        } else {
            BodyColoring::Skin
        };
        v.skinner = BodySkinner::new(&v.body, v.coloring);
        if let Err(message) = v.rebuild_scene() {
            dom::show_fatal(&message);
        }
        let shown = if t.checked() { "parts" } else { "skin" };
        v.signal_after_frame = Some(("bodyColoring", shown.to_string()));
    })?;

    let picker: web_sys::HtmlSelectElement = dom::element("object-picker")?;
    let doc = dom::document()?;
    for category in &object::CATEGORIES {
        let option: web_sys::HtmlOptionElement = doc
            .create_element("option")
            .map_err(|_| "cannot create an option")?
            .dyn_into()
            .map_err(|_| "not an option")?;
        option.set_value(category.id);
        option.set_text(&format!("{} ({})", category.display_name, category.id));
        picker
            .append_child(&option)
            .map_err(|_| "cannot fill the object picker")?;
    }
    let v = viewer.clone();
    let p = picker.clone();
    listen(&picker.into(), "change", true, move |_: web_sys::Event| {
        let id = p.value();
        let v = v.clone();
        wasm_bindgen_futures::spawn_local(async move {
            if id.is_empty() {
                let mut viewer = v.borrow_mut();
                viewer.object = None;
                if let Err(message) = viewer.rebuild_scene() {
                    dom::show_fatal(&message);
                }
                viewer.signal_after_frame = Some(("objectDrawn", String::new()));
                return;
            }
            match load_object(&id).await {
                Ok(mesh) => {
                    let mut viewer = v.borrow_mut();
                    viewer.object = Some((id.clone(), ObjectShape::new(&mesh, OBJECT_COLOR)));
                    if let Err(message) = viewer.rebuild_scene() {
                        dom::show_fatal(&message);
                    }
                    viewer.signal_after_frame = Some(("objectDrawn", id));
                }
                Err(message) => {
                    dom::set_text("status", &message);
                    dom::set_body_data("objectError", &message);
                }
            }
        });
    })
}

/// What the page knows of its server: whether it answered `/api/config`, and whether an LLM
/// planner is configured there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ServerState {
    /// Not asked yet, or it did not answer (offline, or the server is gone).
    Unreachable,
    Reachable {
        llm_planner: bool,
    },
}

thread_local! {
    static SERVER: std::cell::Cell<ServerState> = const { std::cell::Cell::new(ServerState::Unreachable) };
}

/// Asks `/api/config` and remembers the answer; sets `data-server` (`online` or `offline`)
/// and `data-llm-planner` (`1` or `0`) on `<body>`.
async fn check_server() -> ServerState {
    let state = match fetch::bytes("/api/config").await {
        Ok(bytes) => {
            let llm_planner = serde_json::from_slice::<serde_json::Value>(&bytes)
                .ok()
                .and_then(|v| v.get("llm_planner").and_then(|b| b.as_bool()))
                .unwrap_or(false);
            ServerState::Reachable { llm_planner }
        }
        Err(_) => ServerState::Unreachable,
    };
    SERVER.with(|s| s.set(state));
    let (server, llm) = match state {
        ServerState::Reachable { llm_planner } => ("online", llm_planner),
        ServerState::Unreachable => ("offline", false),
    };
    dom::set_body_data("server", server);
    dom::set_body_data("llmPlanner", if llm { "1" } else { "0" });
    state
}

/// Plans `text`: with the server's `/api/plan` when it has an LLM planner (it falls back to the
/// built-in planner itself when the LLM fails), else with the built-in planner in the page.
/// When the server stops answering, the built-in planner answers and the plan says why.
async fn plan_prompt(text: &str) -> Result<Plan, String> {
    let mut state = SERVER.with(|s| s.get());
    if state == ServerState::Unreachable {
        // It may be back (or this is the first generation before the startup check ended).
        state = check_server().await;
    }
    if state != (ServerState::Reachable { llm_planner: true }) {
        return interdreamer_core::plan::plan_builtin(text).map_err(|e| e.to_string());
    }
    let body = serde_json::json!({ "text": text }).to_string();
    match fetch::post_json("/api/plan", &body).await {
        Ok((200, answer)) => {
            let plan: Plan = serde_json::from_str(&answer)
                .map_err(|e| format!("the server's plan is not understood: {e}"))?;
            plan.validate().map_err(|e| e.to_string())?;
            Ok(plan)
        }
        Ok((status, answer)) if (400..500).contains(&status) => Err(api_error_message(&answer)
            .unwrap_or_else(|| format!("the planner refused the text (HTTP {status})"))),
        Ok((status, _)) => interdreamer_core::plan::plan_builtin(text)
            .map(|p| p.with_fallback_reason(format!("the server answered HTTP {status}")))
            .map_err(|e| e.to_string()),
        Err(_) => {
            SERVER.with(|s| s.set(ServerState::Unreachable));
            dom::set_body_data("server", "offline");
            interdreamer_core::plan::plan_builtin(text)
                .map(|p| {
                    p.with_fallback_reason(
                        "LLM planning is unavailable: the server cannot be reached",
                    )
                })
                .map_err(|e| e.to_string())
        }
    }
}

/// Asks the service worker (once it controls the page) to keep every catalogue object and its
/// contact maps, so that generation works offline with any object. Done once per page.
fn warm_offline_cache() {
    thread_local! {
        static WARMED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    if WARMED.with(|w| w.get()) {
        return;
    }
    let Some(controller) = dom::window()
        .ok()
        .and_then(|w| w.navigator().service_worker().controller())
    else {
        // Not in control yet (the first visit's first generation): next time.
        return;
    };
    let urls = js_sys::Array::new();
    for category in &object::CATEGORIES {
        urls.push(&JsValue::from_str(&format!(
            "/assets/objects/{}.idob",
            category.id
        )));
        urls.push(&JsValue::from_str(&format!(
            "/api/retrieval/{}",
            String::from(js_sys::encode_uri_component(category.id))
        )));
    }
    // The worker answers `{type: "warmed", kept, of}` once done: `data-offline-warm` becomes
    // `<kept>/<of>`.
    let on_answer =
        Closure::<dyn FnMut(web_sys::MessageEvent)>::new(|event: web_sys::MessageEvent| {
            let data = event.data();
            let field = |key: &str| {
                js_sys::Reflect::get(&data, &key.into())
                    .ok()
                    .and_then(|v| v.as_f64())
            };
            let warmed = js_sys::Reflect::get(&data, &"type".into())
                .ok()
                .and_then(|v| v.as_string())
                .is_some_and(|t| t == "warmed");
            if let (true, Some(kept), Some(of)) = (warmed, field("kept"), field("of")) {
                dom::set_body_data("offlineWarm", &format!("{kept}/{of}"));
            }
        });
    if let Ok(window) = dom::window() {
        window
            .navigator()
            .service_worker()
            .set_onmessage(Some(on_answer.as_ref().unchecked_ref()));
    }
    // Lives as long as the page (set once).
    on_answer.forget();
    let message = js_sys::Object::new();
    let set = |key: &str, value: &JsValue| js_sys::Reflect::set(&message, &key.into(), value);
    if set("type", &JsValue::from_str("warm")).is_ok()
        && set("urls", &urls).is_ok()
        && controller.post_message(&message).is_ok()
    {
        WARMED.with(|w| w.set(true));
        dom::set_body_data("offlineWarm", "asked");
    }
}

/// The message of an API error answer (`{"error":{"message":…}}`).
fn api_error_message(answer: &str) -> Option<String> {
    serde_json::from_str::<serde_json::Value>(answer)
        .ok()?
        .pointer("/error/message")?
        .as_str()
        .map(str::to_string)
}

/// Plans the prompt (see [`plan_prompt`]), shows the plan card, and starts synthesising its
/// motion.
fn generate_from_prompt(viewer: &Rc<RefCell<Viewer>>) {
    let Ok(text_box) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") else {
        return;
    };
    let text = text_box.value();
    let seed = match read_seed() {
        Ok(seed) => seed,
        Err(message) => {
            dom::set_text("status", &message);
            return;
        }
    };
    dom::remove_body_data("stageTimes");
    let viewer = viewer.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let mut stages = StageTimes::new();
        let started = dom::now_s();
        dom::set_text("progress", "planning…");
        let planned = plan_prompt(&text).await;
        stages.record("plan", (dom::now_s() - started) * 1000.0);
        show_stages(&stages, planned.is_ok().then_some("object"));
        let shown = match planned {
            Ok(plan) => {
                dom::set_body_data("planObject", &plan.object);
                let shown = plan_card::show(&crate::plan_view::PlanView::new(&plan));
                start_motion(&viewer, text, plan, seed, stages);
                shown
            }
            Err(error) => {
                dom::set_body_data("planObject", "");
                plan_card::show_error(&error)
            }
        };
        if let Err(message) = shown {
            dom::show_fatal(&message);
        }
    });
}

/// Loads the plan's object, synthesises the motion with `seed` and plays it, looping;
/// `?autoplay=0` leaves it paused on frame 0. `stages` (planning so far) gains the object load
/// and the synthesis, shown in the progress line and `data-stage-times`.
/// Sets `data-motion-frames`, `data-motion-steps` and `data-motion-spans` on `<body>` when it
/// is ready (and `data-motion-frame` each time a frame of it is presented), or
/// `data-motion-error` when it fails.
fn start_motion(
    viewer: &Rc<RefCell<Viewer>>,
    prompt: String,
    plan: Plan,
    seed: u64,
    mut stages: StageTimes,
) {
    let ticket = {
        let mut v = viewer.borrow_mut();
        v.motion_request = v.motion_request.wrapping_add(1);
        // The old motion stops where it is (the body keeps its pose) until the new one is ready.
        v.motion = None;
        v.sequence_json = None;
        v.motion_frame_after_present = None;
        v.timeline.clear("synthesising…");
        v.motion_request
    };
    for key in [
        "motionFrames",
        "motionFrame",
        "motionSteps",
        "motionSpans",
        "motionError",
        "sequenceFingerprint",
        "contactFrames",
        "quality",
        "qualityFailures",
        "generationCancelled",
        "regenerateUrl",
    ] {
        dom::remove_body_data(key);
    }
    dom::set_text("status", "Synthesising the motion…");
    let autoplay = dom::query_param("autoplay").as_deref() != Some("0");
    let viewer = viewer.clone();
    show_cancel(true);
    set_share_enabled(false);
    dom::remove_body_data("shareUrl");
    wasm_bindgen_futures::spawn_local(async move {
        let current = |viewer: &Rc<RefCell<Viewer>>| viewer.borrow().motion_request == ticket;
        let outcome =
            generate_in_slices(&viewer, &prompt, &plan, seed, &mut stages, &current).await;
        if !current(&viewer) {
            // Cancelled, or replaced by a newer request (which owns the page's signals now).
            return;
        }
        show_cancel(false);
        dom::remove_body_data("generationProgress");
        let (installed, body) = {
            let mut v = viewer.borrow_mut();
            let installed = outcome.and_then(|(generated, object, elapsed_ms)| {
                let checked = generated.clone();
                v.install_generated(generated, &object, seed, elapsed_ms, autoplay)
                    .map(|summary| (summary, checked, object))
            });
            if installed.is_err() {
                v.timeline.clear("no motion");
            }
            (installed, v.body.clone())
        };
        match installed {
            Ok((summary, generated, object)) => {
                dom::set_text("status", &summary);
                warm_offline_cache();
                // The quality gates cost about as much as the interaction stage: they follow
                // once the sequence plays.
                yield_to_page().await;
                if !current(&viewer) {
                    return;
                }
                let phrase = quality::check(&body, &object, &plan, &generated);
                dom::set_text("status", &format!("{summary}; {phrase}"));
            }
            Err(message) => {
                let message = format!("cannot generate the interaction: {message}");
                dom::set_text("status", &message);
                dom::set_body_data("motionError", &message);
            }
        }
    });
}

/// Longest stretch of pipeline work between two yields to the event loop, seconds.
const SLICE_S: f64 = 0.012;

/// Lets the event loop run (input, rendering) before going on.
async fn yield_to_page() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        if let Ok(window) = dom::window() {
            let _ = window.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, 0);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

/// The pipeline after planning, in slices of at most [`SLICE_S`] with yields between them, so
/// that the page keeps drawing and the Cancel button works: loads the object and the world
/// models (once), synthesises the motion, runs the interaction stage step by step (progress in
/// the progress line and `data-generation-progress`) and assembles the sequence. Stage times
/// are the work alone, without the yields. `current` says whether the request still stands;
/// when it does not, this returns early with an error nobody shows.
async fn generate_in_slices(
    viewer: &Rc<RefCell<Viewer>>,
    prompt: &str,
    plan: &Plan,
    seed: u64,
    stages: &mut StageTimes,
    current: &dyn Fn(&Rc<RefCell<Viewer>>) -> bool,
) -> Result<(pipeline::Generated, ObjectModel, f64), String> {
    let cancelled = || "cancelled".to_string();
    let started = dom::now_s();
    // The object: fetched and decoded, and its grid SDF built here (retrieval and refinement
    // query it), or the last generation's when it is the same.
    let cached = viewer
        .borrow()
        .last_object
        .as_ref()
        .filter(|o| o.id == plan.object)
        .cloned();
    let object = match cached {
        Some(object) => Ok(object),
        None => load_object_model(&plan.object).await.inspect(|o| {
            o.grid();
        }),
    };
    if let Ok(o) = &object {
        viewer.borrow_mut().last_object = Some(o.clone());
    }
    stages.record("object", (dom::now_s() - started) * 1000.0);
    show_stages(stages, object.is_ok().then_some("models"));
    let object = object?;
    // The world models: fetched once, then reused.
    let t = dom::now_s();
    let cached = viewer.borrow().world.clone();
    let models = match cached {
        Some(models) => models,
        None => {
            let models = Rc::new(PageWorldModels::load().await?);
            viewer.borrow_mut().world = Some(models.clone());
            models
        }
    };
    stages.record("models", (dom::now_s() - t) * 1000.0);
    if !current(viewer) {
        return Err(cancelled());
    }
    // The contact maps of this category: fetched once. Without them (the server is unreachable)
    // the object's pose at first contact is the motion's placement, and the progress line and
    // `data-retrieval` say so.
    let cached = viewer.borrow().contact_maps.cached(&object.id);
    let t = dom::now_s();
    let maps = match cached {
        Some(maps) => Ok(maps),
        None => match fetch_maps(&object.id).await {
            Ok(maps) => {
                viewer
                    .borrow_mut()
                    .contact_maps
                    .insert(&object.id, maps.clone());
                Ok(maps)
            }
            Err(e) => Err(e),
        },
    };
    let maps_fetch_s = dom::now_s() - t;
    if !current(viewer) {
        return Err(cancelled());
    }
    let body = viewer.borrow().body.clone();
    let world = models.world_models();
    // The core's driver sequences the stages; the page runs it in slices between frames.
    let mut run = pipeline::GenerationRun::new(
        prompt,
        seed,
        plan,
        &body,
        &object,
        maps.as_ref().ok().map(|m| m.as_ref()),
        world,
        OptimConfig::default(),
    );
    let mut work_s = 0.0;
    let mut stage_s = 0.0;
    while let Some(stage) = run.stage() {
        show_stages(stages, Some(stage.id()));
        let slice = dom::now_s();
        let mut ended = false;
        while !ended && dom::now_s() - slice < SLICE_S {
            ended = run.step().map_err(|e| e.to_string())?;
        }
        let spent = dom::now_s() - slice;
        work_s += spent;
        stage_s += spent;
        if ended {
            // The retrieval's time includes fetching the contact maps.
            let fetch_s = if stage == pipeline::Stage::Retrieval {
                maps_fetch_s
            } else {
                0.0
            };
            stages.record(stage.id(), (stage_s + fetch_s) * 1000.0);
            stage_s = 0.0;
            if stage == pipeline::Stage::Retrieval {
                match (&maps, run.retrieval().flatten()) {
                    (Err(e), _) => dom::set_body_data("retrieval", &format!("unavailable: {e}")),
                    (Ok(_), Some(r)) => dom::set_body_data("retrieval", &r.source),
                    (Ok(_), None) => dom::set_body_data("retrieval", "intended"),
                }
            }
        }
        if stage == pipeline::Stage::Interaction {
            let progress = run.progress();
            let (settled, frames) = (progress.settled_frames, progress.frames);
            dom::set_body_data("generationProgress", &format!("{settled}/{frames}"));
            dom::set_text(
                "progress",
                &format!(
                    "{} {}%",
                    stages.line(Some(stage.id())),
                    100 * settled / frames.max(1)
                ),
            );
        }
        if run.stage().is_some() {
            yield_to_page().await;
            if !current(viewer) {
                return Err(cancelled());
            }
        }
    }
    let generated = run.finish().map_err(|e| e.to_string())?;
    show_stages(stages, None);
    Ok((
        generated,
        object,
        (dom::now_s() - started).max(work_s) * 1000.0,
    ))
}

/// The regenerate link of `prompt` and `seed` on this page's origin, with this build's model
/// version.
fn regenerate_url(prompt: &str, seed: u64) -> Option<String> {
    let origin = dom::window().ok()?.location().origin().ok()?;
    Some(format!(
        "{origin}/#{}",
        crate::regenerate::fragment(prompt, seed, pipeline::MODEL_VERSION)
    ))
}

/// On a regenerate link (`#prompt=…&seed=…&v=…`), fills the form and generates. A link from
/// another model version fills the form but does not generate: it says that this version may
/// make a different sequence, and Generate makes it with this one. Sets
/// `data-regenerate-error` when the link is broken or from another version.
fn open_regenerate_link(viewer: &Rc<RefCell<Viewer>>) {
    let Some(location) = dom::window().ok().map(|w| w.location()) else {
        return;
    };
    if location.pathname().is_ok_and(|p| p.starts_with("/s/")) {
        return;
    }
    let Ok(hash) = location.hash() else {
        return;
    };
    let link = match crate::regenerate::parse(&hash) {
        Ok(Some(link)) => link,
        Ok(None) => return,
        Err(message) => {
            let message = format!("this regenerate link is broken: {message}");
            dom::set_text("status", &message);
            dom::set_body_data("regenerateError", &message);
            return;
        }
    };
    if let Ok(text_box) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") {
        text_box.set_value(&link.prompt);
    }
    if let Ok(seed) = dom::element::<web_sys::HtmlInputElement>("seed") {
        seed.set_value(&link.seed.to_string());
    }
    if link.version != pipeline::MODEL_VERSION {
        let message = format!(
            "this link was made by model version {}; this is version {}, which may generate a different sequence. Press Generate to make it with this version.",
            link.version,
            pipeline::MODEL_VERSION
        );
        dom::set_text("status", &message);
        dom::set_body_data("regenerateError", &message);
        return;
    }
    generate_from_prompt(viewer);
}

/// Enables or disables the buttons that act on the shown sequence (Share and the exports).
fn set_share_enabled(enabled: bool) {
    for id in [
        "share",
        "export-glb",
        "export-bvh",
        "export-npz",
        "export-json",
    ] {
        if let Ok(button) = dom::element::<web_sys::HtmlButtonElement>(id) {
            button.set_disabled(!enabled);
        }
    }
}

/// The file name of an export of `sequence`: `interdreamer-<object>-seed<seed>.<ext>`.
fn export_name(sequence: &Sequence, ext: &str) -> String {
    let object: String = sequence
        .object
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    format!("interdreamer-{object}-seed{}.{ext}", sequence.seed)
}

/// The export buttons: Export GLB writes the shown sequence as a GLB (the skinned, animated human
/// and the object, `interdreamer_core::export::glb`), BVH the human's motion and .npz the
/// SMPL-style arrays, each the same bytes as `interdreamer export`; Sequence JSON downloads the
/// document itself. Sets `data-export-bytes`.
fn install_export(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let glb: web_sys::EventTarget =
        dom::element::<web_sys::HtmlButtonElement>("export-glb")?.into();
    let v = viewer.clone();
    listen(&glb, "click", false, move |_: web_sys::Event| {
        let Some(json) = v.borrow().sequence_json.clone() else {
            return;
        };
        let v = v.clone();
        dom::set_text("status", "Exporting…");
        wasm_bindgen_futures::spawn_local(async move {
            let result = async {
                let sequence = Sequence::from_json(&json).map_err(|e| e.to_string())?;
                let cached = v
                    .borrow()
                    .last_object
                    .as_ref()
                    .filter(|o| o.id == sequence.object)
                    .cloned();
                let object = match cached {
                    Some(o) => o,
                    None => load_object_model(&sequence.object).await?,
                };
                let body = v.borrow().body.clone();
                let bytes = interdreamer_core::export::sequence_to_glb(&sequence, &body, &object)
                    .map_err(|e| e.to_string())?;
                let name = export_name(&sequence, "glb");
                dom::download(&bytes, "model/gltf-binary", &name)?;
                Ok::<_, String>((name, bytes.len()))
            }
            .await;
            match result {
                Ok((name, len)) => {
                    dom::set_body_data("exportBytes", &len.to_string());
                    dom::set_text(
                        "status",
                        &format!("Exported {name} ({:.1} MB).", len as f64 / 1e6),
                    );
                }
                Err(e) => dom::set_text("status", &format!("cannot export: {e}")),
            }
        });
    })?;
    type Make = fn(&Sequence, &BodyModel) -> Result<Vec<u8>, String>;
    let formats: [(&str, &str, &str, Make); 2] = [
        ("export-bvh", "bvh", "text/plain", |s, b| {
            interdreamer_core::export::sequence_to_bvh(s, b)
                .map(String::into_bytes)
                .map_err(|e| e.to_string())
        }),
        ("export-npz", "npz", "application/octet-stream", |s, _| {
            interdreamer_core::export::sequence_to_npz(s).map_err(|e| e.to_string())
        }),
    ];
    for (id, ext, mime, make) in formats {
        let button: web_sys::EventTarget = dom::element::<web_sys::HtmlButtonElement>(id)?.into();
        let v = viewer.clone();
        listen(&button, "click", false, move |_: web_sys::Event| {
            let Some(json) = v.borrow().sequence_json.clone() else {
                return;
            };
            let body = v.borrow().body.clone();
            let result = Sequence::from_json(&json)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    let bytes = make(&s, &body)?;
                    let name = export_name(&s, ext);
                    dom::download(&bytes, mime, &name)?;
                    Ok((name, bytes.len()))
                });
            match result {
                Ok((name, len)) => {
                    dom::set_body_data("exportBytes", &len.to_string());
                    dom::set_text(
                        "status",
                        &format!("Exported {name} ({:.1} KB).", len as f64 / 1e3),
                    );
                }
                Err(e) => dom::set_text("status", &format!("cannot export: {e}")),
            }
        })?;
    }
    let json_button: web_sys::EventTarget =
        dom::element::<web_sys::HtmlButtonElement>("export-json")?.into();
    let v = viewer.clone();
    listen(&json_button, "click", false, move |_: web_sys::Event| {
        let Some(json) = v.borrow().sequence_json.clone() else {
            return;
        };
        let name = Sequence::from_json(&json)
            .map(|s| export_name(&s, "json"))
            .unwrap_or_else(|_| "interdreamer-sequence.json".into());
        match dom::download(json.as_bytes(), "application/json", &name) {
            Ok(()) => dom::set_text("status", &format!("Downloaded {name}.")),
            Err(e) => dom::set_text("status", &format!("cannot download: {e}")),
        }
    })
}

/// The Share button: stores the shown sequence with `POST /api/share`, copies the link to the
/// clipboard when the browser allows it, and says which happened. Sets `data-share-url`.
fn install_share(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let button: web_sys::EventTarget = dom::element::<web_sys::HtmlButtonElement>("share")?.into();
    let v = viewer.clone();
    listen(&button, "click", false, move |_: web_sys::Event| {
        let Some(json) = v.borrow().sequence_json.clone() else {
            return;
        };
        set_share_enabled(false);
        dom::set_text("status", "Sharing…");
        wasm_bindgen_futures::spawn_local(async move {
            let message = match share_sequence(&json).await {
                Ok((link, copied)) => {
                    dom::set_body_data("shareUrl", &link);
                    let regenerate = dom::document()
                        .ok()
                        .and_then(|d| d.body())
                        .and_then(|b| b.dataset().get("regenerateUrl"))
                        .map(|r| format!(" · without the server, this link regenerates it: {r}"))
                        .unwrap_or_default();
                    if copied {
                        format!("Link copied: {link}{regenerate}")
                    } else {
                        format!("Share link (copy it from here): {link}{regenerate}")
                    }
                }
                Err(e) => format!("cannot share: {e}"),
            };
            dom::set_text("status", &message);
            set_share_enabled(true);
        });
    })
}

/// Posts the sequence; returns the absolute link and whether it reached the clipboard.
async fn share_sequence(json: &str) -> Result<(String, bool), String> {
    let (status, text) = fetch::post_json("/api/share", json)
        .await
        .map_err(|_| "sharing is unavailable: the server cannot be reached".to_string())?;
    if status != 201 {
        let reason = api_error_message(&text).unwrap_or_else(|| format!("HTTP {status}"));
        return Err(reason);
    }
    let url = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("url").and_then(|u| u.as_str()).map(str::to_string))
        .filter(|u| u.starts_with("/s/"))
        .ok_or_else(|| "the server's answer is not understood".to_string())?;
    let window = dom::window()?;
    let origin = window
        .location()
        .origin()
        .map_err(|_| "no page origin".to_string())?;
    let link = format!("{origin}{url}");
    let copied =
        wasm_bindgen_futures::JsFuture::from(window.navigator().clipboard().write_text(&link))
            .await
            .is_ok();
    Ok((link, copied))
}

/// Shows or hides the Cancel button (shown while a generation runs). It keeps its place in the
/// layout while hidden (`visibility`, not `display`), so that nothing moves when it appears.
fn show_cancel(shown: bool) {
    if let Ok(button) = dom::element::<web_sys::HtmlButtonElement>("cancel") {
        let _ = button
            .style()
            .set_property("visibility", if shown { "visible" } else { "hidden" });
        button.set_disabled(!shown);
    }
}

/// The Cancel button: drops the running generation (the page keeps what it showed before) and
/// says so.
fn install_cancel(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let button: web_sys::EventTarget = dom::element::<web_sys::HtmlButtonElement>("cancel")?.into();
    let v = viewer.clone();
    listen(&button, "click", false, move |_: web_sys::Event| {
        {
            let mut viewer = v.borrow_mut();
            viewer.motion_request = viewer.motion_request.wrapping_add(1);
            viewer.timeline.clear("cancelled");
        }
        show_cancel(false);
        dom::remove_body_data("generationProgress");
        dom::set_body_data("generationCancelled", "1");
        dom::set_text("progress", "");
        dom::set_text("status", "Generation cancelled.");
    })
}

/// On a share link (`/s/{id}`), loads the shared sequence and plays it: its prompt and seed fill
/// the form (as text, never as HTML) and its plan fills the card. Sets `data-shared-sequence` to
/// the id once it plays, or `data-motion-error` when it cannot be loaded.
fn open_shared_link(viewer: &Rc<RefCell<Viewer>>) {
    let path = dom::window()
        .ok()
        .and_then(|w| w.location().pathname().ok())
        .unwrap_or_default();
    let Some(id) = path
        .strip_prefix("/s/")
        .map(|s| s.trim_end_matches('/').to_string())
    else {
        return;
    };
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_alphanumeric()) {
        let message = "this share link is not valid".to_string();
        dom::set_text("status", &message);
        dom::set_body_data("motionError", &message);
        return;
    }
    dom::set_text("status", "Loading the shared sequence…");
    let autoplay = dom::query_param("autoplay").as_deref() != Some("0");
    let viewer = viewer.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let loaded = load_shared(&id).await;
        let mut v = viewer.borrow_mut();
        let result =
            loaded.and_then(|(sequence, object)| v.show_sequence(&sequence, &object, autoplay));
        match result {
            Ok(frames) => {
                dom::set_body_data("sharedSequence", &id);
                dom::set_text("status", &format!("Shared sequence: {frames} frames."));
            }
            Err(message) => {
                let message = format!("cannot open the shared sequence: {message}");
                v.timeline.clear("no motion");
                dom::set_text("status", &message);
                dom::set_body_data("motionError", &message);
            }
        }
    });
}

/// Fetches and checks a shared sequence and its object.
async fn load_shared(id: &str) -> Result<(Sequence, ObjectModel), String> {
    let bytes = fetch::bytes(&format!("/api/share/{id}")).await?;
    let text =
        String::from_utf8(bytes).map_err(|_| "the sequence is not UTF-8 text".to_string())?;
    let sequence = Sequence::from_json(&text).map_err(|e| e.to_string())?;
    let object = load_object_model(&sequence.object).await?;
    Ok((sequence, object))
}

fn install_prompt(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let form: web_sys::EventTarget = dom::element::<web_sys::HtmlElement>("prompt-form")?.into();
    let v = viewer.clone();
    listen(&form, "submit", false, move |e: web_sys::Event| {
        e.prevent_default();
        generate_from_prompt(&v);
    })
}

/// The timeline: play/pause, and the slider that scrubs (and pauses) the motion.
fn install_timeline(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let (play, scrub) = {
        let v = viewer.borrow();
        (v.timeline.play.clone(), v.timeline.scrub.clone())
    };
    let v = viewer.clone();
    listen(
        &play.into(),
        "click",
        true,
        move |_: web_sys::MouseEvent| {
            let mut guard = v.borrow_mut();
            let viewer = &mut *guard;
            if let Some(player) = viewer.motion.as_mut() {
                player.playback.toggle();
                player.playback.advance(dom::now_s());
                let frame = player.playback.frame();
                viewer.timeline.show(player, frame);
            }
        },
    )?;
    let v = viewer.clone();
    let slider = scrub.clone();
    listen(&scrub.into(), "input", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let value = slider.value_as_number();
        if let Some(player) = viewer.motion.as_mut()
            && value.is_finite()
        {
            player.playback.pause();
            player.playback.seek(value.round() as i64);
            let frame = player.playback.frame();
            viewer.timeline.show(player, frame);
            viewer.follow_snap = true;
            viewer.dirty = true;
        }
    })?;
    let (step_back, step_forward, speed, looping) = {
        let v = viewer.borrow();
        (
            v.timeline.step_back.clone(),
            v.timeline.step_forward.clone(),
            v.timeline.speed.clone(),
            v.timeline.looping.clone(),
        )
    };
    for (button, key) in [
        (step_back, TimelineKey::StepBack),
        (step_forward, TimelineKey::StepForward),
    ] {
        let v = viewer.clone();
        listen(
            &button.into(),
            "click",
            true,
            move |_: web_sys::MouseEvent| apply_timeline_key(&v, key),
        )?;
    }
    let v = viewer.clone();
    listen(&speed.into(), "change", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let speed = viewer.timeline.chosen_speed();
        if let Some(player) = viewer.motion.as_mut() {
            player.playback.set_speed(speed);
        }
        dom::set_body_data("playbackSpeed", &speed.to_string());
    })?;
    let v = viewer.clone();
    listen(&looping.into(), "change", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let looping = viewer.timeline.looping.checked();
        if let Some(player) = viewer.motion.as_mut() {
            player.playback.set_looping(looping);
        }
    })
}

/// Applies a timeline action (a key or a step button) to the motion being played.
fn apply_timeline_key(viewer: &Rc<RefCell<Viewer>>, key: TimelineKey) {
    let mut guard = viewer.borrow_mut();
    let viewer = &mut *guard;
    if let Some(player) = viewer.motion.as_mut() {
        let frame = key.apply(&mut player.playback);
        player.playback.advance(dom::now_s());
        viewer.timeline.show(player, frame);
        if key != TimelineKey::TogglePlay {
            viewer.follow_snap = true;
        }
        viewer.dirty = true;
    }
}

/// Whether a key press aimed at `target` belongs to that element rather than the timeline:
/// every key while typing (text boxes, the seed field, menus), the arrows, Home and End on the
/// slider (which moves itself with them), and Space on buttons and checkboxes (which it presses).
fn key_belongs_to_target(target: Option<web_sys::EventTarget>, key: TimelineKey) -> bool {
    let Some(element) = target.and_then(|t| t.dyn_into::<web_sys::Element>().ok()) else {
        return false;
    };
    if element
        .dyn_ref::<web_sys::HtmlElement>()
        .is_some_and(|e| e.is_content_editable())
    {
        return true;
    }
    match element.tag_name().to_ascii_uppercase().as_str() {
        "TEXTAREA" | "SELECT" => true,
        "INPUT" => {
            let kind = element
                .get_attribute("type")
                .unwrap_or_default()
                .to_ascii_lowercase();
            match kind.as_str() {
                "checkbox" | "radio" | "button" | "submit" | "reset" => {
                    key == TimelineKey::TogglePlay
                }
                // The slider moves itself with the arrows, Home and End; Space plays.
                "range" => key != TimelineKey::TogglePlay,
                _ => true,
            }
        }
        "BUTTON" => key == TimelineKey::TogglePlay,
        _ => false,
    }
}

/// Space plays or pauses, Left/Right step a frame, Home/End go to the first/last frame;
/// ignored while typing.
fn install_keyboard(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let window: web_sys::EventTarget = dom::window()?.into();
    let v = viewer.clone();
    listen(&window, "keydown", false, move |e: KeyboardEvent| {
        let modifier = e.ctrl_key() || e.alt_key() || e.meta_key();
        let Some(key) = TimelineKey::from_key(&e.key(), modifier) else {
            return;
        };
        if key_belongs_to_target(e.target(), key) || v.borrow().motion.is_none() {
            return;
        }
        // Keep Space and the arrows from scrolling the page.
        e.prevent_default();
        apply_timeline_key(&v, key);
    })
}

/// The seed in the seed field.
fn read_seed() -> Result<u64, String> {
    let field: web_sys::HtmlInputElement = dom::element("seed")?;
    seed::parse_seed(&field.value())
}

/// The seed field (starting from `?seed=`, else [`DEFAULT_MOTION_SEED`]) and the "new seed"
/// button, which draws the next seed from the current one and generates again.
fn install_seed(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let field: web_sys::HtmlInputElement = dom::element("seed")?;
    let initial = dom::query_param("seed")
        .and_then(|s| seed::parse_seed(&s).ok())
        .unwrap_or(DEFAULT_MOTION_SEED);
    field.set_value(&initial.to_string());
    let button: web_sys::HtmlButtonElement = dom::element("new-seed")?;
    let v = viewer.clone();
    listen(
        &button.into(),
        "click",
        true,
        move |_: web_sys::MouseEvent| {
            let previous = seed::parse_seed(&field.value()).unwrap_or(DEFAULT_MOTION_SEED);
            field.set_value(&seed::next_seed(previous).to_string());
            let has_prompt = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text")
                .is_ok_and(|t| !t.value().trim().is_empty());
            if has_prompt {
                generate_from_prompt(&v);
            }
        },
    )
}

/// The example prompt buttons: each fills the prompt box with its `data-prompt` and generates.
fn install_examples(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let group: web_sys::Element = dom::element("examples")?;
    let mut next = group.first_element_child();
    while let Some(button) = next {
        next = button.next_element_sibling();
        let Some(prompt) = button.get_attribute("data-prompt") else {
            continue;
        };
        let v = viewer.clone();
        listen(
            &button.into(),
            "click",
            true,
            move |_: web_sys::MouseEvent| {
                if let Ok(text) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") {
                    text.set_value(&prompt);
                }
                generate_from_prompt(&v);
            },
        )?;
    }
    Ok(())
}

/// The view toggles: follow camera, skeleton overlay, trajectories, contact points. Each sets
/// `data-view-follow`, `data-view-skeleton`, `data-view-trajectory` or `data-view-contacts`
/// (`1` or `0`) on `<body>` once a frame showing the change is presented.
fn install_view_toggles(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    for (id, key) in [
        ("follow-camera", "viewFollow"),
        ("show-skeleton", "viewSkeleton"),
        ("show-trajectory", "viewTrajectory"),
        ("show-contacts", "viewContacts"),
    ] {
        let toggle: web_sys::HtmlInputElement = dom::element(id)?;
        toggle.set_checked(false);
        let v = viewer.clone();
        let t = toggle.clone();
        listen(&toggle.into(), "change", true, move |_: web_sys::Event| {
            let mut v = v.borrow_mut();
            let on = t.checked();
            let rebuilt = match key {
                "viewFollow" => {
                    v.set_follow(on);
                    Ok(())
                }
                "viewSkeleton" => {
                    v.show_skeleton = on;
                    v.rebuild_scene()
                }
                "viewContacts" => {
                    v.show_contacts = on;
                    v.rebuild_scene()
                }
                _ => {
                    v.show_trajectory = on;
                    v.rebuild_scene()
                }
            };
            if let Err(message) = rebuilt {
                dom::show_fatal(&message);
            }
            v.dirty = true;
            v.signal_after_frame = Some((key, if on { "1" } else { "0" }.to_string()));
        })?;
    }
    Ok(())
}

/// Shows the stages run so far (and the one under way) in the progress line, and sets
/// `data-stage-times` on `<body>`.
fn show_stages(stages: &StageTimes, running: Option<&str>) {
    dom::set_text("progress", &stages.line(running));
    dom::set_body_data("stageTimes", &stages.signal());
}

fn canvas_pixel_size(canvas: &HtmlCanvasElement) -> Result<(u32, u32), String> {
    let ratio = dom::window()?.device_pixel_ratio().clamp(1.0, 3.0);
    let w = (f64::from(canvas.client_width()) * ratio).round() as u32;
    let h = (f64::from(canvas.client_height()) * ratio).round() as u32;
    Ok((w.max(1), h.max(1)))
}

fn listen<E: JsCast + wasm_bindgen::convert::FromWasmAbi + 'static>(
    target: &web_sys::EventTarget,
    event: &str,
    passive: bool,
    handler: impl FnMut(E) + 'static,
) -> Result<(), String> {
    let closure = Closure::<dyn FnMut(E)>::new(handler);
    let options = web_sys::AddEventListenerOptions::new();
    options.set_passive(passive);
    target
        .add_event_listener_with_callback_and_add_event_listener_options(
            event,
            closure.as_ref().unchecked_ref(),
            &options,
        )
        .map_err(|_| format!("cannot listen to {event}"))?;
    // The viewer lives as long as the page.
    closure.forget();
    Ok(())
}

fn install_input(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let canvas: web_sys::EventTarget = viewer.borrow().renderer.canvas().clone().into();
    let v = viewer.clone();
    listen(&canvas, "pointerdown", true, move |e: PointerEvent| {
        let mut v = v.borrow_mut();
        v.drag_from = Some((e.client_x() as f32, e.client_y() as f32));
        let _ = v.renderer.canvas().set_pointer_capture(e.pointer_id());
    })?;
    let v = viewer.clone();
    listen(&canvas, "pointermove", true, move |e: PointerEvent| {
        let mut v = v.borrow_mut();
        if let Some((x0, y0)) = v.drag_from {
            let (x, y) = (e.client_x() as f32, e.client_y() as f32);
            v.camera.drag(x - x0, y - y0);
            v.drag_from = Some((x, y));
            v.dirty = true;
        }
    })?;
    for end in ["pointerup", "pointercancel"] {
        let v = viewer.clone();
        listen(&canvas, end, true, move |_: PointerEvent| {
            v.borrow_mut().drag_from = None;
        })?;
    }
    let v = viewer.clone();
    listen(&canvas, "wheel", false, move |e: WheelEvent| {
        e.prevent_default();
        let mut v = v.borrow_mut();
        v.camera.zoom(e.delta_y() as f32);
        v.dirty = true;
    })?;
    let v = viewer.clone();
    listen(&canvas, "dblclick", true, move |_: web_sys::MouseEvent| {
        let mut v = v.borrow_mut();
        let follow = v.follow;
        v.set_follow(follow);
    })?;
    let window: web_sys::EventTarget = dom::window()?.into();
    let v = viewer.clone();
    listen(&window, "resize", true, move |_: web_sys::Event| {
        v.borrow_mut().dirty = true;
    })?;
    Ok(())
}

fn request_frame(callback: &Closure<dyn FnMut()>) {
    if let Ok(window) = dom::window() {
        let _ = window.request_animation_frame(callback.as_ref().unchecked_ref());
    }
}

/// The animation-frame callback, shared with itself so that it can request the next frame.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

fn start_render_loop(viewer: Rc<RefCell<Viewer>>) -> Result<(), String> {
    let slot: FrameCallback = Rc::new(RefCell::new(None));
    let slot_in_loop = slot.clone();
    *slot.borrow_mut() = Some(Closure::new(move || {
        tick(&viewer);
        if let Some(callback) = slot_in_loop.borrow().as_ref() {
            request_frame(callback);
        }
    }));
    if let Some(callback) = slot.borrow().as_ref() {
        request_frame(callback);
    }
    Ok(())
}

fn tick(viewer: &Rc<RefCell<Viewer>>) {
    let mut v = viewer.borrow_mut();
    if let Ok((w, h)) = canvas_pixel_size(v.renderer.canvas())
        && (w, h) != v.renderer.size()
    {
        v.renderer.resize(w, h);
        v.dirty = true;
    }
    let now = dom::now_s();
    let dt = (now - v.last_tick_s) as f32;
    v.last_tick_s = now;
    let viewer_state = &mut *v;
    let pending = viewer_state.motion.as_mut().and_then(|player| {
        let was_playing = player.playback.is_playing();
        let frame = player.playback.advance(now);
        if player.playback.is_playing() != was_playing {
            // Stopped on the last frame without looping: the button says Play again.
            viewer_state.timeline.show(player, frame);
        }
        (player.uploaded != Some(frame)).then_some(frame)
    });
    if let Some(frame) = pending
        && let Err(message) = v.upload_motion_frame(frame)
    {
        v.motion = None;
        v.timeline.clear("no motion");
        dom::set_body_data("motionError", &message);
        dom::set_text("status", &message);
    }
    // A pause ends the frame window: the interval across it is not a frame time.
    if !v.motion.as_ref().is_some_and(|p| p.playback.is_playing())
        && v.last_present_s.take().is_some()
    {
        v.frame_stats.reset();
    }
    if v.follow {
        let goal = v.follow_goal();
        let before = v.camera.target;
        if std::mem::take(&mut v.follow_snap) {
            v.camera.target = goal;
        } else {
            v.camera.follow(goal, dt);
        }
        if v.camera.target.distance(before) > 1e-5 {
            v.dirty = true;
        }
    }
    // Keep drawing until the drawn signal is out, then only when something changed.
    if !v.dirty && v.frames_presented >= FRAMES_BEFORE_DRAWN_SIGNAL {
        return;
    }
    let camera = v.camera;
    if v.renderer.render(&camera) {
        v.dirty = false;
        v.frames_presented = v.frames_presented.saturating_add(1);
        let playing = v.motion.as_ref().is_some_and(|p| p.playback.is_playing());
        if playing {
            let presented = dom::now_s();
            if let Some(previous) = v.last_present_s
                && let Some(summary) = v
                    .frame_stats
                    .record((presented - now) * 1000.0, (presented - previous) * 1000.0)
            {
                dom::set_body_data("frameStats", &summary.to_json());
            }
            v.last_present_s = Some(presented);
        }
        if let Some((key, value)) = v.signal_after_frame.take() {
            dom::set_body_data(key, &value);
        }
        if let Some(frame) = v.motion_frame_after_present.take() {
            dom::set_body_data("motionFrame", &frame.to_string());
        }
        if let Some((mut entry, json)) = v.history_pending.take() {
            // A missing thumbnail does not stop the entry from being kept.
            entry.thumbnail = capture_thumbnail(v.renderer.canvas()).unwrap_or_default();
            wasm_bindgen_futures::spawn_local(keep_in_history(entry, json));
        }
        if v.frames_presented == FRAMES_BEFORE_DRAWN_SIGNAL {
            dom::set_body_data("frameDrawn", "1");
        }
    }
}
