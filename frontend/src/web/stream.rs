//! The page's side of the generation worker ([`super::worker`]): starts it, sends it requests,
//! and turns its messages into what the page shows. Frames play as soon as they are final
//! (streaming), the scrub bar's readout says how far generation has got, and the finished
//! sequence replaces the streamed frames where the playhead is.

use std::cell::RefCell;
use std::rc::Rc;

use interdreamer_core::motion::{HumanMotion, MotionSource, ObjectSpec};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::plan::Plan;
use wasm_bindgen::JsCast;

use super::app::{GeneratedFacts, Viewer, listen, publish_motion_signals};
use super::dom;
use super::generation::{show_cancel, show_stages};
use super::planning::warm_offline_cache;
use super::quality;
use crate::frame_stats::quantile;
use crate::stages::StageTimes;
use crate::worker_wire::{FromWorker, ToWorker, steps_from_wire, unpack_contacts, unpack_frames};

/// The worker and what waits for it to listen.
pub(super) struct PageWorker {
    worker: web_sys::Worker,
    ready: bool,
    /// A request made before the worker listened.
    queued: Option<String>,
}

/// A generation under way: what the page needs to show its messages.
pub(super) struct Streaming {
    pub(super) ticket: u64,
    prompt: String,
    plan: Plan,
    seed: u64,
    object: Option<ObjectModel>,
    autoplay: bool,
    /// Planning's time, which the page measured.
    plan_ms: f64,
    /// When Generate was pressed (the page clock, seconds).
    requested_s: f64,
    /// Whether a streamed frame has been presented yet.
    first_frame_shown: bool,
    /// The status line once the sequence is installed (the quality phrase follows it).
    summary: Option<String>,
    /// The page's work in each animation frame while this runs, milliseconds.
    pub(super) frame_work_ms: Vec<f64>,
    /// Message handling since the last animation frame, milliseconds.
    pub(super) handler_ms: f64,
}

impl Streaming {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        ticket: u64,
        prompt: String,
        plan: Plan,
        seed: u64,
        object: Option<ObjectModel>,
        autoplay: bool,
        plan_ms: f64,
        requested_s: f64,
    ) -> Self {
        Self {
            ticket,
            prompt,
            plan,
            seed,
            object,
            autoplay,
            plan_ms,
            requested_s,
            first_frame_shown: false,
            summary: None,
            frame_work_ms: Vec::new(),
            handler_ms: 0.0,
        }
    }

    /// Planning's time and the worker's stage times.
    fn stage_times(&self, worker: &[(String, f64)]) -> StageTimes {
        let mut stages = StageTimes::new();
        stages.record("plan", self.plan_ms);
        for (stage, ms) in worker {
            stages.record(stage, *ms);
        }
        stages
    }
}

/// Starts a worker on the module the page runs (`window.interdreamerWorkerUrl`, set by the boot
/// script) and routes its messages to `viewer`.
pub(super) fn spawn(viewer: &Rc<RefCell<Viewer>>) -> Result<PageWorker, String> {
    let window = dom::window()?;
    let url = js_sys::Reflect::get(&window, &"interdreamerWorkerUrl".into())
        .ok()
        .and_then(|u| u.as_string())
        .ok_or("the boot script named no generation worker")?;
    let options = web_sys::WorkerOptions::new();
    options.set_type(web_sys::WorkerType::Module);
    let worker = web_sys::Worker::new_with_options(&url, &options)
        .map_err(|_| "the generation worker cannot start".to_string())?;
    let target: &web_sys::EventTarget = worker.as_ref();
    let v = viewer.clone();
    listen(target, "message", false, move |e: web_sys::MessageEvent| {
        receive(&v, &e);
    })?;
    let v = viewer.clone();
    listen(target, "error", false, move |e: web_sys::ErrorEvent| {
        let message = format!("the generation worker failed: {}", e.message());
        web_sys::console::error_1(&message.clone().into());
        // A worker that ran and then failed (a trap) starts again; one that never started (its
        // script cannot load) is not retried in a loop.
        let had_started = v.borrow().worker.as_ref().is_some_and(|w| w.ready);
        fail(&v, &message);
        if had_started {
            restart(&v);
        }
    })?;
    Ok(PageWorker {
        worker,
        ready: false,
        queued: None,
    })
}

