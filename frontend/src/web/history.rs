//! The local history of generations: the user's last [`KEEP`] results, kept in the browser's
//! IndexedDB so that they survive a reload.
//!
//! The database "interdreamer" (version 1) has two object stores keyed by the same
//! auto-increment id: "summaries" holds what the history list shows (prompt, seed, object,
//! frame count, time, thumbnail; key path "id"), "sequences" the generated sequence's JSON
//! (out-of-line key), read only when an entry is opened.
//!
//! Requests that must join a transaction started earlier (the sequence after its summary's new
//! id, the pruning deletes after the key list) are made from the success handler of the
//! request before them, while the transaction is certainly still active, not after an `await`.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use js_sys::{Array, Function, Object, Promise, Reflect};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;
use web_sys::{
    IdbDatabase, IdbObjectStore, IdbObjectStoreParameters, IdbOpenDbRequest, IdbRequest,
    IdbTransaction, IdbTransactionMode,
};

use super::dom;
use crate::history_policy::{self, KEEP, MAX_SAFE_INTEGER};

const DB_NAME: &str = "interdreamer";
const DB_VERSION: u32 = 1;
const SUMMARIES: &str = "summaries";
const SEQUENCES: &str = "sequences";

// The fields of a record in "summaries".
const ID: &str = "id";
const PROMPT: &str = "prompt";
const SEED: &str = "seed";
const OBJECT: &str = "object";
const FRAMES: &str = "frames";
const CREATED_MS: &str = "createdMs";
const THUMBNAIL: &str = "thumbnail";

/// One kept generation, as the history list shows it (without its sequence JSON).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct HistorySummary {
    /// The entry's key in both stores (auto-increment: a newer entry has a larger id).
    pub id: u32,
    /// The prompt the user typed.
    pub prompt: String,
    /// The motion seed of the generation.
    pub seed: u64,
    /// The object the generation was made with.
    pub object: String,
    /// How many frames the sequence has.
    pub frames: u32,
    /// When the generation was made, in milliseconds since the Unix epoch (`Date.now()`).
    pub created_ms: f64,
    /// A JPEG or PNG `data:` URL of a still of the result, or empty when there is none.
    pub thumbnail: String,
}

/// A generation to keep: a [`HistorySummary`] before the store gives it its id.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NewEntry {
    /// The prompt the user typed.
    pub prompt: String,
    /// The motion seed, at most [`MAX_SAFE_INTEGER`] (it is kept as a JavaScript number).
    pub seed: u64,
    /// The object the generation was made with.
    pub object: String,
    /// How many frames the sequence has.
    pub frames: u32,
    /// When the generation was made, in milliseconds since the Unix epoch (`Date.now()`).
    pub created_ms: f64,
    /// A JPEG or PNG `data:` URL of a still of the result; anything else is kept as empty.
    pub thumbnail: String,
}

/// The open history database. Dropping it closes the connection.
pub(crate) struct History {
    db: IdbDatabase,
}

impl History {
    /// Opens (creating it on first use) the history database. Fails with "local history is
    /// unavailable in this browser: ..." where IndexedDB is missing or refused (some private
    /// modes).
    pub async fn open() -> Result<History, String> {
        let unavailable =
            |why: String| format!("local history is unavailable in this browser: {why}");
        let factory = dom::window()?
            .indexed_db()
            .map_err(|error| unavailable(describe(&error)))?
            .ok_or_else(|| unavailable("IndexedDB is turned off".to_string()))?;
        let request = factory
            .open_with_u32(DB_NAME, DB_VERSION)
            .map_err(|error| unavailable(describe(&error)))?;
        let upgrade_problem: Rc<RefCell<Option<String>>> = Rc::default();
        let on_upgrade = {
            let request = request.clone();
            let problem = Rc::clone(&upgrade_problem);
            Closure::<dyn FnMut()>::new(move || {
                if let Err(message) = create_stores(&request) {
                    *problem.borrow_mut() = Some(message);
                    // Fails the open request, so the database is not left half made.
                    if let Some(upgrade) = request.transaction() {
                        let _ = upgrade.abort();
                    }
                }
            })
        };
        request.set_onupgradeneeded(Some(on_upgrade.as_ref().unchecked_ref()));
        let outcome = settle(|resolve, reject| {
            request.set_onsuccess(Some(resolve));
            request.set_onerror(Some(reject));
        })
        .await;
        request.set_onupgradeneeded(None);
        request.set_onsuccess(None);
        request.set_onerror(None);
        drop(on_upgrade);
        if let Err(event) = outcome {
            let why = upgrade_problem
                .borrow_mut()
                .take()
                .unwrap_or_else(|| describe(&event));
            return Err(unavailable(format!("cannot open the database ({why})")));
        }
        let db = request
            .result()
            .map_err(|error| unavailable(describe(&error)))?
            .dyn_into::<IdbDatabase>()
            .map_err(|_| unavailable("the database did not open".to_string()))?;
        Ok(History { db })
    }

