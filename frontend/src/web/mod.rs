//! The browser side: DOM wiring, GPU capability tiers and the render loop (wasm32 only).

mod app;
mod dom;
mod fetch;
mod gpu;
mod plan_card;
mod renderer;

use wasm_bindgen::prelude::*;

/// Entry point, run by the wasm-bindgen glue once the module is instantiated.
#[wasm_bindgen(start)]
pub fn start() {
    wasm_bindgen_futures::spawn_local(async {
        if let Err(message) = app::run().await {
            dom::show_fatal(&message);
        }
    });
}
