//! Serving connections on the open internet: HTTP/1 through hyper with a timer, so a client that
//! sends no header (idle) or a header byte by byte (slowloris) is closed after the header timeout;
//! a cap on open connections, past which new ones wait in the listen backlog; and a graceful
//! shutdown on SIGINT or SIGTERM that stops accepting, lets in-flight requests finish, and exits by
//! the drain deadline whatever the clients do.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::connect_info::ConnectInfo;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;

/// How connections are bounded.
#[derive(Debug, Clone, clap::Args)]
pub struct ConnectionConfig {
    /// The most connections open at once; past it new ones wait in the listen backlog until one
    /// closes. Lowered to fit the process's open-file limit.
    #[arg(long, env = "INTERDREAMER_MAX_CONNECTIONS", default_value_t = 4096)]
    pub max_connections: usize,
    /// Seconds a client has to send a request's whole header, on a new connection and between
    /// requests on a kept-alive one; then the connection is closed.
    #[arg(
        long = "header-timeout-s",
        env = "INTERDREAMER_HEADER_TIMEOUT_S",
        default_value_t = 10.0
    )]
    pub header_timeout_s: f64,
    /// Seconds in-flight requests get to finish after SIGINT or SIGTERM before the process exits.
    #[arg(long = "drain-s", env = "INTERDREAMER_DRAIN_S", default_value_t = 10.0)]
    pub drain_s: f64,
}

/// Seconds as a duration, clamped to [0.05 s, 1 h] (a bad flag never disables the timeout).
fn seconds(s: f64) -> Duration {
    Duration::from_secs_f64(if s.is_finite() {
        s.clamp(0.05, 3600.0)
    } else {
        10.0
    })
}

/// Resolves when the process is asked to stop: SIGINT (Ctrl-C) or, on Unix, SIGTERM (what
/// systemd, Docker and Kubernetes send).
pub async fn shutdown_signal() {
    let interrupt = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(e) => {
                tracing::warn!(error = %e, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = interrupt => tracing::info!("SIGINT: shutting down"),
        () = terminate => tracing::info!("SIGTERM: shutting down"),
    }
}

/// Serves `app` on `listener` until `shutdown` resolves, then drains (see the module docs).
pub async fn serve(
    listener: TcpListener,
    app: Router,
    config: &ConnectionConfig,
    shutdown: impl Future<Output = ()>,
) {
    let permits = Arc::new(Semaphore::new(config.max_connections.max(1)));
    let header_timeout = seconds(config.header_timeout_s);
    let graceful = GracefulShutdown::new();
    let mut at_cap = false;
    tokio::pin!(shutdown);
    loop {
        if permits.available_permits() == 0 && !at_cap {
            at_cap = true;
            tracing::warn!(
                max_connections = config.max_connections,
                "connection limit reached: new connections wait until one closes"
            );
        }
        let permit = tokio::select! {
            permit = permits.clone().acquire_owned() => match permit {
                Ok(p) => p,
                Err(_) => break,
            },
            () = &mut shutdown => break,
        };
        let (stream, remote) = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok(a) => a,
                Err(e) => {
                    // Out of file descriptors or a reset before accept: back off, go on.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        at_cap = false;
        let service = TowerToHyperService::new(
            tower::ServiceBuilder::new()
                .layer(axum::Extension(ConnectInfo(remote)))
                .service(app.clone()),
        );
        let mut builder = hyper::server::conn::http1::Builder::new();
        builder
            .timer(TokioTimer::new())
            .header_read_timeout(header_timeout);
        let connection = graceful.watch(builder.serve_connection(TokioIo::new(stream), service));
        crate::metrics::METRICS.connections(1);
        tokio::spawn(async move {
            if let Err(e) = connection.await {
                tracing::debug!(%remote, error = %e, "connection closed with an error");
            }
            crate::metrics::METRICS.connections(-1);
            drop(permit);
        });
    }
    // Stop accepting: new connections are refused from here on.
    drop(listener);
    let drain = seconds(config.drain_s);
    tokio::select! {
        () = graceful.shutdown() => tracing::info!("every connection finished"),
        () = tokio::time::sleep(drain) => tracing::warn!(
            drain_s = drain.as_secs_f64(),
            "drain deadline passed: closing the connections still open"
        ),
    }
}

/// The connection cap that fits `open_files` descriptors, keeping 64 for the process's own files
/// (the share store, assets being read, logs).
pub fn cap_for_open_files(max_connections: usize, open_files: u64) -> usize {
    let room = usize::try_from(open_files.saturating_sub(64)).unwrap_or(usize::MAX);
    max_connections.min(room).max(1)
}