    /// Keeps a generation: its summary and its sequence JSON in one transaction, resolved once
    /// that transaction completes (so a full disk is an error here). Returns the new entry's
    /// id. Then removes the oldest entries beyond [`KEEP`], in a second transaction; a failure
    /// there is only logged, as the new entry is kept and the next add prunes again.
    pub async fn add(&self, entry: NewEntry, sequence_json: &str) -> Result<u32, String> {
        let failed = |why: String| format!("cannot keep this generation in local history: {why}");
        if entry.seed > MAX_SAFE_INTEGER {
            return Err(failed(format!(
                "the seed {} is too large to keep (the largest is {MAX_SAFE_INTEGER})",
                entry.seed
            )));
        }
        let record = summary_record(&entry).map_err(failed)?;
        let tx = self
            .transaction(&[SUMMARIES, SEQUENCES], IdbTransactionMode::Readwrite)
            .map_err(failed)?;
        let summaries = store(&tx, SUMMARIES).map_err(failed)?;
        let sequences = store(&tx, SEQUENCES).map_err(failed)?;
        let request = summaries
            .add(&record)
            .map_err(|error| failed(describe(&error)))?;
        let new_id: Rc<Cell<Option<u32>>> = Rc::default();
        let json = JsValue::from_str(sequence_json);
        let step = Step::after(&tx, &request, {
            let new_id = Rc::clone(&new_id);
            move |key| {
                let id = key
                    .as_f64()
                    .and_then(|key| history_policy::whole_number(key, u64::from(u32::MAX)))
                    .and_then(|key| u32::try_from(key).ok())
                    .ok_or_else(|| "the new entry got an unusable id".to_string())?;
                sequences
                    .put_with_key(&json, &key)
                    .map_err(|error| describe(&error))?;
                new_id.set(Some(id));
                Ok(())
            }
        });
        step.finish(&tx).await.map_err(failed)?;
        let id = new_id
            .get()
            .ok_or_else(|| failed("the new entry got no id".to_string()))?;
        if let Err(message) = self.prune(KEEP).await {
            web_sys::console::warn_1(&format!("cannot prune the local history: {message}").into());
        }
        Ok(id)
    }

    /// The kept generations, newest (highest id) first. Records that do not read back as a
    /// summary (a missing or wrong-typed field) are left out.
    pub async fn list(&self) -> Result<Vec<HistorySummary>, String> {
        let failed = |why: String| format!("cannot read the local history: {why}");
        let tx = self
            .transaction(&[SUMMARIES], IdbTransactionMode::Readonly)
            .map_err(failed)?;
        let request = store(&tx, SUMMARIES)
            .map_err(failed)?
            .get_all()
            .map_err(|error| failed(describe(&error)))?;
        let records = request_result(&request)
            .await
            .map_err(failed)?
            .dyn_into::<Array>()
            .map_err(|_| failed("the store did not answer with a list".to_string()))?;
        let mut summaries: Vec<HistorySummary> = records
            .iter()
            .filter_map(|record| summary_from_record(&record))
            .collect();
        summaries.sort_by_key(|summary| std::cmp::Reverse(summary.id));
        Ok(summaries)
    }

    /// The sequence JSON of entry `id`, or `None` when there is no such entry.
    pub async fn sequence(&self, id: u32) -> Result<Option<String>, String> {
        let failed = |why: String| format!("cannot read the kept generation #{id}: {why}");
        let tx = self
            .transaction(&[SEQUENCES], IdbTransactionMode::Readonly)
            .map_err(failed)?;
        let request = store(&tx, SEQUENCES)
            .map_err(failed)?
            .get(&JsValue::from(id))
            .map_err(|error| failed(describe(&error)))?;
        let value = request_result(&request).await.map_err(failed)?;
        if value.is_undefined() {
            return Ok(None);
        }
        value
            .as_string()
            .map(Some)
            .ok_or_else(|| failed("its sequence is damaged".to_string()))
    }

    /// Removes entry `id` from both stores (nothing to do when there is none), resolved once
    /// the transaction completes.
    pub async fn delete(&self, id: u32) -> Result<(), String> {
        let failed = |why: String| format!("cannot remove the kept generation #{id}: {why}");
        let tx = self
            .transaction(&[SUMMARIES, SEQUENCES], IdbTransactionMode::Readwrite)
            .map_err(failed)?;
        let key = JsValue::from(id);
        for name in [SUMMARIES, SEQUENCES] {
            store(&tx, name)
                .map_err(failed)?
                .delete(&key)
                .map_err(|error| failed(describe(&error)))?;
        }
        completion(&tx).await.map_err(failed)
    }

