//! The history panel: one list item per kept generation, with its thumbnail, prompt, seed,
//! object, length and age, and Open and Delete buttons. Built from DOM nodes with text content
//! only, so a stored prompt can never become markup.

use wasm_bindgen::JsCast;
use web_sys::{Document, Element};

use super::dom;
use super::history::HistorySummary;
use crate::history_policy;

fn element(doc: &Document, tag: &str, class: &str) -> Result<Element, String> {
    dom::text_element(doc, tag, class, "")
}

fn append(parent: &Element, child: &Element) -> Result<(), String> {
    dom::append(parent, child, "the history list")
}

fn set(el: &Element, name: &str, value: &str) -> Result<(), String> {
    el.set_attribute(name, value)
        .map_err(|_| format!("cannot set {name} in the history list"))
}

/// An Open or Delete button of entry `id`: `data-action` and `data-id` say what it does, and
/// its accessible name names the prompt.
fn action_button(
    doc: &Document,
    action: &str,
    label: &str,
    entry: &HistorySummary,
) -> Result<Element, String> {
    let button = element(doc, "button", "secondary")?;
    set(&button, "type", "button")?;
    set(&button, "data-action", action)?;
    set(&button, "data-id", &entry.id.to_string())?;
    set(&button, "aria-label", &format!("{label}: {}", entry.prompt))?;
    button.set_text_content(Some(label));
    Ok(button)
}

/// Shows `entries` (newest first) in `#history-list`, their ages relative to `now_ms`, and
/// sets `data-history-count` on `<body>`.
pub fn show(entries: &[HistorySummary], now_ms: f64) -> Result<(), String> {
    let doc = dom::document()?;
    let list: Element = dom::element("history-list")?;
    list.set_text_content(None);
    for entry in entries {
        let item = element(&doc, "li", "")?;
        set(&item, "data-history-id", &entry.id.to_string())?;
        if history_policy::is_thumbnail_url(&entry.thumbnail) {
            let img = element(&doc, "img", "")?;
            set(&img, "src", &entry.thumbnail)?;
            set(&img, "alt", &format!("Still of: {}", entry.prompt))?;
            set(&img, "width", "96")?;
            set(&img, "height", "54")?;
            append(&item, &img)?;
        } else {
            let blank = element(&doc, "div", "no-thumb")?;
            set(&blank, "aria-hidden", "true")?;
            append(&item, &blank)?;
        }
        let prompt = element(&doc, "div", "prompt-text")?;
        prompt.set_text_content(Some(&entry.prompt));
        set(&prompt, "title", &entry.prompt)?;
        append(&item, &prompt)?;
        let meta = element(&doc, "div", "meta")?;
        // An entry of a plan without an object stores an empty object id.
        let object = if entry.object.is_empty() {
            "no object"
        } else {
            entry.object.as_str()
        };
        meta.set_text_content(Some(&format!(
            "seed {} · {object} · {:.1} s · {}",
            entry.seed,
            f64::from(entry.frames) / f64::from(interdreamer_core::motion::FPS),
            history_policy::describe_age(entry.created_ms, now_ms)
        )));
        append(&item, &meta)?;
        let actions = element(&doc, "div", "actions")?;
        append(&actions, &action_button(&doc, "open", "Open", entry)?)?;
        append(&actions, &action_button(&doc, "delete", "Delete", entry)?)?;
        append(&item, &actions)?;
        append(&list, &item)?;
    }
    if let Ok(note) = dom::element::<web_sys::HtmlElement>("history-empty") {
        note.set_hidden(!entries.is_empty());
    }
    dom::set_body_data("historyCount", &entries.len().to_string());
    Ok(())
}

/// The history button a click landed on: its action (`open` or `delete`) and entry id.
pub fn clicked(event: &web_sys::Event) -> Option<(String, u32)> {
    let target: Element = event.target()?.dyn_into().ok()?;
    let button = target.closest("button[data-action]").ok()??;
    let action = button.get_attribute("data-action")?;
    let id = button.get_attribute("data-id")?.parse().ok()?;
    Some((action, id))
}
