//! The plan card: object, contact parts, rewritten text, steps, reasoning and which planner
//! answered. Built from DOM nodes with text content only, so user text can never become markup.

use web_sys::{Document, Element};

use super::dom;
use crate::plan_view::PlanView;

fn text_element(doc: &Document, tag: &str, class: &str, text: &str) -> Result<Element, String> {
    dom::text_element(doc, tag, class, text)
}

fn append(parent: &Element, child: &Element) -> Result<(), String> {
    dom::append(parent, child, "the plan card")
}

fn row(doc: &Document, list: &Element, label: &str, value: &str) -> Result<(), String> {
    append(list, &text_element(doc, "dt", "", label)?)?;
    append(list, &text_element(doc, "dd", "", value)?)
}

/// Shows `view` in `#plan-card`.
pub fn show(view: &PlanView) -> Result<(), String> {
    let doc = dom::document()?;
    let card: Element = dom::element("plan-card")?;
    card.set_text_content(None);
    append(&card, &text_element(&doc, "h2", "", "Plan")?)?;
    let list = doc.create_element("dl").map_err(|_| "cannot create <dl>")?;
    row(&doc, &list, "Object", &view.object)?;
    if !view.contact_parts.is_empty() {
        row(&doc, &list, "First contact", &view.contact_parts)?;
    }
    row(&doc, &list, "Motion text", &view.rewritten)?;
    row(&doc, &list, "Planner", &view.planner)?;
    append(&card, &list)?;
    append(&card, &text_element(&doc, "h3", "", "Steps")?)?;
    let steps = doc.create_element("ol").map_err(|_| "cannot create <ol>")?;
    steps.set_class_name("steps");
    for step in &view.steps {
        // The view numbers its steps; the list element does too, so show the text after "N. ".
        let text = step
            .split_once(". ")
            .map_or(step.as_str(), |(_, rest)| rest);
        append(&steps, &text_element(&doc, "li", "", text)?)?;
    }
    append(&card, &steps)?;
    for (title, class, lines) in [
        ("Read as", "interpretations", &view.interpretations),
        ("Not acted out", "ignored", &view.ignored),
    ] {
        if lines.is_empty() {
            continue;
        }
        append(&card, &text_element(&doc, "h3", "", title)?)?;
        let list = doc.create_element("ul").map_err(|_| "cannot create <ul>")?;
        list.set_class_name(class);
        for line in lines {
            append(&list, &text_element(&doc, "li", "", line)?)?;
        }
        append(&card, &list)?;
    }
    if !view.reasoning.is_empty() {
        let details = doc
            .create_element("details")
            .map_err(|_| "cannot create <details>")?;
        append(&details, &text_element(&doc, "summary", "", "Reasoning")?)?;
        let reasons = doc.create_element("ul").map_err(|_| "cannot create <ul>")?;
        for line in &view.reasoning {
            append(&reasons, &text_element(&doc, "li", "", line)?)?;
        }
        append(&details, &reasons)?;
        append(&card, &details)?;
    }
    card.remove_attribute("hidden").ok();
    Ok(())
}

/// Shows a planning error in the card, as text.
pub fn show_error(message: &str) -> Result<(), String> {
    let doc = dom::document()?;
    let card: Element = dom::element("plan-card")?;
    card.set_text_content(None);
    append(&card, &text_element(&doc, "p", "plan-error", message)?)?;
    card.remove_attribute("hidden").ok();
    Ok(())
}