    /// Removes the oldest entries beyond the newest `keep`, from both stores, in one
    /// transaction.
    async fn prune(&self, keep: usize) -> Result<(), String> {
        let tx = self.transaction(&[SUMMARIES, SEQUENCES], IdbTransactionMode::Readwrite)?;
        let summaries = store(&tx, SUMMARIES)?;
        let sequences = store(&tx, SEQUENCES)?;
        let request = summaries.get_all_keys().map_err(|error| describe(&error))?;
        let step = Step::after(&tx, &request, move |keys| {
            let keys = keys
                .dyn_into::<Array>()
                .map_err(|_| "the store did not answer with a list".to_string())?;
            let ids: Vec<u32> = keys
                .iter()
                .filter_map(|key| key.as_f64())
                .filter_map(|key| history_policy::whole_number(key, u64::from(u32::MAX)))
                .filter_map(|key| u32::try_from(key).ok())
                .collect();
            for id in history_policy::ids_to_prune(&ids, keep) {
                let key = JsValue::from(id);
                for store in [&summaries, &sequences] {
                    store.delete(&key).map_err(|error| describe(&error))?;
                }
            }
            Ok(())
        });
        step.finish(&tx).await
    }

    /// A transaction over the stores `names`.
    fn transaction(
        &self,
        names: &[&str],
        mode: IdbTransactionMode,
    ) -> Result<IdbTransaction, String> {
        let list = Array::new();
        for name in names {
            list.push(&JsValue::from_str(name));
        }
        self.db
            .transaction_with_str_sequence_and_mode(&list, mode)
            .map_err(|error| describe(&error))
    }
}

impl Drop for History {
    fn drop(&mut self) {
        self.db.close();
    }
}

/// Makes the two object stores (those not there yet), from the open request's
/// `upgradeneeded` handler.
fn create_stores(request: &IdbOpenDbRequest) -> Result<(), String> {
    let db = request
        .result()
        .map_err(|error| describe(&error))?
        .dyn_into::<IdbDatabase>()
        .map_err(|_| "no database to upgrade".to_string())?;
    let existing = db.object_store_names();
    if !existing.contains(SUMMARIES) {
        let parameters = IdbObjectStoreParameters::new();
        parameters.set_key_path(&JsValue::from_str(ID));
        parameters.set_auto_increment(true);
        db.create_object_store_with_optional_parameters(SUMMARIES, &parameters)
            .map_err(|error| describe(&error))?;
    }
    if !existing.contains(SEQUENCES) {
        db.create_object_store(SEQUENCES)
            .map_err(|error| describe(&error))?;
    }
    Ok(())
}

/// The store `name` of transaction `tx`.
fn store(tx: &IdbTransaction, name: &str) -> Result<IdbObjectStore, String> {
    tx.object_store(name).map_err(|error| describe(&error))
}

/// The "summaries" record of `entry` (its id is added by the store).
fn summary_record(entry: &NewEntry) -> Result<Object, String> {
    let thumbnail = if history_policy::is_thumbnail_url(&entry.thumbnail) {
        entry.thumbnail.as_str()
    } else {
        ""
    };
    let record = Object::new();
    let fields = [
        (PROMPT, JsValue::from_str(&entry.prompt)),
        // Exact: the seed was checked to be at most 2^53 - 1.
        (SEED, JsValue::from_f64(entry.seed as f64)),
        (OBJECT, JsValue::from_str(&entry.object)),
        (FRAMES, JsValue::from(entry.frames)),
        (CREATED_MS, JsValue::from_f64(entry.created_ms)),
        (THUMBNAIL, JsValue::from_str(thumbnail)),
    ];
    for (name, value) in fields {
        Reflect::set(&record, &JsValue::from_str(name), &value)
            .map_err(|_| format!("cannot build the record (field {name})"))?;
    }
    Ok(record)
}

/// The summary in a "summaries" record, or `None` when a field is missing or of the wrong
/// type. A thumbnail that is not an image data URL reads as empty.
fn summary_from_record(record: &JsValue) -> Option<HistorySummary> {
    // `Reflect.get` throws on a record that is not an object, which reads as missing here.
    let field = |name: &str| Reflect::get(record, &JsValue::from_str(name)).ok();
    let number = |name: &str| field(name)?.as_f64();
    let text = |name: &str| field(name)?.as_string();
    let id = history_policy::whole_number(number(ID)?, u64::from(u32::MAX))?;
    let frames = history_policy::whole_number(number(FRAMES)?, u64::from(u32::MAX))?;
    let created_ms = number(CREATED_MS).filter(|ms| ms.is_finite())?;
    let thumbnail = text(THUMBNAIL)?;
    Some(HistorySummary {
        id: u32::try_from(id).ok()?,
        prompt: text(PROMPT)?,
        seed: history_policy::whole_number(number(SEED)?, MAX_SAFE_INTEGER)?,
        object: text(OBJECT)?,
        frames: u32::try_from(frames).ok()?,
        created_ms,
        thumbnail: if history_policy::is_thumbnail_url(&thumbnail) {
            thumbnail
        } else {
            String::new()
        },
    })
}