/// Sends `request` to the worker (once it listens).
pub(super) fn send(viewer: &Rc<RefCell<Viewer>>, request: &ToWorker) -> Result<(), String> {
    let mut v = viewer.borrow_mut();
    let Some(worker) = v.worker.as_mut() else {
        return Err("the generation worker is not running".into());
    };
    let text = request.to_json();
    if worker.ready {
        worker
            .worker
            .post_message(&text.into())
            .map_err(|_| "cannot reach the generation worker".to_string())
    } else {
        worker.queued = Some(text);
        Ok(())
    }
}

/// Stops the worker's work at once (Cancel) and starts a fresh one, which loads the body again
/// (and the world models with its first object).
pub(super) fn restart(viewer: &Rc<RefCell<Viewer>>) {
    if let Some(old) = viewer.borrow_mut().worker.take() {
        old.worker.terminate();
    }
    match spawn(viewer) {
        Ok(worker) => viewer.borrow_mut().worker = Some(worker),
        Err(message) => web_sys::console::error_1(&message.into()),
    }
}

fn receive(viewer: &Rc<RefCell<Viewer>>, event: &web_sys::MessageEvent) {
    let started = dom::now_s();
    let data = event.data();
    let json = js_sys::Reflect::get(&data, &"json".into())
        .ok()
        .and_then(|j| j.as_string());
    let frames: Vec<f32> = js_sys::Reflect::get(&data, &"frames".into())
        .ok()
        .and_then(|f| f.dyn_into::<js_sys::Float32Array>().ok())
        .map(|f| f.to_vec())
        .unwrap_or_default();
    let contacts: Vec<u32> = js_sys::Reflect::get(&data, &"contacts".into())
        .ok()
        .and_then(|f| f.dyn_into::<js_sys::Uint32Array>().ok())
        .map(|f| f.to_vec())
        .unwrap_or_default();
    let message = match json.as_deref().map(FromWorker::from_json) {
        Some(Ok(message)) => message,
        Some(Err(e)) => {
            web_sys::console::error_1(&e.into());
            return;
        }
        None => return,
    };
    handle(viewer, message, &frames, &contacts);
    if let Some(g) = viewer.borrow_mut().generation.as_mut() {
        g.handler_ms += (dom::now_s() - started) * 1000.0;
    }
}

/// Whether `ticket` is the generation under way.
fn is_current(viewer: &Rc<RefCell<Viewer>>, ticket: u64) -> bool {
    viewer
        .borrow()
        .generation
        .as_ref()
        .is_some_and(|g| g.ticket == ticket)
}

fn handle(viewer: &Rc<RefCell<Viewer>>, message: FromWorker, frames: &[f32], contacts: &[u32]) {
    match message {
        FromWorker::Ready => {
            let mut v = viewer.borrow_mut();
            if let Some(worker) = v.worker.as_mut() {
                worker.ready = true;
                if let Some(text) = worker.queued.take()
                    && worker.worker.post_message(&text.into()).is_err()
                {
                    drop(v);
                    fail(viewer, "cannot reach the generation worker");
                }
            }
        }
        FromWorker::Stages {
            ticket,
            stages,
            running,
            settled,
            frames: total,
        } if is_current(viewer, ticket) => {
            let times = match viewer.borrow().generation.as_ref() {
                Some(g) => g.stage_times(&stages),
                None => return,
            };
            show_stages(&times, running.as_deref());
            if running.as_deref() == Some("interaction") {
                dom::set_body_data("generationProgress", &format!("{settled}/{total}"));
                dom::set_text(
                    "progress",
                    &format!(
                        "{} {}%",
                        times.line(running.as_deref()),
                        100 * settled / total.max(1)
                    ),
                );
            }
        }
        FromWorker::Retrieval { ticket, source } if is_current(viewer, ticket) => {
            dom::set_body_data("retrieval", &source);
        }
        FromWorker::Motion {
            ticket,
            frames: count,
            steps,
            settled,
        } if is_current(viewer, ticket) => {
            if let Err(message) = start_stream(viewer, count, &steps, settled, frames) {
                fail(viewer, &message);
            }
        }
        FromWorker::Frames {
            ticket,
            start,
            count,
        } if is_current(viewer, ticket) => {
            if let Err(message) = extend_stream(viewer, start, count, frames) {
                fail(viewer, &message);
            }
        }
        FromWorker::Done {
            ticket,
            sequence,
            frames: count,
            fingerprint,
            synthesis_fingerprint,
            elapsed_ms,
        } if is_current(viewer, ticket) => {
            let done = Done {
                json: sequence,
                frames: count,
                fingerprint,
                synthesis_fingerprint,
                elapsed_ms,
            };
            if let Err(message) = finish(viewer, done, contacts) {
                fail(viewer, &message);
            }
        }
        FromWorker::Quality {
            ticket,
            verdict,
            failures,
            phrase,
        } if is_current(viewer, ticket) => {
            let Some(g) = viewer.borrow_mut().generation.take() else {
                return;
            };
            quality::publish(&verdict, &failures);
            // Appended to the summary unless the status line says something newer by now (a
            // share link, an export).
            let shown = dom::element::<web_sys::HtmlElement>("status")
                .ok()
                .and_then(|e| e.text_content());
            if let Some(summary) = &g.summary
                && shown.as_deref() == Some(summary.as_str())
            {
                dom::set_text("status", &format!("{summary}; {phrase}"));
            }
        }
        FromWorker::Failed { ticket, message } if is_current(viewer, ticket) => {
            fail(viewer, &message);
        }
        // An answer to a request that was cancelled or replaced.
        _ => {}
    }
}

