//! The generation worker: a dedicated Web Worker running this same wasm module, where the
//! pipeline after planning runs, so that the page's main thread only renders. It loads the body
//! as it starts and the world models with the first object, keeps them, the last object and each
//! category's contact maps,
//! and answers a request with the stage times, each stretch of frames as it becomes final, the
//! sequence, then its quality check (see [`crate::worker_wire`]).

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use interdreamer_core::body::BodyModel;
use interdreamer_core::hash::fnv1a64;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::optim::OptimConfig;
use interdreamer_core::pipeline::{GenerationRun, Stage, WorldModels};
use interdreamer_core::plan::Plan;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

use super::dom;
use super::loading::{load_body, load_object_model};
use super::quality;
use super::retrieval::{PageContactMaps, fetch_maps};
use super::world::PageWorldModels;
use crate::stages::StageTimes;
use crate::worker_wire::{FromWorker, ToWorker, pack_contacts, pack_frames, steps_to_wire};

/// Longest stretch of pipeline work between two looks at the inbox (a newer request stops this
/// one), seconds.
const SLICE_S: f64 = 0.012;

/// What the worker keeps between requests.
struct State {
    scope: web_sys::DedicatedWorkerGlobalScope,
    /// The newest request; an older one still running stops at its next slice.
    latest: u64,
    /// Whether the start-up load of the body and the models is still under way.
    preloading: bool,
    body: Option<Rc<BodyModel>>,
    models: Option<Rc<PageWorldModels>>,
    /// The last object generated with, its grid SDF built.
    object: Option<Rc<ObjectModel>>,
    maps: PageContactMaps,
}

type Shared = Rc<RefCell<State>>;

/// Whether `global` is a dedicated worker's scope (then [`run`] is the entry point).
pub fn is_worker_scope() -> bool {
    js_sys::global()
        .dyn_ref::<web_sys::DedicatedWorkerGlobalScope>()
        .is_some()
}

/// Listens for requests, says it is ready, and loads the body.
pub fn run() -> Result<(), String> {
    let scope: web_sys::DedicatedWorkerGlobalScope = js_sys::global()
        .dyn_into()
        .map_err(|_| "not a dedicated worker".to_string())?;
    let state: Shared = Rc::new(RefCell::new(State {
        scope: scope.clone(),
        latest: 0,
        preloading: true,
        body: None,
        models: None,
        object: None,
        maps: PageContactMaps::default(),
    }));
    let inbox = state.clone();
    let handler =
        Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
            let Some(text) = e.data().as_string() else {
                return;
            };
            match ToWorker::from_json(&text) {
                Ok(ToWorker::Generate {
                    ticket,
                    prompt,
                    plan,
                    seed,
                }) => {
                    inbox.borrow_mut().latest = ticket;
                    wasm_bindgen_futures::spawn_local(answer(
                        inbox.clone(),
                        ticket,
                        prompt,
                        plan,
                        seed,
                    ));
                }
                Err(message) => post(&inbox, &FromWorker::Failed { ticket: 0, message }, None),
            }
        });
    scope.set_onmessage(Some(handler.as_ref().unchecked_ref()));
    // The worker lives as long as the page (or until the page terminates it).
    handler.forget();
    post(&state, &FromWorker::Ready, None);
    wasm_bindgen_futures::spawn_local(preload(state));
    Ok(())
}

/// Posts `message`, with `frames` (moved to the page, not copied) when given.
fn post(state: &Shared, message: &FromWorker, frames: Option<&[f32]>) {
    post_with(state, message, frames, None);
}

/// [`post`], with contact labels too.
fn post_with(
    state: &Shared,
    message: &FromWorker,
    frames: Option<&[f32]>,
    contacts: Option<&[u32]>,
) {
    let envelope = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&envelope, &"json".into(), &message.to_json().into());
    let transfer = js_sys::Array::new();
    if let Some(frames) = frames {
        let array = js_sys::Float32Array::from(frames);
        let _ = js_sys::Reflect::set(&envelope, &"frames".into(), &array);
        transfer.push(&array.buffer());
    }
    if let Some(contacts) = contacts {
        let array = js_sys::Uint32Array::from(contacts);
        let _ = js_sys::Reflect::set(&envelope, &"contacts".into(), &array);
        transfer.push(&array.buffer());
    }
    let scope = state.borrow().scope.clone();
    if scope
        .post_message_with_transfer(&envelope, &transfer)
        .is_err()
    {
        web_sys::console::error_1(&"the generation worker cannot post to the page".into());
    }
}

