//! Sharing: share links, regenerate links, and opening either.

use super::app::{Viewer, listen};
use super::dom;
use super::fetch;
use super::generation::generate_from_prompt;
use super::loading::load_sequence_object;
use super::planning::api_error_message;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::pipeline;
use interdreamer_core::sequence::Sequence;
use std::cell::RefCell;
use std::rc::Rc;

/// The regenerate link of `prompt` and `seed` on this page's origin, with this build's model
/// version.
pub(super) fn regenerate_url(prompt: &str, seed: u64) -> Option<String> {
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
pub(super) fn open_regenerate_link(viewer: &Rc<RefCell<Viewer>>) {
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
pub(super) fn set_share_enabled(enabled: bool) {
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

/// The Share button: stores the shown sequence with `POST /api/share`, copies the link to the
/// clipboard when the browser allows it, and says which happened. Sets `data-share-url`.
pub(super) fn install_share(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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
pub(super) async fn share_sequence(json: &str) -> Result<(String, bool), String> {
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

/// On a share link (`/s/{id}`), loads the shared sequence and plays it: its prompt and seed fill
/// the form (as text, never as HTML) and its plan fills the card. Sets `data-shared-sequence` to
/// the id once it plays, or `data-motion-error` when it cannot be loaded.
pub(super) fn open_shared_link(viewer: &Rc<RefCell<Viewer>>) {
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
        let result = loaded
            .and_then(|(sequence, object)| v.show_sequence(&sequence, object.as_ref(), autoplay));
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
pub(super) async fn load_shared(id: &str) -> Result<(Sequence, Option<ObjectModel>), String> {
    let bytes = fetch::bytes(&format!("/api/share/{id}")).await?;
    let text =
        String::from_utf8(bytes).map_err(|_| "the sequence is not UTF-8 text".to_string())?;
    let sequence = Sequence::from_json(&text).map_err(|e| e.to_string())?;
    let object = load_sequence_object(&sequence).await?;
    Ok((sequence, object))
}
