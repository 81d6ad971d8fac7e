//! Per-client rate limits on the routes that cost money or storage: `POST /api/plan` (each one
//! may be an LLM call) and `POST /api/share` (each one is a row on disk).
//!
//! A token bucket per client IP address: `per_minute` requests a minute on average, bursts of up
//! to `burst`. A request over the limit gets 429 with `Retry-After` (whole seconds until a token
//! is back) and a JSON error, before its body is read. The client is the TCP peer, or with
//! `--trust-forwarded-for` (behind a reverse proxy that appends it) the last address of the last
//! `X-Forwarded-For` line, the one the proxy wrote (a client can write its own lines and entries
//! before it). IPv6 clients are limited per /64, the block one host is usually given. The table
//! of clients is bounded: past [`MAX_TRACKED_CLIENTS`], clients
//! whose bucket has refilled are forgotten (they would start full anyway).

use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::extract::{ConnectInfo, Request, State};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::AppError;

/// How many clients one limiter tracks before it forgets those with a full bucket.
pub const MAX_TRACKED_CLIENTS: usize = 100_000;

/// The rate-limit flags of `interdreamer serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct RateLimitConfig {
    /// Requests a minute one client may make to `POST /api/plan` (0: no limit).
    #[arg(long, env = "INTERDREAMER_PLAN_RATE_PER_MIN", default_value_t = 30)]
    pub plan_rate_per_min: u32,
    /// Requests one client may make to `POST /api/plan` in a burst.
    #[arg(long, env = "INTERDREAMER_PLAN_BURST", default_value_t = 10)]
    pub plan_burst: u32,
    /// Shares a minute one client may store with `POST /api/share` (0: no limit).
    #[arg(long, env = "INTERDREAMER_SHARE_RATE_PER_MIN", default_value_t = 10)]
    pub share_rate_per_min: u32,
    /// Shares one client may store in a burst.
    #[arg(long, env = "INTERDREAMER_SHARE_BURST", default_value_t = 5)]
    pub share_burst: u32,
    /// Take the client address from the last `X-Forwarded-For` entry (only behind a reverse
    /// proxy that sets it; otherwise clients could pick their own address).
    #[arg(
        long,
        env = "INTERDREAMER_TRUST_FORWARDED_FOR",
        default_value_t = false
    )]
    pub trust_forwarded_for: bool,
}

/// The limiters of the app: one per limited route, `None` for no limit.
#[derive(Clone, Default)]
pub struct RateLimits {
    pub plan: Option<Arc<RateLimiter>>,
    pub share: Option<Arc<RateLimiter>>,
}

impl RateLimits {
    /// No limits (what in-process tests and tools use).
    pub fn none() -> Self {
        Self::default()
    }