/// Loads the body, which every request needs. The world models wait for the first plan with an
/// object (one without needs none, and is not made to fetch them).
async fn preload(state: Shared) {
    if let Ok(body) = load_body().await {
        state.borrow_mut().body = Some(Rc::new(body));
    }
    state.borrow_mut().preloading = false;
}

/// Promise resolvers waiting for [`yield_now`]'s message, woken in order.
type Waiters = Rc<RefCell<VecDeque<js_sys::Function>>>;

thread_local! {
    /// The channel [`yield_now`] posts to itself through, and its waiters.
    static WAKER: RefCell<Option<(web_sys::MessageChannel, Waiters)>> = const { RefCell::new(None) };
}

/// Lets the worker's event loop run (the inbox), without the clamp nested timers get.
async fn yield_now() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        let posted = WAKER.with(|slot| {
            let mut slot = slot.borrow_mut();
            if slot.is_none() {
                let channel = web_sys::MessageChannel::new().ok()?;
                let waiters: Waiters = Rc::default();
                let queue = waiters.clone();
                let wake = Closure::<dyn FnMut()>::new(move || {
                    if let Some(waiter) = queue.borrow_mut().pop_front() {
                        let _ = waiter.call0(&JsValue::NULL);
                    }
                });
                channel
                    .port1()
                    .set_onmessage(Some(wake.as_ref().unchecked_ref()));
                wake.forget();
                *slot = Some((channel, waiters));
            }
            let (channel, waiters) = slot.as_ref()?;
            waiters.borrow_mut().push_back(resolve.clone());
            channel.port2().post_message(&JsValue::NULL).ok()
        });
        if posted.is_none() {
            let _ = resolve.call0(&JsValue::NULL);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

fn current(state: &Shared, ticket: u64) -> bool {
    state.borrow().latest == ticket
}

/// Answers one request: failures are posted, unless a newer request has taken over.
async fn answer(state: Shared, ticket: u64, prompt: String, plan: String, seed: u64) {
    if let Err(message) = generate(&state, ticket, &prompt, &plan, seed).await
        && current(&state, ticket)
    {
        post(&state, &FromWorker::Failed { ticket, message }, None);
    }
}

fn post_stages(
    state: &Shared,
    ticket: u64,
    stages: &StageTimes,
    running: Option<&str>,
    settled: usize,
    frames: usize,
) {
    let message = FromWorker::Stages {
        ticket,
        stages: stages.stages().to_vec(),
        running: running.map(str::to_string),
        settled,
        frames,
    };
    post(state, &message, None);
}

/// The pipeline after planning, in slices of at most [`SLICE_S`]: loads what the plan needs
/// (once), runs [`GenerationRun`], and posts the frames as they become final, the sequence and
/// its quality check. Stage times are the work alone. Returns early, posting nothing more, when
/// a newer request arrives.
async fn generate(
    state: &Shared,
    ticket: u64,
    prompt: &str,
    plan_json: &str,
    seed: u64,
) -> Result<(), String> {
    let started = dom::now_s();
    let plan = Plan::from_json(plan_json).map_err(|e| format!("the plan is invalid: {e}"))?;
    while state.borrow().preloading {
        yield_now().await;
    }
    if !current(state, ticket) {
        return Ok(());
    }
    let mut stages = StageTimes::new();
    post_stages(state, ticket, &stages, Some("object"), 0, 0);
    let t = dom::now_s();
    let cached_body = state.borrow().body.clone();
    let body = match cached_body {
        Some(body) => body,
        None => {
            let body = Rc::new(load_body().await?);
            state.borrow_mut().body = Some(body.clone());
            body
        }
    };
    // The object, with its grid SDF built (retrieval and refinement query it).
    let object = match plan.object.as_deref() {
        None => None,
        Some(id) => {
            let cached = state.borrow().object.clone().filter(|o| o.id == id);
            match cached {
                Some(object) => Some(object),
                None => {
                    let object = load_object_model(id).await?;
                    object.grid();
                    let object = Rc::new(object);
                    state.borrow_mut().object = Some(object.clone());
                    Some(object)
                }
            }
        }
    };
    stages.record("object", (dom::now_s() - t) * 1000.0);
    post_stages(state, ticket, &stages, Some("models"), 0, 0);
    let t = dom::now_s();
    let cached_models = state.borrow().models.clone();
    let models = match (cached_models, &object) {
        (_, None) => None,
        (Some(models), Some(_)) => Some(models),
        (None, Some(_)) => {
            let models = Rc::new(PageWorldModels::load().await?);
            state.borrow_mut().models = Some(models.clone());
            Some(models)
        }
    };
    stages.record("models", (dom::now_s() - t) * 1000.0);
    if !current(state, ticket) {
        return Ok(());
    }
    // The contact maps of this category, fetched once. Without them (the server is unreachable)
    // the object's pose at first contact is the motion's placement, and the page says so.
    let t = dom::now_s();
    let maps = match &object {
        None => Err("the plan has no object".to_string()),
        Some(object) => {
            let cached = state.borrow().maps.cached(&object.id);
            match cached {
                Some(maps) => Ok(maps),
                None => fetch_maps(&object.id).await.inspect(|maps| {
                    state.borrow_mut().maps.insert(&object.id, maps.clone());
                }),
            }
        }
    };
    let maps_fetch_s = dom::now_s() - t;
    if !current(state, ticket) {
        return Ok(());
    }
    let world = match &models {
        Some(m) => m.world_models(),
        None => WorldModels::for_body_only(),
    };
    let mut run = GenerationRun::new(
        prompt,
        seed,
        &plan,
        &body,
        object.as_deref(),
        maps.as_ref().ok().map(|m| m.as_ref()),
        world,
        OptimConfig::default(),
    );
    let mut stage_s = 0.0;
    // Frames posted so far; `None` until the motion is.
    let mut posted: Option<usize> = None;
    while let Some(stage) = run.stage() {
        let slice = dom::now_s();
        let mut ended = false;
        while !ended && dom::now_s() - slice < SLICE_S {
            ended = run.step().map_err(|e| e.to_string())?;
        }
        stage_s += dom::now_s() - slice;
        if ended {
            // The retrieval's time includes fetching the contact maps.
            let fetch_s = if stage == Stage::Retrieval {
                maps_fetch_s
            } else {
                0.0
            };
            stages.record(stage.id(), (stage_s + fetch_s) * 1000.0);
            stage_s = 0.0;
            if stage == Stage::Retrieval {
                let source = match (&maps, run.retrieval().flatten()) {
                    (Err(e), _) => format!("unavailable: {e}"),
                    (Ok(_), Some(r)) => r.source.clone(),
                    (Ok(_), None) => "intended".to_string(),
                };
                post(state, &FromWorker::Retrieval { ticket, source }, None);
            }
        }
        let progress = run.progress();
        stream_frames(state, ticket, &run, &mut posted);
        post_stages(
            state,
            ticket,
            &stages,
            run.stage().map(Stage::id),
            progress.settled_frames,
            progress.frames,
        );
        yield_now().await;
        if !current(state, ticket) {
            return Ok(());
        }
    }
    let generated = run.finish().map_err(|e| e.to_string())?;
    let json = generated.sequence.to_json();
    let done = FromWorker::Done {
        ticket,
        fingerprint: format!("{:016x}", fnv1a64(json.bytes())),
        frames: generated.sequence.frame_count(),
        sequence: json,
        synthesis_fingerprint: generated.synthesis_fingerprint.clone(),
        elapsed_ms: (dom::now_s() - started) * 1000.0,
    };
    let contacts = pack_contacts(&generated.sequence.contacts);
    post_with(state, &done, None, Some(&contacts));
    // The quality gates cost about as much as the interaction stage: they follow the sequence.
    yield_now().await;
    if !current(state, ticket) {
        return Ok(());
    }
    let assessment = quality::assess(&body, object.as_deref(), &plan, &generated);
    let message = FromWorker::Quality {
        ticket,
        verdict: assessment.verdict,
        failures: assessment.failures,
        phrase: assessment.phrase,
    };
    post(state, &message, None);
    Ok(())
}

/// Posts the motion once its first frame is final (with every frame as it stands), then each
/// stretch of frames that became final since.
fn stream_frames(state: &Shared, ticket: u64, run: &GenerationRun<'_>, posted: &mut Option<usize>) {
    let settled = run.progress().settled_frames;
    let Some(frames) = run.frames_so_far() else {
        return;
    };
    match *posted {
        None if settled > 0 => {
            let message = FromWorker::Motion {
                ticket,
                frames: frames.poses.len(),
                steps: steps_to_wire(&frames.motion.steps),
                settled,
            };
            let data = pack_frames(frames.poses, frames.world_from_object);
            post(state, &message, Some(&data));
            *posted = Some(settled);
        }
        Some(sent) if settled > sent => {
            let (Some(poses), Some(world_from_object)) = (
                frames.poses.get(sent..settled),
                frames.world_from_object.get(sent..settled),
            ) else {
                return;
            };
            let message = FromWorker::Frames {
                ticket,
                start: sent,
                count: settled - sent,
            };
            post(
                state,
                &message,
                Some(&pack_frames(poses, world_from_object)),
            );
            *posted = Some(settled);
        }
        _ => {}
    }
}
