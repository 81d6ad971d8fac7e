//! The share store under a crash: the real `interdreamer serve` process takes concurrent shares,
//! is killed with SIGKILL in the middle of them, and restarts on the same database. Every share
//! whose id was acknowledged must come back byte for byte, and the database must be intact.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use interdreamer_core::body::BodyModel;
use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
use interdreamer_core::object::by_id;
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::sequence::{Generator, Sequence};

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

/// Valid sequence documents, one per seed, so that every share is a different body.
fn sequence_json(seed: u64) -> String {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let rig = Rig::for_body(&body).unwrap();
    let prompt = "a person kicks the ball";
    let plan = plan_builtin(prompt).unwrap();
    let spec = ObjectSpec::from_category(by_id(plan.object_id()).unwrap());
    let motion = synthesize(&plan, &rig, &spec, seed).unwrap();
    let generator = Generator {
        name: "interdreamer".into(),
        version: "crash-test".into(),
        object_motion: "intended".into(),
        initial_object_pose: None,
    };
    Sequence::from_motion(prompt, seed, &plan, &motion, &body.name, generator)
        .unwrap()
        .to_json()
}

/// Starts the server on a free port over `db`; returns the process and its base URL. The caller
/// kills and waits for the process.
#[allow(clippy::zombie_processes)]
fn start(web_root: &Path, db: &Path) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_interdreamer"))
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--share-rate-per-min",
            "0",
        ])
        .arg("--web-root")
        .arg(web_root)
        .arg("--database-url")
        .arg(format!("sqlite://{}", db.display()))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut line = String::new();
    let mut reader = BufReader::new(stdout);
    loop {
        line.clear();
        if reader.read_line(&mut line).unwrap_or(0) == 0 {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the server exited before it listened");
        }
        if let Some(url) = line.trim().strip_prefix("interdreamer listening on ") {
            // Keep reading stdout in the background so the server never blocks on it.
            std::thread::spawn(move || for _ in reader.lines() {});
            return (child, url.trim_end_matches('/').to_string());
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn every_acknowledged_share_survives_kill_9_mid_load() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("index.html"), "<!doctype html>").unwrap();
    let db = dir.path().join("data/shares.db");
    let (mut server, url) = start(dir.path(), &db);
    let documents: Arc<Vec<String>> = Arc::new((1..=8).map(sequence_json).collect());
    let acknowledged: Arc<Mutex<Vec<(String, usize)>>> = Arc::default();
    let stop = Arc::new(AtomicBool::new(false));
    let client = reqwest::Client::new();

    // Eight concurrent writers, each posting documents until the server is gone.
    let mut writers = Vec::new();
    for w in 0..8 {
        let (client, url, documents, acknowledged, stop) = (
            client.clone(),
            url.clone(),
            documents.clone(),
            acknowledged.clone(),
            stop.clone(),
        );
        writers.push(tokio::spawn(async move {
            let mut k = w;
            while !stop.load(Ordering::Relaxed) {
                let doc = k % documents.len();
                k += 1;
                let sent = client
                    .post(format!("{url}/api/share"))
                    .header("content-type", "application/json")
                    .body(documents[doc].clone())
                    .send()
                    .await;
                let Ok(response) = sent else { break };
                if response.status() != reqwest::StatusCode::CREATED {
                    break;
                }
                // Acknowledged only once the whole answer with the id has arrived.
                let Ok(answer) = response.json::<serde_json::Value>().await else {
                    break;
                };
                let id = answer["id"].as_str().unwrap().to_string();
                acknowledged.lock().unwrap().push((id, doc));
            }
        }));
    }
    let deadline = Instant::now() + Duration::from_secs(120);
    while acknowledged.lock().unwrap().len() < 150 {
        assert!(
            Instant::now() < deadline,
            "too few shares were acknowledged"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    // SIGKILL while the writers are still posting: no shutdown, no flush.
    server.kill().unwrap();
    server.wait().unwrap();
    stop.store(true, Ordering::Relaxed);
    for writer in writers {
        writer.await.unwrap();
    }
    let acknowledged = acknowledged.lock().unwrap().clone();

    // The database is intact, and the restarted server has every acknowledged share.
    {
        let conn = rusqlite::Connection::open(&db).unwrap();
        let check: String = conn
            .query_row("PRAGMA integrity_check", [], |row| row.get(0))
            .unwrap();
        assert_eq!(check, "ok");
    }
    let (mut server, url) = start(dir.path(), &db);
    let mut ids = std::collections::HashSet::new();
    for (id, doc) in &acknowledged {
        assert!(ids.insert(id.clone()), "id {id} was given twice");
        let response = client
            .get(format!("{url}/api/share/{id}"))
            .send()
            .await
            .unwrap();
        assert_eq!(
            response.status(),
            reqwest::StatusCode::OK,
            "share {id} is lost"
        );
        assert_eq!(
            response.text().await.unwrap(),
            documents[*doc],
            "share {id} changed"
        );
    }
    println!(
        "{} acknowledged shares survived kill -9",
        acknowledged.len()
    );
    server.kill().unwrap();
    server.wait().unwrap();
}
