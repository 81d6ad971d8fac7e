//! The contact maps in the page: fetched per object category from `/api/retrieval/{category}`
//! on the first generation with that object, and kept for the next ones.

use std::collections::HashMap;
use std::rc::Rc;

use interdreamer_core::retrieval::ContactMapDb;

use super::fetch;

/// Contact maps by category id.
#[derive(Default)]
pub struct PageContactMaps {
    by_category: HashMap<String, Rc<ContactMapDb>>,
}

impl PageContactMaps {
    /// The maps of `category`, if fetched before.
    pub fn cached(&self, category: &str) -> Option<Rc<ContactMapDb>> {
        self.by_category.get(category).cloned()
    }

    /// Keeps the maps of `category`.
    pub fn insert(&mut self, category: &str, maps: Rc<ContactMapDb>) {
        self.by_category.insert(category.to_string(), maps);
    }
}

/// Fetches and decodes the maps of `category`.
pub async fn fetch_maps(category: &str) -> Result<Rc<ContactMapDb>, String> {
    let url = format!(
        "/api/retrieval/{}",
        String::from(js_sys::encode_uri_component(category))
    );
    let bytes = fetch::bytes(&url).await?;
    Ok(Rc::new(
        ContactMapDb::decode(&bytes).map_err(|e| format!("{url}: {e}"))?,
    ))
}
