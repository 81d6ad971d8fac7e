//! Planning a prompt: the server's planner when it answers, else the built-in one, and the offline cache.

use super::dom;
use super::fetch;
use interdreamer_core::object::{self};
use interdreamer_core::plan::Plan;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// What the page knows of its server: whether it answered `/api/config`, and whether an LLM
/// planner is configured there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]

pub(super) enum ServerState {
    /// Not asked yet, or it did not answer (offline, or the server is gone).
    Unreachable,
    Reachable {
        llm_planner: bool,
    },
}

/// Asks `/api/config` and remembers the answer; sets `data-server` (`online` or `offline`)
/// and `data-llm-planner` (`1` or `0`) on `<body>`.
pub(super) async fn check_server() -> ServerState {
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
pub(super) async fn plan_prompt(text: &str) -> Result<Plan, String> {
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
pub(super) fn warm_offline_cache() {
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
pub(super) fn api_error_message(answer: &str) -> Option<String> {
    serde_json::from_str::<serde_json::Value>(answer)
        .ok()?
        .pointer("/error/message")?
        .as_str()
        .map(str::to_string)
}

thread_local! {
    /// Whether the server answered the last time it was asked.
    static SERVER: std::cell::Cell<ServerState> = const { std::cell::Cell::new(ServerState::Unreachable) };
}
