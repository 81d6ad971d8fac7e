//! The debug controls (object picker, pose sliders) of the page.

use super::app::{OBJECT_COLOR, Viewer, listen};
use super::dom;
use super::loading::load_object;
use crate::scene::{BodyColoring, BodySkinner, ObjectShape};
use interdreamer_core::object::{self};
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;

/// The debug view: body-part colours and an object picker over the whole catalogue.
pub(super) fn install_debug_controls(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let toggle: web_sys::HtmlInputElement = dom::element("show-parts")?;
    let v = viewer.clone();
    let t = toggle.clone();
    listen(&toggle.into(), "change", true, move |_: web_sys::Event| {
        let mut v = v.borrow_mut();
        v.coloring = if t.checked() {
            BodyColoring::Parts
        } else {
            BodyColoring::Skin
        };
        v.skinner = BodySkinner::new(&v.body, v.coloring);
        if let Err(message) = v.rebuild_scene() {
            dom::show_fatal(&message);
        }
        let shown = if t.checked() { "parts" } else { "skin" };
        v.signal_after_frame = Some(("bodyColoring", shown.to_string()));
    })?;

    let picker: web_sys::HtmlSelectElement = dom::element("object-picker")?;
    let doc = dom::document()?;
    for category in &object::CATEGORIES {
        let option: web_sys::HtmlOptionElement = doc
            .create_element("option")
            .map_err(|_| "cannot create an option")?
            .dyn_into()
            .map_err(|_| "not an option")?;
        option.set_value(category.id);
        option.set_text(&format!("{} ({})", category.display_name, category.id));
        picker
            .append_child(&option)
            .map_err(|_| "cannot fill the object picker")?;
    }
    let v = viewer.clone();
    let p = picker.clone();
    listen(&picker.into(), "change", true, move |_: web_sys::Event| {
        let id = p.value();
        let v = v.clone();
        wasm_bindgen_futures::spawn_local(async move {
            if id.is_empty() {
                let mut viewer = v.borrow_mut();
                viewer.object = None;
                if let Err(message) = viewer.rebuild_scene() {
                    dom::show_fatal(&message);
                }
                viewer.signal_after_frame = Some(("objectDrawn", String::new()));
                return;
            }
            match load_object(&id).await {
                Ok(mesh) => {
                    let mut viewer = v.borrow_mut();
                    viewer.object = Some((id.clone(), ObjectShape::new(&mesh, OBJECT_COLOR)));
                    if let Err(message) = viewer.rebuild_scene() {
                        dom::show_fatal(&message);
                    }
                    viewer.signal_after_frame = Some(("objectDrawn", id));
                }
                Err(message) => {
                    dom::set_text("status", &message);
                    dom::set_body_data("objectError", &message);
                }
            }
        });
    })
}
