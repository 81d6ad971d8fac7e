//! Small DOM helpers. All user-visible text goes through `set_text` (textContent), never HTML.

use wasm_bindgen::JsCast;
use web_sys::{Document, HtmlCanvasElement, HtmlElement, Window};

pub fn window() -> Result<Window, String> {
    web_sys::window().ok_or_else(|| "no window".to_string())
}

pub fn document() -> Result<Document, String> {
    window()?
        .document()
        .ok_or_else(|| "no document".to_string())
}

pub fn element<T: JsCast>(id: &str) -> Result<T, String> {
    document()?
        .get_element_by_id(id)
        .ok_or_else(|| format!("the page has no #{id}"))?
        .dyn_into::<T>()
        .map_err(|_| format!("#{id} has the wrong element type"))
}

/// A new `<tag>` element with class `class` (none when empty) and `text` as its text content
/// (none when empty): text, never markup.
pub fn text_element(
    doc: &Document,
    tag: &str,
    class: &str,
    text: &str,
) -> Result<web_sys::Element, String> {
    let el = doc
        .create_element(tag)
        .map_err(|_| format!("cannot create <{tag}>"))?;
    if !class.is_empty() {
        el.set_class_name(class);
    }
    if !text.is_empty() {
        el.set_text_content(Some(text));
    }
    Ok(el)
}

/// Appends `child` to `parent`; the error names `what` was being built.
pub fn append(
    parent: &web_sys::Element,
    child: &web_sys::Element,
    what: &str,
) -> Result<(), String> {
    parent
        .append_child(child)
        .map(|_| ())
        .map_err(|_| format!("cannot build {what}"))
}

/// Sets `data-<key>` on `<body>`; tests and styles read these.
pub fn set_body_data(key: &str, value: &str) {
    if let Some(body) = document().ok().and_then(|d| d.body()) {
        let _ = body.dataset().set(key, value);
    }
}

/// Removes `data-<key>` from `<body>`.
pub fn remove_body_data(key: &str) {
    if let Some(body) = document().ok().and_then(|d| d.body()) {
        body.dataset().delete(key);
    }
}

/// The page clock, `performance.now()`, in seconds (0 when there is no clock).
pub fn now_s() -> f64 {
    // The window's or the worker's `performance`.
    js_sys::Reflect::get(&js_sys::global(), &"performance".into())
        .ok()
        .and_then(|p| p.dyn_into::<web_sys::Performance>().ok())
        .map_or(0.0, |p| p.now() / 1000.0)
}

pub fn set_text(id: &str, text: &str) {
    if let Ok(el) = element::<HtmlElement>(id) {
        el.set_text_content(Some(text));
    }
}

/// Shows a message that stops the viewer, in the status area, as text.
pub fn show_fatal(message: &str) {
    set_text("gpu-error", message);
    if let Ok(el) = element::<HtmlElement>("gpu-error") {
        el.set_hidden(false);
    }
    set_body_data("appError", message);
    web_sys::console::error_1(&message.into());
}

/// Replaces the canvas with a fresh one. A canvas that handed out a WebGPU context can never
/// give a WebGL2 one, so a failed WebGPU start needs a new element for the fallback.
pub fn fresh_canvas(old: &HtmlCanvasElement) -> Result<HtmlCanvasElement, String> {
    let canvas: HtmlCanvasElement = document()?
        .create_element("canvas")
        .map_err(|_| "cannot create a canvas".to_string())?
        .dyn_into()
        .map_err(|_| "not a canvas".to_string())?;
    canvas.set_id(&old.id());
    canvas.set_class_name(&old.class_name());
    if let Some(label) = old.get_attribute("aria-label") {
        let _ = canvas.set_attribute("aria-label", &label);
    }
    old.replace_with_with_node_1(&canvas)
        .map_err(|_| "cannot replace the canvas".to_string())?;
    Ok(canvas)
}

/// The value of a query parameter of the page URL.
pub fn query_param(name: &str) -> Option<String> {
    let search = window().ok()?.location().search().ok()?;
    search
        .trim_start_matches('?')
        .split('&')
        .filter_map(|kv| kv.split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v.to_string())
}

/// Sets `window[name]` to a string, for the browser tests to read large values (such as the
/// generated sequence) without putting them in the DOM.
pub fn set_window_string(name: &str, value: &str) {
    if let Ok(window) = window() {
        let _ = js_sys::Reflect::set(&window, &name.into(), &value.into());
    }
}

/// Offers `bytes` as a download named `name` (a Blob URL on a temporary link).
pub fn download(bytes: &[u8], mime: &str, name: &str) -> Result<(), String> {
    let parts = js_sys::Array::new();
    parts.push(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)
        .map_err(|_| "cannot make the file".to_string())?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)
        .map_err(|_| "cannot make a link to the file".to_string())?;
    let link: web_sys::HtmlAnchorElement = document()?
        .create_element("a")
        .map_err(|_| "cannot make a link".to_string())?
        .dyn_into()
        .map_err(|_| "cannot make a link".to_string())?;
    link.set_href(&url);
    link.set_download(name);
    link.click();
    // Freed a minute later (revoking it at once can cancel the download in some browsers).
    let revoke = wasm_bindgen::closure::Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    let _ = window()?
        .set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 60_000);
    Ok(())
}
