//! Generation: the prompt form, the seed, the examples, Cancel, and the pipeline run in slices between frames.

use super::app::{DEFAULT_MOTION_SEED, Viewer, listen};
use super::dom;
use super::loading::load_object_model;
use super::plan_card;
use super::planning::{plan_prompt, warm_offline_cache};
use super::quality;
use super::retrieval::fetch_maps;
use super::sharing::set_share_enabled;
use super::world::PageWorldModels;
use crate::seed;
use crate::stages::StageTimes;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::optim::OptimConfig;
use interdreamer_core::pipeline::{self, WorldModels};
use interdreamer_core::plan::Plan;
use std::cell::RefCell;
use std::rc::Rc;

/// Plans the prompt (see [`plan_prompt`]), shows the plan card, and starts synthesising its
/// motion.
pub(super) fn generate_from_prompt(viewer: &Rc<RefCell<Viewer>>) {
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
                dom::set_body_data("planObject", plan.object_id());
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
pub(super) fn start_motion(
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
                v.install_generated(generated, object.as_ref(), seed, elapsed_ms, autoplay)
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
                let phrase = quality::check(&body, object.as_ref(), &plan, &generated);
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
pub(super) const SLICE_S: f64 = 0.012;

/// Lets the event loop run (input, rendering) before going on.
pub(super) async fn yield_to_page() {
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
pub(super) async fn generate_in_slices(
    viewer: &Rc<RefCell<Viewer>>,
    prompt: &str,
    plan: &Plan,
    seed: u64,
    stages: &mut StageTimes,
    current: &dyn Fn(&Rc<RefCell<Viewer>>) -> bool,
) -> Result<(pipeline::Generated, Option<ObjectModel>, f64), String> {
    let cancelled = || "cancelled".to_string();
    let started = dom::now_s();
    // The object: fetched and decoded, and its grid SDF built here (retrieval and refinement
    // query it), or the last generation's when it is the same; none for a plan without one.
    let object = match plan.object.as_deref() {
        None => Ok(None),
        Some(id) => {
            let cached = viewer
                .borrow()
                .last_object
                .as_ref()
                .filter(|o| o.id == id)
                .cloned();
            match cached {
                Some(object) => Ok(Some(object)),
                None => load_object_model(id).await.map(|o| {
                    o.grid();
                    Some(o)
                }),
            }
        }
    };
    if let Ok(Some(o)) = &object {
        viewer.borrow_mut().last_object = Some(o.clone());
    }
    stages.record("object", (dom::now_s() - started) * 1000.0);
    show_stages(stages, object.is_ok().then_some("models"));
    let object = object?;
    // The world models: fetched once, then reused; a plan without an object runs none.
    let t = dom::now_s();
    let cached = viewer.borrow().world.clone();
    let models = match (cached, &object) {
        (_, None) => None,
        (Some(models), Some(_)) => Some(models),
        (None, Some(_)) => {
            let models = Rc::new(PageWorldModels::load().await?);
            viewer.borrow_mut().world = Some(models.clone());
            Some(models)
        }
    };
    stages.record("models", (dom::now_s() - t) * 1000.0);
    if !current(viewer) {
        return Err(cancelled());
    }
    // The contact maps of this category: fetched once. Without them (the server is unreachable)
    // the object's pose at first contact is the motion's placement, and the progress line and
    // `data-retrieval` say so.
    let t = dom::now_s();
    let maps = match &object {
        None => Err("the plan has no object".to_string()),
        Some(object) => {
            let cached = viewer.borrow().contact_maps.cached(&object.id);
            match cached {
                Some(maps) => Ok(maps),
                None => fetch_maps(&object.id).await.inspect(|maps| {
                    viewer
                        .borrow_mut()
                        .contact_maps
                        .insert(&object.id, maps.clone());
                }),
            }
        }
    };
    let maps_fetch_s = dom::now_s() - t;
    if !current(viewer) {
        return Err(cancelled());
    }
    let body = viewer.borrow().body.clone();
    let world = match &models {
        Some(m) => m.world_models(),
        None => WorldModels::for_body_only(),
    };
    // The core's driver sequences the stages; the page runs it in slices between frames.
    let mut run = pipeline::GenerationRun::new(
        prompt,
        seed,
        plan,
        &body,
        object.as_ref(),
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

/// Shows or hides the Cancel button (shown while a generation runs). It keeps its place in the
/// layout while hidden (`visibility`, not `display`), so that nothing moves when it appears.
pub(super) fn show_cancel(shown: bool) {
    if let Ok(button) = dom::element::<web_sys::HtmlButtonElement>("cancel") {
        let _ = button
            .style()
            .set_property("visibility", if shown { "visible" } else { "hidden" });
        button.set_disabled(!shown);
    }
}

/// The Cancel button: drops the running generation (the page keeps what it showed before) and
/// says so.
pub(super) fn install_cancel(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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

pub(super) fn install_prompt(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let form: web_sys::EventTarget = dom::element::<web_sys::HtmlElement>("prompt-form")?.into();
    let v = viewer.clone();
    listen(&form, "submit", false, move |e: web_sys::Event| {
        e.prevent_default();
        generate_from_prompt(&v);
    })
}

/// The seed in the seed field.
pub(super) fn read_seed() -> Result<u64, String> {
    let field: web_sys::HtmlInputElement = dom::element("seed")?;
    seed::parse_seed(&field.value())
}

/// The seed field (starting from `?seed=`, else [`DEFAULT_MOTION_SEED`]) and the "new seed"
/// button, which draws the next seed from the current one and generates again.
pub(super) fn install_seed(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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
pub(super) fn install_examples(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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

/// Shows the stages run so far (and the one under way) in the progress line, and sets
/// `data-stage-times` on `<body>`.
pub(super) fn show_stages(stages: &StageTimes, running: Option<&str>) {
    dom::set_text("progress", &stages.line(running));
    dom::set_body_data("stageTimes", &stages.signal());
}
