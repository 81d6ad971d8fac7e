//! Fetching bytes over HTTP from the page's own origin.

use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::Response;

use super::dom;

/// GETs `url` and returns the body, or a message naming the URL and the failure.
pub async fn bytes(url: &str) -> Result<Vec<u8>, String> {
    let promise = dom::window()?.fetch_with_str(url);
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
