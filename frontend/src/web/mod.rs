//! The browser side: DOM wiring, GPU capability tiers and the render loop (wasm32 only).

mod app;
mod bench;
mod controls;
mod debug;
mod dom;
mod export;
mod fetch;
mod generation;
mod gpu;
mod history;
mod history_panel;
mod loading;
mod local_history;
mod plan_card;
mod planning;
mod quality;
mod renderer;
mod retrieval;
mod sharing;
mod stream;
mod worker;
mod world;

use wasm_bindgen::prelude::*;

/// Entry point, run by the wasm-bindgen glue once the module is instantiated.
#[wasm_bindgen(start)]
pub fn start() {
    if worker::is_worker_scope() {
        // The generation worker: the same module, another entry point.
        if let Err(message) = worker::run() {
            web_sys::console::error_1(&message.into());
        }
        return;
    }
    if dom::query_param("bench").as_deref() == Some("world") {
        // The world-model benchmark page runs instead of the app, so nothing else is timed.
        wasm_bindgen_futures::spawn_local(bench::run_world());
        return;
    }
    wasm_bindgen_futures::spawn_local(async {
        if let Err(message) = app::run().await {
            dom::show_fatal(&message);
        }
    });
}
