//! The real `interdreamer serve` against clients that hold connections: idle and slowloris
//! connections are closed after the header timeout, the server answers while 2,000 idle
//! connections are open, the connection cap holds new ones back (and says so), and SIGTERM drains
//! and exits by the deadline with a half-sent request still open.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

struct Server {
    child: Child,
    addr: SocketAddr,
    stderr: Arc<Mutex<String>>,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts the server on a free port with `args`; its log collects in `stderr`.
fn start(args: &[&str]) -> Server {
    start_with(args, Command::new(env!("CARGO_BIN_EXE_interdreamer")))
}

/// [`start`] from a prepared command. The returned [`Server`] kills and waits for the process
/// when dropped.
#[allow(clippy::zombie_processes)]
fn start_with(args: &[&str], mut command: Command) -> Server {
    let db = tempfile::tempdir().unwrap().keep().join("shares.db");
    let mut child = command
        .args(["serve", "--addr", "127.0.0.1:0", "--web-root"])
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/../static"))
        .arg("--database-url")
        .arg(format!("sqlite://{}", db.display()))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = Arc::new(Mutex::new(String::new()));
    let log = stderr.clone();
    let err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            log.lock().unwrap().push_str(&line);
            log.lock().unwrap().push('\n');
        }
    });
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    loop {
        line.clear();
        assert!(
            reader.read_line(&mut line).unwrap_or(0) > 0,
            "the server exited before it listened: {}",
            stderr.lock().unwrap()
        );
        if let Some(url) = line
            .trim()
            .strip_prefix("interdreamer listening on http://")
        {
            std::thread::spawn(move || for _ in reader.lines() {});
            let addr = url.trim_end_matches('/').parse().unwrap();
            return Server {
                child,
                addr,
                stderr,
            };
        }
    }
}

/// One `GET path` on a fresh connection; the whole response, or the error.
fn get(addr: SocketAddr, path: &str, timeout: Duration) -> std::io::Result<String> {
    let mut s = TcpStream::connect_timeout(&addr, timeout)?;
    s.set_read_timeout(Some(timeout))?;
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n"
    )?;
    let mut out = String::new();
    s.read_to_string(&mut out)?;
    Ok(out)
}

/// Waits until the server closes `s` (EOF or reset), up to `limit`; how long that took, or
/// `None` if it stayed open. A 408 answer before the close counts as closing.
fn closed_within(s: &mut TcpStream, limit: Duration) -> Option<Duration> {
    let start = Instant::now();
    s.set_read_timeout(Some(limit)).unwrap();
    let mut buf = [0u8; 512];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return Some(start.elapsed()),
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return None,
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => return None,
            Err(_) => return Some(start.elapsed()),
        }
        if start.elapsed() > limit {
            return None;
        }
    }
}

/// Raises this process's soft open-file limit to the hard one, for thousands of client sockets.
fn raise_open_files() {
    use rustix::process::{Resource, Rlimit, getrlimit, setrlimit};
    let limit = getrlimit(Resource::Nofile);
    let _ = setrlimit(
        Resource::Nofile,
        Rlimit {
            current: limit.maximum,
            maximum: limit.maximum,
        },
    );
}

#[test]
fn idle_and_slowloris_connections_are_closed_after_the_header_timeout() {
    let server = start(&["--header-timeout-s", "1"]);
    let mut idle: Vec<TcpStream> = (0..20)
        .map(|_| TcpStream::connect(server.addr).unwrap())
        .collect();
    let mut slow: Vec<TcpStream> = (0..20)
        .map(|_| {
            let mut s = TcpStream::connect(server.addr).unwrap();
            s.write_all(b"GET /healthz HTTP/1.1\r\nHost: loc").unwrap();
            s
        })
        .collect();
    for s in idle.iter_mut().chain(slow.iter_mut()) {
        let took = closed_within(s, Duration::from_secs(5));
        assert!(
            took.is_some_and(|t| t < Duration::from_secs(4)),
            "a connection that sent no whole header stayed open: {took:?}"
        );
    }
    // The server itself is fine.
    let ok = get(server.addr, "/healthz", Duration::from_secs(5)).unwrap();
    assert!(ok.starts_with("HTTP/1.1 200"), "{ok}");
}

