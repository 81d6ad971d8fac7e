//! The local history: keep each generation with a thumbnail, list, open and delete kept ones.

use super::app::{Viewer, listen};
use super::dom;
use super::history::{History, NewEntry};
use super::history_panel;
use super::loading::load_sequence_object;
use interdreamer_core::sequence::Sequence;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

/// The local history (opened once).
pub(super) async fn history() -> Result<Rc<History>, String> {
    if let Some(open) = HISTORY.with(|h| h.borrow().clone()) {
        return Ok(open);
    }
    let opened = Rc::new(History::open().await?);
    HISTORY.with(|h| *h.borrow_mut() = Some(opened.clone()));
    Ok(opened)
}

/// Lists the local history in its panel; a failure is said in the panel's note and in
/// `data-history-error`.
pub(super) async fn refresh_history() {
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
pub(super) async fn keep_in_history(entry: NewEntry, json: String) {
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

/// Starts a snapshot of the canvas as it was just presented (`createImageBitmap`, which the
/// browser completes off the page's task), for [`thumbnail_of`].
pub(super) fn snapshot(source: &HtmlCanvasElement) -> Result<js_sys::Promise, String> {
    dom::window()?
        .create_image_bitmap_with_html_canvas_element(source)
        .map_err(|_| "cannot snapshot the canvas".to_string())
}

/// A 160×90 JPEG data URL of a [`snapshot`], cropped to fill.
pub(super) async fn thumbnail_of(snapshot: js_sys::Promise) -> Result<String, String> {
    const W: f64 = 160.0;
    const H: f64 = 90.0;
    let source: web_sys::ImageBitmap = wasm_bindgen_futures::JsFuture::from(snapshot)
        .await
        .map_err(|_| "the canvas snapshot failed")?
        .dyn_into()
        .map_err(|_| "not an image")?;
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
        .draw_image_with_image_bitmap_and_sw_and_sh_and_dx_and_dy_and_dw_and_dh(
            &source,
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
    source.close();
    canvas
        .to_data_url_with_type_and_encoder_options("image/jpeg", &JsValue::from_f64(0.8))
        .map_err(|_| "cannot encode the thumbnail".to_string())
}

/// The History button and panel: shows and hides the panel, and opens or deletes an entry.
/// Opening sets `data-history-opened` to its id once it plays.
pub(super) fn install_history(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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

pub(super) async fn delete_from_history(id: u32) -> Result<(), String> {
    history().await?.delete(id).await?;
    refresh_history().await;
    dom::set_text("status", "Removed from the history.");
    Ok(())
}

pub(super) async fn open_from_history(viewer: &Rc<RefCell<Viewer>>, id: u32) -> Result<(), String> {
    let json = history()
        .await?
        .sequence(id)
        .await?
        .ok_or_else(|| "this history entry is gone".to_string())?;
    let sequence = Sequence::from_json(&json)
        .map_err(|e| format!("this history entry cannot be opened: {e}"))?;
    let object = load_sequence_object(&sequence).await?;
    let autoplay = dom::query_param("autoplay").as_deref() != Some("0");
    let frames = viewer
        .borrow_mut()
        .show_sequence(&sequence, object.as_ref(), autoplay)?;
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

thread_local! {
    /// The local history, opened on first use.
    static HISTORY: RefCell<Option<Rc<History>>> = const { RefCell::new(None) };
}