/// The motion exists: plays its final frames from now on, waiting at the last one.
fn start_stream(
    viewer: &Rc<RefCell<Viewer>>,
    count: usize,
    steps: &[[usize; 3]],
    settled: usize,
    data: &[f32],
) -> Result<(), String> {
    let (poses, path) = unpack_frames(data, count)?;
    let mut guard = viewer.borrow_mut();
    let v = &mut *guard;
    let Some(g) = v.generation.as_mut() else {
        return Ok(());
    };
    let steps = steps_from_wire(steps, &g.plan)?;
    let motion = HumanMotion {
        world_from_object_rest: path.first().copied().unwrap_or_default(),
        intended_world_from_object: path,
        poses,
        steps,
        contacts: Vec::new(),
        source: MotionSource::Builtin { seed: g.seed },
    };
    let object = g.object.clone();
    let autoplay = g.autoplay;
    let spec = object
        .as_ref()
        .map_or_else(ObjectSpec::body_only, ObjectSpec::from_model);
    v.install_player(object.as_ref(), &spec, motion, Vec::new(), autoplay, true)?;
    if let Some(player) = v.motion.as_mut() {
        player.playback.set_available(settled);
        v.timeline.show(player, player.playback.frame());
    }
    dom::set_body_data("streamedFrames", &settled.to_string());
    Ok(())
}

/// Frames `start..start + count` are final: they replace the streamed motion's.
fn extend_stream(
    viewer: &Rc<RefCell<Viewer>>,
    start: usize,
    count: usize,
    data: &[f32],
) -> Result<(), String> {
    let (poses, path) = unpack_frames(data, count)?;
    let mut guard = viewer.borrow_mut();
    let v = &mut *guard;
    let body = v.body.clone();
    let object_centre = v
        .generation
        .as_ref()
        .and_then(|g| g.object.as_ref())
        .map(|o| o.mesh.aabb().center());
    let Some(player) = v.motion.as_mut() else {
        return Ok(());
    };
    let end = start + count;
    if end > player.motion.poses.len() {
        return Err(format!(
            "the worker sent frame {end} of a {}-frame motion",
            player.motion.poses.len()
        ));
    }
    for (k, pose) in poses.into_iter().enumerate() {
        let f = start + k;
        if let Some(slot) = player.pelvis_path.get_mut(f) {
            *slot = body.forward_kinematics(&pose).world_positions[0];
        }
        player.motion.poses[f] = pose;
    }
    for (k, world_from_object) in path.into_iter().enumerate() {
        let f = start + k;
        if let Some(slot) = player.motion.intended_world_from_object.get_mut(f) {
            *slot = world_from_object;
        }
        if let (Some(centre), Some(slot)) = (object_centre, player.object_path.get_mut(f)) {
            *slot = world_from_object.transform_point(centre);
        }
    }
    player.playback.set_available(end);
    dom::set_body_data("streamedFrames", &end.to_string());
    Ok(())
}

/// The worker's sequence.
struct Done {
    json: String,
    frames: usize,
    fingerprint: String,
    synthesis_fingerprint: String,
    elapsed_ms: f64,
}