#[test]
fn the_server_answers_while_two_thousand_idle_connections_are_open() {
    raise_open_files();
    // Started as many systems start services, with a soft limit of 1,024 open files.
    let mut command = Command::new(env!("CARGO_BIN_EXE_interdreamer"));
    // SAFETY: the closure only calls setrlimit, which is async-signal-safe, between fork and exec.
    unsafe {
        use std::os::unix::process::CommandExt;
        command.pre_exec(|| {
            use rustix::process::{Resource, Rlimit, getrlimit, setrlimit};
            let hard = getrlimit(Resource::Nofile).maximum;
            setrlimit(
                Resource::Nofile,
                Rlimit {
                    current: Some(1024),
                    maximum: hard,
                },
            )
            .map_err(std::io::Error::from)
        });
    }
    let server = start_with(&[], command);
    let idle: Vec<TcpStream> = (0..2000)
        .map(|_| TcpStream::connect(server.addr).unwrap())
        .collect();
    // Let the server accept them all.
    std::thread::sleep(Duration::from_millis(500));
    let start = Instant::now();
    let ok = get(server.addr, "/healthz", Duration::from_secs(5)).unwrap();
    let took = start.elapsed();
    println!(
        "/healthz with {} idle connections open: {took:?}",
        idle.len()
    );
    assert!(ok.starts_with("HTTP/1.1 200"), "{ok}");
    assert!(took < Duration::from_secs(1), "{took:?}");
    assert!(
        !server
            .stderr
            .lock()
            .unwrap()
            .contains("Too many open files")
    );
    // The gauge counts them (and the request that asks) once the server has accepted them all:
    // on a loaded machine that can take longer than the half second above (and well under the
    // header timeout that would close them).
    let deadline = Instant::now() + Duration::from_secs(8);
    let open = loop {
        let metrics = get(server.addr, "/metrics", Duration::from_secs(5)).unwrap();
        let open: i64 = metrics
            .lines()
            .find_map(|l| l.strip_prefix("interdreamer_open_connections "))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("no gauge in {metrics}"));
        if open > 2000 || Instant::now() > deadline {
            break open;
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(open > 2000, "{open}");
}

#[test]
fn past_the_connection_cap_new_connections_wait_and_the_log_says_so() {
    let server = start(&["--max-connections", "4"]);
    let mut held: Vec<TcpStream> = (0..4)
        .map(|_| TcpStream::connect(server.addr).unwrap())
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // A fifth connection is not served while four are open...
    let waiting = get(server.addr, "/healthz", Duration::from_millis(700));
    assert!(waiting.is_err(), "served past the cap: {waiting:?}");
    // ...and is served once one closes.
    held.pop();
    let ok = get(server.addr, "/healthz", Duration::from_secs(5)).unwrap();
    assert!(ok.starts_with("HTTP/1.1 200"), "{ok}");
    let log = server.stderr.lock().unwrap().clone();
    assert!(log.contains("connection limit reached"), "{log}");
}

#[test]
fn sigterm_stops_accepting_and_exits_by_the_drain_deadline() {
    let mut server = start(&["--drain-s", "1", "--header-timeout-s", "30"]);
    // A half-sent request, which would otherwise hold the server for the 30 s header timeout.
    let mut slow = TcpStream::connect(server.addr).unwrap();
    slow.write_all(b"GET /healthz HTTP/1.1\r\n").unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let pid = rustix::process::Pid::from_raw(server.child.id() as i32).unwrap();
    rustix::process::kill_process(pid, rustix::process::Signal::TERM).unwrap();
    let start = Instant::now();
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        TcpStream::connect_timeout(&server.addr, Duration::from_millis(500)).is_err(),
        "a new connection was accepted after SIGTERM"
    );
    let status = loop {
        if let Some(status) = server.child.try_wait().unwrap() {
            break status;
        }
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "still running 5 s after SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    println!("exited {:?} after SIGTERM: {status}", start.elapsed());
    assert!(status.success(), "{status}");
    assert!(start.elapsed() < Duration::from_secs(3));
    let log = server.stderr.lock().unwrap().clone();
    assert!(log.contains("SIGTERM"), "{log}");
}
