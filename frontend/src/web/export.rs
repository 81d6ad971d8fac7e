//! Export: the GLB, BVH, NPZ and JSON downloads of the sequence shown.

use super::app::{Viewer, listen};
use super::dom;
use super::loading::load_sequence_object;
use interdreamer_core::body::BodyModel;
use interdreamer_core::sequence::Sequence;
use std::cell::RefCell;
use std::rc::Rc;

/// The file name of an export of `sequence`: `interdreamer-<object>-seed<seed>.<ext>`.
pub(super) fn export_name(sequence: &Sequence, ext: &str) -> String {
    let object: String = sequence
        .object
        .as_deref()
        .unwrap_or("body")
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    format!("interdreamer-{object}-seed{}.{ext}", sequence.seed)
}

/// The export buttons: Export GLB writes the shown sequence as a GLB (the skinned, animated human
/// and the object, `interdreamer_core::export::glb`), BVH the human's motion and .npz the
/// SMPL-style arrays, each the same bytes as `interdreamer export`; Sequence JSON downloads the
/// document itself. Sets `data-export-bytes`.
pub(super) fn install_export(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let glb: web_sys::EventTarget =
        dom::element::<web_sys::HtmlButtonElement>("export-glb")?.into();
    let v = viewer.clone();
    listen(&glb, "click", false, move |_: web_sys::Event| {
        let Some(json) = v.borrow().sequence_json.clone() else {
            return;
        };
        let v = v.clone();
        dom::set_text("status", "Exporting…");
        wasm_bindgen_futures::spawn_local(async move {
            let result = async {
                let sequence = Sequence::from_json(&json).map_err(|e| e.to_string())?;
                let cached = v
                    .borrow()
                    .last_object
                    .as_ref()
                    .filter(|o| Some(o.id.as_str()) == sequence.object.as_deref())
                    .cloned();
                let object = match cached {
                    Some(o) => Some(o),
                    None => load_sequence_object(&sequence).await?,
                };
                let body = v.borrow().body.clone();
                let bytes =
                    interdreamer_core::export::sequence_to_glb(&sequence, &body, object.as_ref())
                        .map_err(|e| e.to_string())?;
                let name = export_name(&sequence, "glb");
                dom::download(&bytes, "model/gltf-binary", &name)?;
                Ok::<_, String>((name, bytes.len()))
            }
            .await;
            match result {
                Ok((name, len)) => {
                    dom::set_body_data("exportBytes", &len.to_string());
                    dom::set_text(
                        "status",
                        &format!("Exported {name} ({:.1} MB).", len as f64 / 1e6),
                    );
                }
                Err(e) => dom::set_text("status", &format!("cannot export: {e}")),
            }
        });
    })?;
    type Make = fn(&Sequence, &BodyModel) -> Result<Vec<u8>, String>;
    let formats: [(&str, &str, &str, Make); 2] = [
        ("export-bvh", "bvh", "text/plain", |s, b| {
            interdreamer_core::export::sequence_to_bvh(s, b)
                .map(String::into_bytes)
                .map_err(|e| e.to_string())
        }),
        ("export-npz", "npz", "application/octet-stream", |s, _| {
            interdreamer_core::export::sequence_to_npz(s).map_err(|e| e.to_string())
        }),
    ];
    for (id, ext, mime, make) in formats {
        let button: web_sys::EventTarget = dom::element::<web_sys::HtmlButtonElement>(id)?.into();
        let v = viewer.clone();
        listen(&button, "click", false, move |_: web_sys::Event| {
            let Some(json) = v.borrow().sequence_json.clone() else {
                return;
            };
            let body = v.borrow().body.clone();
            let result = Sequence::from_json(&json)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    let bytes = make(&s, &body)?;
                    let name = export_name(&s, ext);
                    dom::download(&bytes, mime, &name)?;
                    Ok((name, bytes.len()))
                });
            match result {
                Ok((name, len)) => {
                    dom::set_body_data("exportBytes", &len.to_string());
                    dom::set_text(
                        "status",
                        &format!("Exported {name} ({:.1} KB).", len as f64 / 1e3),
                    );
                }
                Err(e) => dom::set_text("status", &format!("cannot export: {e}")),
            }
        })?;
    }
    let json_button: web_sys::EventTarget =
        dom::element::<web_sys::HtmlButtonElement>("export-json")?.into();
    let v = viewer.clone();
    listen(&json_button, "click", false, move |_: web_sys::Event| {
        let Some(json) = v.borrow().sequence_json.clone() else {
            return;
        };
        let name = Sequence::from_json(&json)
            .map(|s| export_name(&s, "json"))
            .unwrap_or_else(|_| "interdreamer-sequence.json".into());
        match dom::download(json.as_bytes(), "application/json", &name) {
            Ok(()) => dom::set_text("status", &format!("Downloaded {name}.")),
            Err(e) => dom::set_text("status", &format!("cannot download: {e}")),
        }
    })
}