/// The sequence is made. Every frame has streamed by now (the worker posts the last ones before
/// the sequence), so the streamed motion is the sequence's (its poses unrounded) and gains only
/// its contact labels; the playhead stays, playing or not. A sequence whose frames did not all
/// stream is an error.
fn finish(viewer: &Rc<RefCell<Viewer>>, done: Done, contacts: &[u32]) -> Result<(), String> {
    let started = dom::now_s();
    let contacts = unpack_contacts(contacts, done.frames)?;
    let mut guard = viewer.borrow_mut();
    let v = &mut *guard;
    let Some(g) = v.generation.as_ref() else {
        return Ok(());
    };
    let complete = v.motion.as_ref().is_some_and(|p| {
        p.playback.frame_count() == done.frames && p.playback.available() == done.frames
    });
    if !complete {
        return Err(format!(
            "the worker's {}-frame sequence came before all its frames",
            done.frames
        ));
    }
    let facts = GeneratedFacts {
        json: done.json,
        fingerprint: done.fingerprint,
        prompt: g.prompt.clone(),
        seed: g.seed,
        object: g.plan.object.clone(),
        frames: done.frames,
        touching: contacts
            .iter()
            .filter(|c| !c.human_vertices.is_empty())
            .count(),
        elapsed_ms: done.elapsed_ms,
    };
    let summary = v.publish_generated(facts);
    if let Some(player) = v.motion.as_mut() {
        player.contacts = contacts;
        publish_motion_signals(&player.motion, &done.synthesis_fingerprint);
        v.timeline.show(player, player.playback.frame());
        // Uploaded again next frame, with its contact labels in the overlay.
        player.uploaded = None;
    }
    if v.show_trajectory {
        // The trajectories, drawn from the streamed paths, with their final frames.
        v.rebuild_scene()?;
    }
    dom::set_text("status", &summary);
    show_cancel(false);
    dom::remove_body_data("generationProgress");
    dom::remove_body_data("streamedFrames");
    if let Some(g) = v.generation.as_mut() {
        dom::set_body_data(
            "generationMs",
            &format!("{:.1}", (dom::now_s() - g.requested_s) * 1000.0),
        );
        g.summary = Some(summary);
        // This frame's work so far counts too.
        let handled = std::mem::take(&mut g.handler_ms);
        g.frame_work_ms
            .push(handled + (dom::now_s() - started) * 1000.0);
        publish_frame_work(g);
    }
    drop(guard);
    warm_offline_cache();
    Ok(())
}

/// The request failed: says so and drops what streamed.
fn fail(viewer: &Rc<RefCell<Viewer>>, message: &str) {
    let mut v = viewer.borrow_mut();
    if v.generation.take().is_none() {
        return;
    }
    v.motion = None;
    v.timeline.clear("no motion");
    drop(v);
    show_cancel(false);
    dom::remove_body_data("generationProgress");
    dom::remove_body_data("streamedFrames");
    let message = format!("cannot generate the interaction: {message}");
    dom::set_text("status", &message);
    dom::set_body_data("motionError", &message);
}

/// After a frame is presented: the first presented frame of a streamed motion gives
/// `data-first-frame-ms` (from Generate to it).
pub(super) fn note_presented(v: &mut Viewer) {
    let has_motion = v.motion.is_some();
    if let Some(g) = v.generation.as_mut()
        && has_motion
        && !g.first_frame_shown
    {
        g.first_frame_shown = true;
        dom::set_body_data(
            "firstFrameMs",
            &format!("{:.1}", (dom::now_s() - g.requested_s) * 1000.0),
        );
    }
}

/// Records the page's work in one animation frame (the frame's own and the messages handled
/// since the last).
pub(super) fn note_frame_work(v: &mut Viewer, work_ms: f64) {
    // Until the sequence is installed (`summary`): the quality check that follows is not
    // generation.
    if let Some(g) = v.generation.as_mut()
        && g.summary.is_none()
    {
        let handled = std::mem::take(&mut g.handler_ms);
        g.frame_work_ms.push(work_ms + handled);
    }
}

/// `data-generation-frame-work`: the page's work per animation frame from Generate until the
/// sequence is installed.
fn publish_frame_work(g: &Streaming) {
    let mut work = g.frame_work_ms.clone();
    if work.is_empty() {
        work.push(0.0);
    }
    work.sort_by(f64::total_cmp);
    let summary = serde_json::json!({
        "frames": work.len(),
        "work_ms_p50": quantile(&work, 0.5),
        "work_ms_p95": quantile(&work, 0.95),
        "work_ms_max": work.last().copied().unwrap_or(0.0),
    });
    dom::set_body_data("generationFrameWork", &summary.to_string());
}