    pub fn from_config(config: &RateLimitConfig) -> Self {
        let limiter = |per_minute, burst| {
            RateLimiter::new(per_minute, burst, config.trust_forwarded_for).map(Arc::new)
        };
        Self {
            plan: limiter(config.plan_rate_per_min, config.plan_burst),
            share: limiter(config.share_rate_per_min, config.share_burst),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Bucket {
    tokens: f64,
    updated: Instant,
}

/// A token bucket per client address.
#[derive(Debug)]
pub struct RateLimiter {
    per_second: f64,
    burst: f64,
    trust_forwarded_for: bool,
    buckets: Mutex<HashMap<IpAddr, Bucket>>,
}

impl RateLimiter {
    /// A limiter of `per_minute` requests a minute with bursts of `burst` (at least 1); `None`
    /// when `per_minute` is 0 (no limit).
    pub fn new(per_minute: u32, burst: u32, trust_forwarded_for: bool) -> Option<Self> {
        (per_minute > 0).then(|| Self {
            per_second: f64::from(per_minute) / 60.0,
            burst: f64::from(burst.max(1)),
            trust_forwarded_for,
            buckets: Mutex::new(HashMap::new()),
        })
    }

    /// Takes a token for `client` at `now`; over the limit, the whole seconds until one is back.
    pub fn check(&self, client: IpAddr, now: Instant) -> Result<(), u64> {
        // A poisoned lock only means another request panicked mid-update; the counts are
        // still usable.
        let mut buckets = self
            .buckets
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if buckets.len() >= MAX_TRACKED_CLIENTS && !buckets.contains_key(&client) {
            let (per_second, burst) = (self.per_second, self.burst);
            buckets.retain(|_, b| refilled(b, now, per_second, burst) < burst);
        }
        let bucket = buckets.entry(client).or_insert(Bucket {
            tokens: self.burst,
            updated: now,
        });
        bucket.tokens = refilled(bucket, now, self.per_second, self.burst);
        bucket.updated = now.max(bucket.updated);
        if bucket.tokens >= 1.0 {
            bucket.tokens -= 1.0;
            Ok(())
        } else {
            let wait_s = (1.0 - bucket.tokens) / self.per_second;
            Err(wait_s.ceil().max(1.0) as u64)
        }
    }

    /// How many clients are tracked now.
    pub fn tracked_clients(&self) -> usize {
        self.buckets.lock().map(|b| b.len()).unwrap_or(0)
    }

    /// The client of `request`: see the module docs. Without a peer address (in-process
    /// tests), every request is one client.
    fn client_of(&self, request: &Request) -> IpAddr {
        if self.trust_forwarded_for
            && let Some(ip) = request
                .headers()
                .get_all("x-forwarded-for")
                .iter()
                .next_back()
                .and_then(|v| v.to_str().ok())
                .and_then(|v| v.rsplit(',').next())
                .and_then(forwarded_address)
        {
            return bucket_of(ip);
        }
        request
            .extensions()
            .get::<ConnectInfo<SocketAddr>>()
            .map_or(IpAddr::V4(Ipv4Addr::UNSPECIFIED), |c| bucket_of(c.0.ip()))
    }
}

/// The address an `X-Forwarded-For` entry names: a bare address, an IPv4 address with a port, or
/// a bracketed IPv6 address with or without a port.
fn forwarded_address(entry: &str) -> Option<IpAddr> {
    let entry = entry.trim();
    entry
        .parse::<IpAddr>()
        .ok()
        .or_else(|| entry.parse::<SocketAddr>().ok().map(|a| a.ip()))
        .or_else(|| {
            entry
                .strip_prefix('[')
                .and_then(|e| e.strip_suffix(']'))
                .and_then(|e| e.parse().ok())
        })
}

/// The bucket of an address: itself for IPv4 (and IPv4-mapped IPv6), its /64 for IPv6.
pub fn bucket_of(ip: IpAddr) -> IpAddr {
    match ip {
        IpAddr::V6(v6) => match v6.to_ipv4_mapped() {
            Some(v4) => IpAddr::V4(v4),
            None => IpAddr::V6(Ipv6Addr::from(u128::from(v6) & !u128::from(u64::MAX))),
        },
        v4 => v4,
    }
}

fn refilled(bucket: &Bucket, now: Instant, per_second: f64, burst: f64) -> f64 {
    let elapsed = now
        .checked_duration_since(bucket.updated)
        .unwrap_or(Duration::ZERO);
    (bucket.tokens + elapsed.as_secs_f64() * per_second).min(burst)
}

/// The middleware: 429 with `Retry-After` over the limit, else the route.
pub async fn limit(
    State(limiter): State<Arc<RateLimiter>>,
    request: Request,
    next: Next,
) -> Response {
    let client = limiter.client_of(&request);
    match limiter.check(client, Instant::now()) {
        Ok(()) => next.run(request).await,
        Err(retry_after_s) => {
            tracing::info!(%client, retry_after_s, path = %request.uri().path(), "rate limited");
            AppError::TooManyRequests { retry_after_s }.into_response()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forwarded(lines: &[&str]) -> IpAddr {
        let limiter = RateLimiter::new(60, 1, true).unwrap();
        let mut request = axum::http::Request::builder();
        for line in lines {
            request = request.header("x-forwarded-for", *line);
        }
        let mut request = request.body(axum::body::Body::empty()).unwrap();
        request
            .extensions_mut()
            .insert(ConnectInfo(SocketAddr::from(([127, 0, 0, 1], 9))));
        limiter.client_of(&request)
    }

    #[test]
    fn the_proxys_entry_is_the_client_however_the_client_writes_its_own() {
        let proxy_saw = IpAddr::V4(Ipv4Addr::new(203, 0, 113, 7));
        // The client's own line comes first; the proxy appends its line last.
        assert_eq!(forwarded(&["1.1.1.1", "9.9.9.9, 203.0.113.7"]), proxy_saw);
        assert_eq!(forwarded(&["1.1.1.1, 203.0.113.7"]), proxy_saw);
        // An entry with a port is still its address, not the proxy's.
        assert_eq!(forwarded(&["203.0.113.7:51234"]), proxy_saw);
        assert_eq!(
            forwarded(&["[2001:db8:1:2:3:4:5:6]:443"]),
            "2001:db8:1:2::".parse::<IpAddr>().unwrap()
        );
        // Garbage falls back to the peer.
        assert_eq!(forwarded(&["unknown"]), IpAddr::V4(Ipv4Addr::LOCALHOST));
    }

    #[test]
    fn ipv6_clients_share_a_bucket_per_64_and_mapped_ipv4_is_ipv4() {
        let a: IpAddr = "2001:db8:aa:bb:1::1".parse().unwrap();
        let b: IpAddr = "2001:db8:aa:bb:ffff::9".parse().unwrap();
        let c: IpAddr = "2001:db8:aa:bc::1".parse().unwrap();
        assert_eq!(bucket_of(a), bucket_of(b));
        assert_ne!(bucket_of(a), bucket_of(c));
        let mapped: IpAddr = "::ffff:10.0.0.1".parse().unwrap();
        assert_eq!(bucket_of(mapped), A);
        // One /64 is one client: rotating addresses inside it does not reset the limit.
        let limiter = RateLimiter::new(6, 1, false).unwrap();
        let t0 = Instant::now();
        assert_eq!(limiter.check(bucket_of(a), t0), Ok(()));
        assert!(limiter.check(bucket_of(b), t0).is_err());
    }

    const A: IpAddr = IpAddr::V4(Ipv4Addr::new(10, 0, 0, 1));
    const B: IpAddr = IpAddr::V4(Ipv4Addr::new(10, 0, 0, 2));

    #[test]
    fn a_burst_passes_then_the_rate_holds_and_tokens_come_back_with_time() {
        // 6 a minute = one every 10 s, bursts of 3.
        let limiter = RateLimiter::new(6, 3, false).unwrap();
        let t0 = Instant::now();
        for _ in 0..3 {
            assert_eq!(limiter.check(A, t0), Ok(()));
        }
        assert_eq!(limiter.check(A, t0), Err(10));
        // Another client has its own bucket.
        assert_eq!(limiter.check(B, t0), Ok(()));
        // 4 s later a token is 40% back: 6 s to wait.
        assert_eq!(limiter.check(A, t0 + Duration::from_secs(4)), Err(6));
        assert_eq!(limiter.check(A, t0 + Duration::from_secs(10)), Ok(()));
        assert!(limiter.check(A, t0 + Duration::from_secs(10)).is_err());
        // A long pause refills to the burst, not beyond.
        let later = t0 + Duration::from_secs(3600);
        for _ in 0..3 {
            assert_eq!(limiter.check(A, later), Ok(()));
        }
        assert!(limiter.check(A, later).is_err());
    }

    #[test]
    fn zero_means_no_limit_and_a_zero_burst_still_lets_one_through() {
        assert!(RateLimiter::new(0, 5, false).is_none());
        let limiter = RateLimiter::new(60, 0, false).unwrap();
        let t0 = Instant::now();
        assert_eq!(limiter.check(A, t0), Ok(()));
        assert_eq!(limiter.check(A, t0), Err(1));
    }

    #[test]
    fn the_client_table_forgets_full_buckets_past_its_bound() {
        let limiter = RateLimiter::new(60, 2, false).unwrap();
        let t0 = Instant::now();
        for i in 0..MAX_TRACKED_CLIENTS as u32 {
            limiter.check(IpAddr::V4(Ipv4Addr::from(i)), t0).unwrap();
        }
        assert_eq!(limiter.tracked_clients(), MAX_TRACKED_CLIENTS);
        // A minute later every one of them is full again: a new client sweeps them out, and
        // a client over its limit is not forgotten by the sweep.
        let t1 = t0 + Duration::from_secs(60);
        limiter.check(A, t1).unwrap();
        limiter.check(A, t1).unwrap();
        assert!(
            limiter.tracked_clients() < 10,
            "{}",
            limiter.tracked_clients()
        );
        assert!(limiter.check(A, t1).is_err());
    }
}
