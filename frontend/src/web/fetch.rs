//! Fetching bytes over HTTP from the page's own origin, in the page and in its worker.

use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::Response;

/// `fetch(url, init)` on the page's window or the worker's global scope.
fn fetch(url: &str, init: Option<&web_sys::RequestInit>) -> Result<js_sys::Promise, String> {
    let global = js_sys::global();
    if let Some(window) = global.dyn_ref::<web_sys::Window>() {
        return Ok(match init {
            Some(init) => window.fetch_with_str_and_init(url, init),
            None => window.fetch_with_str(url),
        });
    }
    if let Some(worker) = global.dyn_ref::<web_sys::WorkerGlobalScope>() {
        return Ok(match init {
            Some(init) => worker.fetch_with_str_and_init(url, init),
            None => worker.fetch_with_str(url),
        });
    }
    Err(format!("cannot load {url}: no fetch here"))
}

/// GETs `url` and returns the body, or a message naming the URL and the failure.
pub async fn bytes(url: &str) -> Result<Vec<u8>, String> {
    let promise = fetch(url, None)?;
    let response: Response = JsFuture::from(promise)
        .await
        .map_err(|_| format!("cannot load {url}: the network request failed"))?
        .dyn_into()
        .map_err(|_| format!("cannot load {url}: not a response"))?;
    if !response.ok() {
        return Err(format!("cannot load {url}: HTTP {}", response.status()));
    }
    let buffer = JsFuture::from(
        response
            .array_buffer()
            .map_err(|_| format!("cannot read {url}"))?,
    )
    .await
    .map_err(|_| format!("cannot read {url}"))?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// POSTs `body` as JSON to `url`; returns the status and the response text, or a message
/// naming the URL when the request itself fails.
pub async fn post_json(url: &str, body: &str) -> Result<(u16, String), String> {
    let init = web_sys::RequestInit::new();
    init.set_method("POST");
    let headers =
        web_sys::Headers::new().map_err(|_| format!("cannot post to {url}: no headers"))?;
    headers
        .set("content-type", "application/json")
        .map_err(|_| format!("cannot post to {url}: bad header"))?;
    init.set_headers(&headers);
    init.set_body(&wasm_bindgen::JsValue::from_str(body));
    let promise = fetch(url, Some(&init))?;
    let response: Response = JsFuture::from(promise)
        .await
        .map_err(|_| format!("cannot post to {url}: the network request failed"))?
        .dyn_into()
        .map_err(|_| format!("cannot post to {url}: not a response"))?;
    let text = JsFuture::from(
        response
            .text()
            .map_err(|_| format!("cannot read the answer of {url}"))?,
    )
    .await
    .map_err(|_| format!("cannot read the answer of {url}"))?
    .as_string()
    .unwrap_or_default();
    Ok((response.status(), text))
}
