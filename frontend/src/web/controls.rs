//! Viewer controls: the timeline, the keyboard, the view toggles and the pointer on the canvas.

use super::app::{MotionPlayer, Viewer, listen};
use super::dom;
use crate::motion_view;
use crate::playback::TimelineKey;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;
use web_sys::{KeyboardEvent, PointerEvent, WheelEvent};

/// The timeline: play/pause, and the slider that scrubs (and pauses) the motion.
pub(super) fn install_timeline(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let (play, scrub) = {
        let v = viewer.borrow();
        (v.timeline.play.clone(), v.timeline.scrub.clone())
    };
    let v = viewer.clone();
    listen(
        &play.into(),
        "click",
        true,
        move |_: web_sys::MouseEvent| {
            let mut guard = v.borrow_mut();
            let viewer = &mut *guard;
            if let Some(player) = viewer.motion.as_mut() {
                player.playback.toggle();
                player.playback.advance(dom::now_s());
                let frame = player.playback.frame();
                viewer.timeline.show(player, frame);
            }
        },
    )?;
    let v = viewer.clone();
    let slider = scrub.clone();
    listen(&scrub.into(), "input", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let value = slider.value_as_number();
        if let Some(player) = viewer.motion.as_mut()
            && value.is_finite()
        {
            player.playback.pause();
            player.playback.seek(value.round() as i64);
            let frame = player.playback.frame();
            viewer.timeline.show(player, frame);
            viewer.follow_snap = true;
            viewer.dirty = true;
        }
    })?;
    let (step_back, step_forward, speed, looping) = {
        let v = viewer.borrow();
        (
            v.timeline.step_back.clone(),
            v.timeline.step_forward.clone(),
            v.timeline.speed.clone(),
            v.timeline.looping.clone(),
        )
    };
    for (button, key) in [
        (step_back, TimelineKey::StepBack),
        (step_forward, TimelineKey::StepForward),
    ] {
        let v = viewer.clone();
        listen(
            &button.into(),
            "click",
            true,
            move |_: web_sys::MouseEvent| apply_timeline_key(&v, key),
        )?;
    }
    let v = viewer.clone();
    listen(&speed.into(), "change", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let speed = viewer.timeline.chosen_speed();
        if let Some(player) = viewer.motion.as_mut() {
            player.playback.set_speed(speed);
        }
        dom::set_body_data("playbackSpeed", &speed.to_string());
    })?;
    let v = viewer.clone();
    listen(&looping.into(), "change", true, move |_: web_sys::Event| {
        let mut guard = v.borrow_mut();
        let viewer = &mut *guard;
        let looping = viewer.timeline.looping.checked();
        if let Some(player) = viewer.motion.as_mut() {
            player.playback.set_looping(looping);
        }
    })
}

/// Applies a timeline action (a key or a step button) to the motion being played.
pub(super) fn apply_timeline_key(viewer: &Rc<RefCell<Viewer>>, key: TimelineKey) {
    let mut guard = viewer.borrow_mut();
    let viewer = &mut *guard;
    if let Some(player) = viewer.motion.as_mut() {
        let frame = key.apply(&mut player.playback);
        player.playback.advance(dom::now_s());
        viewer.timeline.show(player, frame);
        if key != TimelineKey::TogglePlay {
            viewer.follow_snap = true;
        }
        viewer.dirty = true;
    }
}

/// Whether a key press aimed at `target` belongs to that element rather than the timeline:
/// every key while typing (text boxes, the seed field, menus), the arrows, Home and End on the
/// slider (which moves itself with them), and Space on buttons and checkboxes (which it presses).
pub(super) fn key_belongs_to_target(
    target: Option<web_sys::EventTarget>,
    key: TimelineKey,
) -> bool {
    let Some(element) = target.and_then(|t| t.dyn_into::<web_sys::Element>().ok()) else {
        return false;
    };
    if element
        .dyn_ref::<web_sys::HtmlElement>()
        .is_some_and(|e| e.is_content_editable())
    {
        return true;
    }
    match element.tag_name().to_ascii_uppercase().as_str() {
        "TEXTAREA" | "SELECT" => true,
        "INPUT" => {
            let kind = element
                .get_attribute("type")
                .unwrap_or_default()
                .to_ascii_lowercase();
            match kind.as_str() {
                "checkbox" | "radio" | "button" | "submit" | "reset" => {
                    key == TimelineKey::TogglePlay
                }
                // The slider moves itself with the arrows, Home and End; Space plays.
                "range" => key != TimelineKey::TogglePlay,
                _ => true,
            }
        }
        "BUTTON" => key == TimelineKey::TogglePlay,
        _ => false,
    }
}

/// Space plays or pauses, Left/Right step a frame, Home/End go to the first/last frame;
/// ignored while typing.
pub(super) fn install_keyboard(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    let window: web_sys::EventTarget = dom::window()?.into();
    let v = viewer.clone();
    listen(&window, "keydown", false, move |e: KeyboardEvent| {
        let modifier = e.ctrl_key() || e.alt_key() || e.meta_key();
        let Some(key) = TimelineKey::from_key(&e.key(), modifier) else {
            return;
        };
        if key_belongs_to_target(e.target(), key) || v.borrow().motion.is_none() {
            return;
        }
        // Keep Space and the arrows from scrolling the page.
        e.prevent_default();
        apply_timeline_key(&v, key);
    })
}

