//! Generation: the prompt form, the seed, the examples, Cancel, and the request to the
//! generation worker ([`super::stream`]).

use super::app::{DEFAULT_MOTION_SEED, Viewer, listen};
use super::dom;
use super::loading::load_object_model;
use super::plan_card;
use super::planning::plan_prompt;
use super::sharing::set_share_enabled;
use super::stream::{self, Streaming};
use crate::seed;
use crate::stages::StageTimes;
use crate::worker_wire::ToWorker;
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
                start_motion(&viewer, text, plan, seed, stages, started);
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

/// Loads the plan's object (to draw it) and asks the generation worker for the sequence, which
/// plays as it streams in, looping; `?autoplay=0` leaves it paused on frame 0. `stages` holds
/// planning's time; `requested_s` is when Generate was pressed. Sets `data-motion-frames`,
/// `data-motion-steps` and `data-motion-spans` on `<body>` when the sequence is complete (and
/// `data-motion-frame` each time a frame of it is presented), or `data-motion-error` when it
/// fails.
pub(super) fn start_motion(
    viewer: &Rc<RefCell<Viewer>>,
    prompt: String,
    plan: Plan,
    seed: u64,
    stages: StageTimes,
    requested_s: f64,
) {
    let ticket = {
        let mut v = viewer.borrow_mut();
        v.motion_request = v.motion_request.wrapping_add(1);
        // The old motion stops where it is (the body keeps its pose) until the new one streams.
        v.motion = None;
        v.generation = None;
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
        "firstFrameMs",
        "generationMs",
        "generationFrameWork",
        "streamedFrames",
    ] {
        dom::remove_body_data(key);
    }
    dom::set_text("status", "Synthesising the motion…");
    let autoplay = dom::query_param("autoplay").as_deref() != Some("0");
    let viewer = viewer.clone();
    show_cancel(true);
    set_share_enabled(false);
    dom::remove_body_data("shareUrl");
    let plan_ms = stages
        .stages()
        .iter()
        .find(|(stage, _)| stage == "plan")
        .map_or(0.0, |(_, ms)| *ms);
    show_stages(&stages, Some("object"));
    wasm_bindgen_futures::spawn_local(async move {
        let current = |viewer: &Rc<RefCell<Viewer>>| viewer.borrow().motion_request == ticket;
        // The object to draw: the last generation's when it is the same.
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
                    None => load_object_model(id).await.map(Some),
                }
            }
        };
        if !current(&viewer) {
            return;
        }
        let object = match object {
            Ok(object) => object,
            Err(message) => {
                show_cancel(false);
                let message = format!("cannot generate the interaction: {message}");
                dom::set_text("status", &message);
                dom::set_body_data("motionError", &message);
                return;
            }
        };
        let request = ToWorker::Generate {
            ticket,
            prompt: prompt.clone(),
            plan: plan.to_json(false),
            seed,
        };
        {
            let mut v = viewer.borrow_mut();
            if let Some(o) = &object {
                v.last_object = Some(o.clone());
            }
            v.generation = Some(Streaming::new(
                ticket,
                prompt,
                plan,
                seed,
                object,
                autoplay,
                plan_ms,
                requested_s,
            ));
        }
        if let Err(message) = stream::send(&viewer, &request) {
            viewer.borrow_mut().generation = None;
            show_cancel(false);
            let message = format!("cannot generate the interaction: {message}");
            dom::set_text("status", &message);
            dom::set_body_data("motionError", &message);
        }
    });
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

/// The Cancel button: stops the running generation, drops what streamed, and says so.
pub(super) fn install_cancel(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let button: web_sys::EventTarget = dom::element::<web_sys::HtmlButtonElement>("cancel")?.into();
    let v = viewer.clone();
    listen(&button, "click", false, move |_: web_sys::Event| {
        {
            let mut viewer = v.borrow_mut();
            viewer.motion_request = viewer.motion_request.wrapping_add(1);
            viewer.generation = None;
            // What streamed so far goes too.
            viewer.motion = None;
            viewer.timeline.clear("cancelled");
        }
        // The worker's work stops at once; a fresh worker loads what it needs again.
        stream::restart(&v);
        show_cancel(false);
        dom::remove_body_data("generationProgress");
        dom::remove_body_data("streamedFrames");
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