/// Runs `install` with a new promise's `resolve` and `reject` functions, to set as event
/// handlers, and waits for the promise: `Ok(event)` or `Err(event)`. The handlers are the
/// promise's own functions, so there is no Rust closure to keep alive or to leak.
async fn settle(install: impl FnOnce(&Function, &Function)) -> Result<JsValue, JsValue> {
    let mut install = Some(install);
    let promise = Promise::new(&mut |resolve, reject| {
        if let Some(install) = install.take() {
            install(&resolve, &reject);
        }
    });
    JsFuture::from(promise).await
}

/// Waits for `tx` to complete; an error or an abort (a full disk, a failed request) is the
/// error's description.
async fn completion(tx: &IdbTransaction) -> Result<(), String> {
    let outcome = settle(|resolve, reject| {
        tx.set_oncomplete(Some(resolve));
        tx.set_onerror(Some(reject));
        tx.set_onabort(Some(reject));
    })
    .await;
    tx.set_oncomplete(None);
    tx.set_onerror(None);
    tx.set_onabort(None);
    outcome.map(|_| ()).map_err(|event| describe(&event))
}

/// Waits for `request` to succeed and returns its result.
async fn request_result(request: &IdbRequest) -> Result<JsValue, String> {
    let outcome = settle(|resolve, reject| {
        request.set_onsuccess(Some(resolve));
        request.set_onerror(Some(reject));
    })
    .await;
    request.set_onsuccess(None);
    request.set_onerror(None);
    outcome.map_err(|event| describe(&event))?;
    request.result().map_err(|error| describe(&error))
}

/// Work run from a request's success handler with the request's result, while its
/// transaction is active, so that the requests it makes join that transaction. An error
/// aborts the transaction. Keeps its handler alive until dropped.
struct Step {
    request: IdbRequest,
    problem: Rc<RefCell<Option<String>>>,
    _handler: Closure<dyn FnMut()>,
}

impl Step {
    /// Runs `work` when `request` (of transaction `tx`) succeeds.
    fn after(
        tx: &IdbTransaction,
        request: &IdbRequest,
        mut work: impl FnMut(JsValue) -> Result<(), String> + 'static,
    ) -> Step {
        let problem: Rc<RefCell<Option<String>>> = Rc::default();
        let handler = {
            let tx = tx.clone();
            let request = request.clone();
            let problem = Rc::clone(&problem);
            Closure::<dyn FnMut()>::new(move || {
                let done = request
                    .result()
                    .map_err(|error| describe(&error))
                    .and_then(&mut work);
                if let Err(message) = done {
                    *problem.borrow_mut() = Some(message);
                    let _ = tx.abort();
                }
            })
        };
        request.set_onsuccess(Some(handler.as_ref().unchecked_ref()));
        Step {
            request: request.clone(),
            problem,
            _handler: handler,
        }
    }

    /// Waits for `tx` to complete; the error is this step's own when it aborted `tx`.
    async fn finish(self, tx: &IdbTransaction) -> Result<(), String> {
        let done = completion(tx).await;
        let problem = self.problem.borrow_mut().take();
        match (done, problem) {
            (Err(_), Some(message)) => Err(message),
            (done, _) => done,
        }
    }
}

impl Drop for Step {
    fn drop(&mut self) {
        // Before the handler is freed, so that the request never calls a dropped closure.
        self.request.set_onsuccess(None);
    }
}

/// A readable description of an IndexedDB failure: a thrown `DOMException`, or an `error` or
/// `abort` event (whose target, a request or a transaction, holds the `DOMException`).
fn describe(value: &JsValue) -> String {
    let error = match value.dyn_ref::<web_sys::Event>() {
        // A request's `error` throws while it is pending: no error to tell then.
        Some(event) => event
            .target()
            .and_then(|target| Reflect::get(&target, &JsValue::from_str("error")).ok())
            .unwrap_or(JsValue::NULL),
        None => value.clone(),
    };
    if error.is_null() || error.is_undefined() {
        return "the operation was aborted".to_string();
    }
    let text = |name: &str| {
        Reflect::get(&error, &JsValue::from_str(name))
            .ok()
            .and_then(|value| value.as_string())
            .filter(|text| !text.is_empty())
    };
    match (text("name"), text("message")) {
        (Some(name), Some(message)) => format!("{name}: {message}"),
        (Some(text), None) | (None, Some(text)) => text,
        (None, None) => error
            .as_string()
            .unwrap_or_else(|| "unknown error".to_string()),
    }
}