/// The view toggles: follow camera, skeleton overlay, trajectories, contact points. Each sets
/// `data-view-follow`, `data-view-skeleton`, `data-view-trajectory` or `data-view-contacts`
/// (`1` or `0`) on `<body>` once a frame showing the change is presented.
pub(super) fn install_view_toggles(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
    for (id, key) in [
        ("follow-camera", "viewFollow"),
        ("show-skeleton", "viewSkeleton"),
        ("show-trajectory", "viewTrajectory"),
        ("show-contacts", "viewContacts"),
    ] {
        let toggle: web_sys::HtmlInputElement = dom::element(id)?;
        toggle.set_checked(false);
        let v = viewer.clone();
        let t = toggle.clone();
        listen(&toggle.into(), "change", true, move |_: web_sys::Event| {
            let mut v = v.borrow_mut();
            let on = t.checked();
            let rebuilt = match key {
                "viewFollow" => {
                    v.set_follow(on);
                    Ok(())
                }
                "viewSkeleton" => {
                    v.show_skeleton = on;
                    v.rebuild_scene()
                }
                "viewContacts" => {
                    v.show_contacts = on;
                    v.rebuild_scene()
                }
                _ => {
                    v.show_trajectory = on;
                    v.rebuild_scene()
                }
            };
            if let Err(message) = rebuilt {
                dom::show_fatal(&message);
            }
            v.dirty = true;
            v.signal_after_frame = Some((key, if on { "1" } else { "0" }.to_string()));
        })?;
    }
    Ok(())
}

pub(super) fn install_input(viewer: &Rc<RefCell<Viewer>>) -> Result<(), String> {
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
        let follow = v.follow;
        v.set_follow(follow);
    })?;
    let window: web_sys::EventTarget = dom::window()?.into();
    let v = viewer.clone();
    listen(&window, "resize", true, move |_: web_sys::Event| {
        v.borrow_mut().dirty = true;
    })?;
    Ok(())
}

/// The timeline controls under the viewport.
pub(super) struct Timeline {
    pub(super) play: web_sys::HtmlButtonElement,
    pub(super) step_back: web_sys::HtmlButtonElement,
    pub(super) step_forward: web_sys::HtmlButtonElement,
    pub(super) scrub: web_sys::HtmlInputElement,
    pub(super) speed: web_sys::HtmlSelectElement,
    pub(super) looping: web_sys::HtmlInputElement,
}

impl Timeline {
    pub(super) fn find() -> Result<Self, String> {
        Ok(Self {
            play: dom::element("play-pause")?,
            step_back: dom::element("step-back")?,
            step_forward: dom::element("step-forward")?,
            scrub: dom::element("scrub")?,
            speed: dom::element("speed")?,
            looping: dom::element("loop")?,
        })
    }

    /// The speed chosen in the speed menu (1 when it cannot be read).
    pub(super) fn chosen_speed(&self) -> f64 {
        self.speed.value().parse::<f64>().unwrap_or(1.0)
    }

    /// Shows `player`'s state: the play button's label, the slider range and position, the
    /// readout.
    pub(super) fn show(&self, player: &MotionPlayer, frame: usize) {
        let playing = player.playback.is_playing();
        self.play.set_disabled(false);
        self.step_back.set_disabled(false);
        self.step_forward.set_disabled(false);
        self.play
            .set_text_content(Some(if playing { "Pause" } else { "Play" }));
        let last = player.playback.frame_count().saturating_sub(1);
        self.show_generated(player.playback.available(), player.playback.frame_count());
        self.scrub.set_disabled(false);
        if self.scrub.max() != last.to_string() {
            self.scrub.set_max(&last.to_string());
        }
        self.scrub.set_value_as_number(frame as f64);
        dom::set_text("time-readout", &motion_view::readout(&player.motion, frame));
    }

    /// Shades the part of the scrub bar that exists while a motion is still being generated
    /// (`available` of `frames`).
    fn show_generated(&self, available: usize, frames: usize) {
        let list = self.scrub.class_list();
        if available < frames {
            let _ = list.add_1("generating");
            let percent = 100.0 * available as f64 / frames.max(1) as f64;
            let _ = self
                .scrub
                .style()
                .set_property("--generated", &format!("{percent:.1}%"));
        } else {
            let _ = list.remove_1("generating");
        }
    }

    /// Disables the controls: there is no motion to play.
    pub(super) fn clear(&self, readout: &str) {
        self.show_generated(0, 0);
        self.play.set_disabled(true);
        self.step_back.set_disabled(true);
        self.step_forward.set_disabled(true);
        self.play.set_text_content(Some("Play"));
        self.scrub.set_disabled(true);
        self.scrub.set_max("0");
        self.scrub.set_value_as_number(0.0);
        dom::set_text("time-readout", readout);
    }
}
