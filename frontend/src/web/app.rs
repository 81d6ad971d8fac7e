//! Start-up and the event and render loops.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use glam::Vec3;
use interdreamer_core::body::{BodyModel, JOINT_COUNT, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::{FPS, HumanMotion, ObjectSpec};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::sequence::{FrameContacts, Sequence};

use super::controls::{
    Timeline, install_input, install_keyboard, install_timeline, install_view_toggles,
};
use super::debug::install_debug_controls;
use super::dom;
use super::export::install_export;
use super::generation::{
    install_cancel, install_examples, install_prompt, install_seed, show_cancel,
};
use super::gpu::{self, Tier};
use super::history::NewEntry;
use super::loading::{load_body, scene_mesh};
use super::local_history::{install_history, keep_in_history, snapshot, thumbnail_of};
use super::plan_card;
use super::planning::check_server;
use super::renderer::{Layer, Renderer};
use super::sharing::{
    install_share, open_regenerate_link, open_shared_link, regenerate_url, set_share_enabled,
};
use super::stream::{self, PageWorker, Streaming};
use crate::camera::OrbitCamera;
use crate::frame_stats::FrameStats;
use crate::motion_view;
use crate::playback::Playback;
use crate::scene::{
    self, BodyColoring, BodySkinner, MeshData, OBJECT_TRAJECTORY_COLOR, ObjectShape,
    SKELETON_COLOR, TRAJECTORY_COLOR,
};

/// Where the object picker puts the object: beside the body, on its left.
pub(super) const OBJECT_PLACEMENT: Vec3 = Vec3::new(0.95, 0.0, 0.25);
/// Linear RGB of objects.
pub(super) const OBJECT_COLOR: [f32; 3] = [0.22, 0.42, 0.72];

/// Frames presented before the page says "frame drawn" (a WebGPU canvas may show nothing for the
/// very first presented frame in headless browsers).
pub(super) const FRAMES_BEFORE_DRAWN_SIGNAL: u32 = 3;

/// Seed of the motion synthesiser unless the page URL gives `?seed=`.
pub(super) const DEFAULT_MOTION_SEED: u64 = 1;

/// Mesh slots in the renderer: the body, the object (empty when none), the skeleton overlay,
/// the pelvis and object trajectories and the contact points (each empty while its toggle is
/// off).
pub(super) const BODY_SLOT: usize = 0;
pub(super) const OBJECT_SLOT: usize = 1;
pub(super) const SKELETON_SLOT: usize = 2;
pub(super) const TRAJECTORY_SLOT: usize = 3;
pub(super) const CONTACT_SLOT: usize = 4;

/// Width of the trajectory strip on the ground, metres.
pub(super) const TRAJECTORY_WIDTH: f32 = 0.05;
/// Height of the trajectory strip above the ground, metres (clear of the grid's depth).
pub(super) const TRAJECTORY_LIFT: f32 = 0.006;

/// A synthesised motion being played.
pub(super) struct MotionPlayer {
    pub(super) motion: HumanMotion,
    /// World position of the pelvis in each frame (the follow camera's goal, the trajectory).
    pub(super) pelvis_path: Vec<Vec3>,
    /// World position of the object's box centre in each frame (its trajectory).
    pub(super) object_path: Vec<Vec3>,
    /// What touches in each frame (empty when the motion has no contact labels).
    pub(super) contacts: Vec<FrameContacts>,
    /// The object's surface samples (object frame), which `contacts` index.
    pub(super) object_samples: Vec<Vec3>,
    pub(super) playback: Playback,
    /// The frame whose body and object are in the GPU buffers.
    pub(super) uploaded: Option<usize>,
}

pub(super) struct Viewer {
    pub(super) renderer: Renderer,
    pub(super) camera: OrbitCamera,
    /// Where a double-click puts the camera: the default view, or the view framing the motion.
    pub(super) home_camera: OrbitCamera,
    pub(super) dirty: bool,
    pub(super) frames_presented: u32,
    pub(super) drag_from: Option<(f32, f32)>,
    pub(super) body: Rc<BodyModel>,
    pub(super) coloring: BodyColoring,
    pub(super) skinner: BodySkinner,
    /// The object shown (by the picker or the motion): its id and shape in the object frame.
    pub(super) object: Option<(String, ObjectShape)>,
    /// The motion being played, if one was generated.
    pub(super) motion: Option<MotionPlayer>,
    /// Counts motion requests; a finished synthesis is used only while it is the newest.
    pub(super) motion_request: u64,
    /// The generation worker (the pipeline after planning runs there).
    pub(super) worker: Option<PageWorker>,
    /// The generation under way, if any.
    pub(super) generation: Option<Streaming>,
    /// The object of the last generation, for the next one.
    pub(super) last_object: Option<ObjectModel>,
    /// The sequence shown (generated or opened from a link), as JSON, for the Share button.
    pub(super) sequence_json: Option<String>,
    pub(super) timeline: Timeline,
    /// A `data-*` value to set on `<body>` once the next frame is presented.
    pub(super) signal_after_frame: Option<(&'static str, String)>,
    /// The motion frame to report in `data-motion-frame` once the next frame is presented.
    pub(super) motion_frame_after_present: Option<usize>,
    /// Follow mode: the camera target follows the pelvis (else the fixed framing).
    pub(super) follow: bool,
    /// Put the follow camera straight on the pelvis next tick (after a seek), not smoothly.
    pub(super) follow_snap: bool,
    /// Whether the skeleton overlay, the trajectories and the contact points are drawn.
    pub(super) show_skeleton: bool,
    pub(super) show_trajectory: bool,
    pub(super) show_contacts: bool,
    /// A generation to keep in the local history once its first frame is presented (the
    /// thumbnail is taken from that frame).
    pub(super) history_pending: Option<(NewEntry, String)>,
    /// The page clock at the last tick, seconds.
    pub(super) last_tick_s: f64,
    /// Work and present intervals of the frames presented while a motion plays, written to
    /// `data-frame-stats` a window at a time (the playback benchmark reads it).
    pub(super) frame_stats: FrameStats,
    /// The page clock at the last present during playback, seconds (`None` when not playing).
    pub(super) last_present_s: Option<f64>,
}

impl Viewer {
    /// The motion frame whose pose is shown (the playback position), if a motion is loaded.
    pub(super) fn motion_frame(&self) -> Option<usize> {
        self.motion.as_ref().map(|p| p.playback.frame())
    }

    /// The body pose to draw: the motion's pose at the playback position, else the rest pose.
    pub(super) fn current_pose(&self) -> Pose {
        self.motion
            .as_ref()
            .and_then(|p| p.motion.poses.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(Pose::rest)
    }

    /// Where the object is drawn: its intended pose in the motion's current frame, else beside
    /// the body.
    pub(super) fn current_world_from_object(&self) -> RigidTransform {
        self.motion
            .as_ref()
            .and_then(|p| p.motion.intended_world_from_object.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(|| RigidTransform::from_translation(OBJECT_PLACEMENT))
    }

    /// World positions of the 24 joints in the pose drawn.
    pub(super) fn current_joints(&self) -> [Vec3; JOINT_COUNT] {
        self.body
            .forward_kinematics(&self.current_pose())
            .world_positions
    }

    /// Where the follow camera aims: the pelvis in the frame shown.
    pub(super) fn follow_goal(&self) -> Vec3 {
        self.motion
            .as_ref()
            .and_then(|p| p.pelvis_path.get(p.playback.frame()))
            .copied()
            .unwrap_or_else(|| self.current_joints()[0])
    }

    /// Switches between the follow camera and the fixed framing.
    pub(super) fn set_follow(&mut self, follow: bool) {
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
    pub(super) fn contact_mesh(&self, frame: usize) -> MeshData {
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
    pub(super) fn rebuild_scene(&mut self) -> Result<(), String> {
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
    pub(super) fn upload_motion_frame(&mut self, frame: usize) -> Result<(), String> {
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

    /// Plays `motion` with `object` (the plan's object, `None` for a plan without one) and its
    /// per-frame `contacts` (may be empty): frames the camera on it, uploads its first frame and
    /// sets the page's motion signals.
    pub(super) fn install_motion(
        &mut self,
        object: Option<&ObjectModel>,
        spec: &ObjectSpec,
        motion: HumanMotion,
        contacts: Vec<FrameContacts>,
        autoplay: bool,
    ) -> Result<(), String> {
        publish_motion_signals(&motion, &motion.fingerprint());
        self.install_player(object, spec, motion, contacts, autoplay, true)
    }

    /// [`Self::install_motion`] without the page's motion signals (a motion still being
    /// generated); `frame_camera` says whether the camera frames it.
    pub(super) fn install_player(
        &mut self,
        object: Option<&ObjectModel>,
        spec: &ObjectSpec,
        motion: HumanMotion,
        contacts: Vec<FrameContacts>,
        autoplay: bool,
        frame_camera: bool,
    ) -> Result<(), String> {
        let mut playback = Playback::new(motion.frame_count(), f64::from(FPS));
        playback.set_speed(self.timeline.chosen_speed());
        playback.set_looping(self.timeline.looping.checked());
        if autoplay {
            playback.play();
        }
        playback.advance(dom::now_s());
        if frame_camera && let Some((lo, hi)) = motion_view::motion_bounds(&motion, spec) {
            let (w, h) = self.renderer.size();
            self.home_camera = OrbitCamera::framing(lo, hi, w as f32 / h.max(1) as f32);
            self.camera = self.home_camera;
        }
        let pelvis_path = motion
            .poses
            .iter()
            .map(|pose| self.body.forward_kinematics(pose).world_positions[0])
            .collect();
        let object_path = match object {
            Some(object) => {
                let object_centre = object.mesh.aabb().center();
                motion
                    .intended_world_from_object
                    .iter()
                    .map(|t| t.transform_point(object_centre))
                    .collect()
            }
            None => Vec::new(),
        };
        self.object = object.map(|o| (o.id.clone(), ObjectShape::new(&o.mesh, OBJECT_COLOR)));
        self.motion = Some(MotionPlayer {
            motion,
            pelvis_path,
            object_path,
            contacts,
            object_samples: object.map_or_else(Vec::new, ObjectModel::sample_points),
            playback,
            uploaded: None,
        });
        if self.follow {
            self.set_follow(true);
        }
        self.rebuild_scene()
    }

    /// The page's state and signals for a generated sequence: `data-sequence-fingerprint`,
    /// `data-contact-frames`, `window.interdreamerSequence` (the JSON, for the tests), the
    /// regenerate link, Share, and the history entry kept once the next frame is presented.
    /// Returns the status line.
    pub(super) fn publish_generated(&mut self, facts: GeneratedFacts) -> String {
        let touches = if facts.object.is_some() {
            format!("the body touches the object in {} frames", facts.touching)
        } else {
            "no object".to_string()
        };
        let summary = format!(
            "Generated {} frames ({:.1} s), seed {}, in {:.0} ms; {touches}",
            facts.frames,
            facts.frames as f32 / FPS as f32,
            facts.seed,
            facts.elapsed_ms,
        );
        dom::set_body_data("sequenceFingerprint", &facts.fingerprint);
        dom::set_body_data("contactFrames", &facts.touching.to_string());
        dom::set_window_string("interdreamerSequence", &facts.json);
        if let Some(link) = regenerate_url(&facts.prompt, facts.seed) {
            dom::set_body_data("regenerateUrl", &link);
        }
        self.history_pending = Some((
            NewEntry {
                prompt: facts.prompt,
                seed: facts.seed,
                object: facts.object.unwrap_or_default(),
                frames: facts.frames as u32,
                created_ms: js_sys::Date::now(),
                thumbnail: String::new(),
            },
            facts.json.clone(),
        ));
        self.sequence_json = Some(facts.json);
        set_share_enabled(true);
        summary
    }
}

/// What the page shows of a generated sequence besides its frames.
pub(super) struct GeneratedFacts {
    /// The sequence JSON and its fingerprint.
    pub(super) json: String,
    pub(super) fingerprint: String,
    pub(super) prompt: String,
    pub(super) seed: u64,
    /// The object's id, `None` without one.
    pub(super) object: Option<String>,
    pub(super) frames: usize,
    /// Frames in which the body touches the object.
    pub(super) touching: usize,
    /// The time it took, milliseconds.
    pub(super) elapsed_ms: f64,
}

/// `data-motion-frames`, `data-motion-steps`, `data-motion-spans` and `data-motion-fingerprint`
/// (`fingerprint`: of a generated motion, the synthesised motion's) of a motion played.
pub(super) fn publish_motion_signals(motion: &HumanMotion, fingerprint: &str) {
    dom::set_body_data("motionFrames", &motion.frame_count().to_string());
    dom::set_body_data("motionSteps", &motion_view::step_list(motion));
    dom::set_body_data("motionSpans", &motion_view::span_list(motion));
    dom::set_body_data("motionFingerprint", fingerprint);
}

impl Viewer {
    /// Plays a stored sequence (a share link, a history entry) with its object: its prompt and
    /// seed fill the form (as text, never as HTML), its plan fills the card, and
    /// `data-sequence-fingerprint` is set. Stops any generation under way. Returns its frame
    /// count.
    pub(super) fn show_sequence(
        &mut self,
        sequence: &Sequence,
        object: Option<&ObjectModel>,
        autoplay: bool,
    ) -> Result<usize, String> {
        if let Ok(text_box) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") {
            text_box.set_value(&sequence.prompt);
        }
        if let Ok(seed) = dom::element::<web_sys::HtmlInputElement>("seed") {
            seed.set_value(&sequence.seed.to_string());
        }
        dom::set_body_data("planObject", sequence.plan.object_id());
        plan_card::show(&crate::plan_view::PlanView::new(&sequence.plan))?;
        self.motion_request = self.motion_request.wrapping_add(1);
        self.generation = None;
        show_cancel(false);
        let spec = object.map_or_else(ObjectSpec::body_only, ObjectSpec::from_model);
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
        worker: None,
        generation: None,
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
    // Without a worker the page still shows shared sequences; Generate then says why it cannot.
    match stream::spawn(&viewer) {
        Ok(worker) => viewer.borrow_mut().worker = Some(worker),
        Err(message) => web_sys::console::error_1(&message.into()),
    }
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

pub(super) fn canvas_pixel_size(canvas: &HtmlCanvasElement) -> Result<(u32, u32), String> {
    let ratio = dom::window()?.device_pixel_ratio().clamp(1.0, 3.0);
    let w = (f64::from(canvas.client_width()) * ratio).round() as u32;
    let h = (f64::from(canvas.client_height()) * ratio).round() as u32;
    Ok((w.max(1), h.max(1)))
}

pub(super) fn listen<E: JsCast + wasm_bindgen::convert::FromWasmAbi + 'static>(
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

pub(super) fn request_frame(callback: &Closure<dyn FnMut()>) {
    if let Ok(window) = dom::window() {
        let _ = window.request_animation_frame(callback.as_ref().unchecked_ref());
    }
}

/// The animation-frame callback, shared with itself so that it can request the next frame.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

pub(super) fn start_render_loop(viewer: Rc<RefCell<Viewer>>) -> Result<(), String> {
    let slot: FrameCallback = Rc::new(RefCell::new(None));
    let slot_in_loop = slot.clone();
    *slot.borrow_mut() = Some(Closure::new(move || {
        let started = dom::now_s();
        tick(&viewer);
        stream::note_frame_work(&mut viewer.borrow_mut(), (dom::now_s() - started) * 1000.0);
        if let Some(callback) = slot_in_loop.borrow().as_ref() {
            request_frame(callback);
        }
    }));
    if let Some(callback) = slot.borrow().as_ref() {
        request_frame(callback);
    }
    Ok(())
}

pub(super) fn tick(viewer: &Rc<RefCell<Viewer>>) {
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
        stream::note_presented(&mut v);
        if let Some((mut entry, json)) = v.history_pending.take() {
            // A missing thumbnail does not stop the entry from being kept.
            let snapshot = snapshot(v.renderer.canvas());
            wasm_bindgen_futures::spawn_local(async move {
                if let Ok(snapshot) = snapshot {
                    entry.thumbnail = thumbnail_of(snapshot).await.unwrap_or_default();
                }
                keep_in_history(entry, json).await;
            });
        }
        if v.frames_presented == FRAMES_BEFORE_DRAWN_SIGNAL {
            dom::set_body_data("frameDrawn", "1");
        }
    }
}
