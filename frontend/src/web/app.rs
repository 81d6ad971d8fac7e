//! Start-up and the event and render loops.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use web_sys::{HtmlCanvasElement, PointerEvent, WheelEvent};

use super::dom;
use super::gpu::{self, Tier};
use super::plan_card;
use super::renderer::Renderer;
use crate::camera::OrbitCamera;
use crate::scene;

/// Frames presented before the page says "frame drawn" (a WebGPU canvas may show nothing for the
/// very first presented frame in headless browsers).
const FRAMES_BEFORE_DRAWN_SIGNAL: u32 = 3;

struct Viewer {
    renderer: Renderer,
    camera: OrbitCamera,
    dirty: bool,
    frames_presented: u32,
    drag_from: Option<(f32, f32)>,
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
    let mut renderer = Renderer::new(gpu, width, height)?;
    renderer.set_meshes(&[scene::placeholder_figure()]);
    let viewer = Rc::new(RefCell::new(Viewer {
        renderer,
        camera: OrbitCamera::default(),
        dirty: true,
        frames_presented: 0,
        drag_from: None,
    }));
    install_input(&viewer)?;
    install_prompt()?;
    start_render_loop(viewer)?;
    Ok(())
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

fn start_render_loop(viewer: Rc<RefCell<Viewer>>) -> Result<(), String> {
    let slot: Rc<RefCell<Option<Closure<dyn FnMut()>>>> = Rc::new(RefCell::new(None));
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
    if let Ok((w, h)) = canvas_pixel_size(v.renderer.canvas()) {
        if (w, h) != v.renderer.size() {
            v.renderer.resize(w, h);
            v.dirty = true;
        }
    }
    // Keep drawing until the drawn signal is out, then only when something changed.
    if !v.dirty && v.frames_presented >= FRAMES_BEFORE_DRAWN_SIGNAL {
        return;
    }
    let camera = v.camera;
    if v.renderer.render(&camera) {
        v.dirty = false;
        v.frames_presented = v.frames_presented.saturating_add(1);
        if v.frames_presented == FRAMES_BEFORE_DRAWN_SIGNAL {
            dom::set_body_data("frameDrawn", "1");
        }
    }
}
