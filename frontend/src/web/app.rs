//! Start-up and the event and render loops.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::{HtmlCanvasElement, PointerEvent, WheelEvent};

use glam::Vec3;
use interdreamer_core::body::{BodyModel, Pose};
use interdreamer_core::geometry::{RigidTransform, TriMesh};
use interdreamer_core::object;

use super::dom;
use super::fetch;
use super::gpu::{self, Tier};
use super::plan_card;
use super::renderer::Renderer;
use crate::camera::OrbitCamera;
use crate::scene::{self, BodyColoring};

/// Where the object picker puts the object: beside the body, on its left.
const OBJECT_PLACEMENT: Vec3 = Vec3::new(0.95, 0.0, 0.25);
/// Linear RGB of objects.
const OBJECT_COLOR: [f32; 3] = [0.22, 0.42, 0.72];

/// Frames presented before the page says "frame drawn" (a WebGPU canvas may show nothing for the
/// very first presented frame in headless browsers).
const FRAMES_BEFORE_DRAWN_SIGNAL: u32 = 3;

struct Viewer {
    renderer: Renderer,
    camera: OrbitCamera,
    dirty: bool,
    frames_presented: u32,
    drag_from: Option<(f32, f32)>,
    body: BodyModel,
    coloring: BodyColoring,
    /// The object shown by the picker: its id and mesh in the object frame.
    object: Option<(String, TriMesh)>,
    /// A `data-*` value to set on `<body>` once the next frame is presented.
    signal_after_frame: Option<(&'static str, String)>,
}

impl Viewer {
    /// Re-uploads the drawn meshes after the body colouring or the object changed.
    fn rebuild_scene(&mut self) -> Result<(), String> {
        let mut meshes = vec![
            scene::body_mesh(&self.body, &Pose::rest(), self.coloring)
                .map_err(|e| format!("cannot pose the body: {e}"))?,
        ];
        if let Some((_, mesh)) = &self.object {
            let world_from_object = RigidTransform::from_translation(OBJECT_PLACEMENT);
            meshes.push(scene::object_mesh(mesh, &world_from_object, OBJECT_COLOR));
        }
        self.renderer.set_meshes(&meshes);
        self.dirty = true;
        Ok(())
    }
}

async fn load_body() -> Result<BodyModel, String> {
    let bytes = fetch::bytes("/assets/body.bin").await?;
    BodyModel::from_bytes(&bytes).map_err(|e| format!("the body asset is invalid: {e}"))
}

async fn load_object(id: &str) -> Result<TriMesh, String> {
    if object::by_id(id).is_none() {
        return Err(format!("unknown object `{id}`"));
    }
    let bytes = fetch::bytes(&format!("/assets/objects/{id}.idob")).await?;
    let asset =
        object::decode_asset(&bytes).map_err(|e| format!("the {id} asset is invalid: {e}"))?;
    if asset.id != id {
        return Err(format!("the {id} asset holds `{}`", asset.id));
    }
    Ok(asset.mesh)
}

pub async fn run() -> Result<(), String> {
    dom::set_body_data("frameDrawn", "0");
    let canvas: HtmlCanvasElement = dom::element("viewport")?;
    let forced = match dom::query_param("backend").as_deref() {
        Some("webgl2") => Some(Tier::WebGl2),
        Some("webgpu") => Some(Tier::WebGpu),
        _ => None,
    };
    let gpu = match gpu::start(canvas, forced).await {
        Ok(gpu) => gpu,
        Err(message) => {
            dom::set_body_data("backend", "none");
            return Err(message);
        }
    };
    dom::set_body_data("backend", gpu.tier.name());
    dom::set_text(
        "backend-label",
        match gpu.tier {
            Tier::WebGpu => "WebGPU",
            Tier::WebGl2 => "WebGL2",
        },
    );
    let (width, height) = canvas_pixel_size(&gpu.canvas)?;
    let renderer = Renderer::new(gpu, width, height)?;
    let body = load_body().await?;
    let coloring = match dom::query_param("view").as_deref() {
        Some("parts") => BodyColoring::Parts,
        _ => BodyColoring::Skin,
    };
    if let Ok(toggle) = dom::element::<web_sys::HtmlInputElement>("show-parts") {
        toggle.set_checked(coloring == BodyColoring::Parts);
    }
    let viewer = Rc::new(RefCell::new(Viewer {
        renderer,
        camera: OrbitCamera::default(),
        dirty: true,
        frames_presented: 0,
        drag_from: None,
        body,
        coloring,
        object: None,
        signal_after_frame: None,
    }));
    viewer.borrow_mut().rebuild_scene()?;
    install_input(&viewer)?;
    install_prompt()?;
    install_debug_controls(&viewer)?;
    start_render_loop(viewer)?;
    Ok(())
}

/// The debug view: body-part colours and an object picker over the whole catalogue.
fn install_debug_controls(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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
                    viewer.object = Some((id.clone(), mesh));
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

/// Plans the prompt with the built-in planner (in the page) and shows the plan card.
fn generate_from_prompt() {
    let Ok(text_box) = dom::element::<web_sys::HtmlTextAreaElement>("prompt-text") else {
        return;
    };
    let text = text_box.value();
    let shown = match interdreamer_core::plan::plan_builtin(&text) {
        Ok(plan) => {
            dom::set_body_data("planObject", &plan.object);
            plan_card::show(&crate::plan_view::PlanView::new(&plan))
        }
        Err(error) => {
            dom::set_body_data("planObject", "");
            plan_card::show_error(&error.to_string())
        }
    };
    if let Err(message) = shown {
        dom::show_fatal(&message);
    }
}

fn install_prompt() -> Result<(), String> {
    let form: web_sys::EventTarget = dom::element::<web_sys::HtmlElement>("prompt-form")?.into();
    listen(&form, "submit", false, move |e: web_sys::Event| {
        e.prevent_default();
        generate_from_prompt();
    })
}

fn canvas_pixel_size(canvas: &HtmlCanvasElement) -> Result<(u32, u32), String> {
    let ratio = dom::window()?.device_pixel_ratio().clamp(1.0, 3.0);
    let w = (f64::from(canvas.client_width()) * ratio).round() as u32;
    let h = (f64::from(canvas.client_height()) * ratio).round() as u32;
    Ok((w.max(1), h.max(1)))
}

fn listen<E: JsCast + wasm_bindgen::convert::FromWasmAbi + 'static>(
    target: &web_sys::EventTarget,
    event: &str,
    passive: bool,
    handler: impl FnMut(E) + 'static,
) -> Result<(), String> {
    let closure = Closure::<dyn FnMut(E)>::new(handler);
    let options = web_sys::AddEventListenerOptions::new();
    options.set_passive(passive);
    target
        .add_event_listener_with_callback_and_add_event_listener_options(
            event,
            closure.as_ref().unchecked_ref(),
            &options,
        )
        .map_err(|_| format!("cannot listen to {event}"))?;
    // The viewer lives as long as the page.
    closure.forget();
    Ok(())
}

fn install_input(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let canvas: web_sys::EventTarget = viewer.borrow().renderer.canvas().clone().into();
    let v = viewer.clone();
    listen(&canvas, "pointerdown", true, move |e: PointerEvent| {
        let mut v = v.borrow_mut();
        v.drag_from = Some((e.client_x() as f32, e.client_y() as f32));
        let _ = v.renderer.canvas().set_pointer_capture(e.pointer_id());
    })?;
    let v = viewer.clone();
    listen(&canvas, "pointermove", true, move |e: PointerEvent| {
        let mut v = v.borrow_mut();
        if let Some((x0, y0)) = v.drag_from {
            let (x, y) = (e.client_x() as f32, e.client_y() as f32);
            v.camera.drag(x - x0, y - y0);
            v.drag_from = Some((x, y));
            v.dirty = true;
        }
    })?;
    for end in ["pointerup", "pointercancel"] {
        let v = viewer.clone();
        listen(&canvas, end, true, move |_: PointerEvent| {
            v.borrow_mut().drag_from = None;
        })?;
    }
    let v = viewer.clone();
    listen(&canvas, "wheel", false, move |e: WheelEvent| {
        e.prevent_default();
        let mut v = v.borrow_mut();
        v.camera.zoom(e.delta_y() as f32);
        v.dirty = true;
    })?;
    let v = viewer.clone();
    listen(&canvas, "dblclick", true, move |_: web_sys::MouseEvent| {
        let mut v = v.borrow_mut();
        v.camera.reset();
        v.dirty = true;
    })?;
    let window: web_sys::EventTarget = dom::window()?.into();
    let v = viewer.clone();
    listen(&window, "resize", true, move |_: web_sys::Event| {
        v.borrow_mut().dirty = true;
    })?;
    Ok(())
}

fn request_frame(callback: &Closure<dyn FnMut()>) {
    if let Ok(window) = dom::window() {
        let _ = window.request_animation_frame(callback.as_ref().unchecked_ref());
    }
}

/// The animation-frame callback, shared with itself so that it can request the next frame.
type FrameCallback = Rc<RefCell<Option<Closure<dyn FnMut()>>>>;

fn start_render_loop(viewer: Rc<RefCell<Viewer>>) -> Result<(), String> {
    let slot: FrameCallback = Rc::new(RefCell::new(None));
    let slot_in_loop = slot.clone();
    *slot.borrow_mut() = Some(Closure::new(move || {
        tick(&viewer);
        if let Some(callback) = slot_in_loop.borrow().as_ref() {
            request_frame(callback);
        }
    }));
    if let Some(callback) = slot.borrow().as_ref() {
        request_frame(callback);
    }
    Ok(())
}

fn tick(viewer: &Rc<RefCell<Viewer>>) {
    let mut v = viewer.borrow_mut();
    if let Ok((w, h)) = canvas_pixel_size(v.renderer.canvas())
        && (w, h) != v.renderer.size()
    {
        v.renderer.resize(w, h);
        v.dirty = true;
    }
    // Keep drawing until the drawn signal is out, then only when something changed.
    if !v.dirty && v.frames_presented >= FRAMES_BEFORE_DRAWN_SIGNAL {
        return;
    }
    let camera = v.camera;
    if v.renderer.render(&camera) {
        v.dirty = false;
        v.frames_presented = v.frames_presented.saturating_add(1);
        if let Some((key, value)) = v.signal_after_frame.take() {
            dom::set_body_data(key, &value);
        }
        if v.frames_presented == FRAMES_BEFORE_DRAWN_SIGNAL {
            dom::set_body_data("frameDrawn", "1");
        }
    }
}
