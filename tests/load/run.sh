#!/usr/bin/env bash
# Load and soak runs on loopback against a release `interdreamer serve` (see docs/reliability.md).
# Usage: tests/load/run.sh [load|soak]   (needs `wrk` from Debian: apt-get install wrk)
# Writes wrk's reports and the soak's memory samples under target/load/.
set -euo pipefail
cd "$(dirname "$0")/../.."
mode="${1:-load}"
bin="${INTERDREAMER_BIN:-${CARGO_TARGET_DIR:-target}/release/interdreamer}"
out=target/load
mkdir -p "$out"
work="$(mktemp -d)"
trap 'kill "$server" 2>/dev/null || true; rm -rf "$work"' EXIT
# Limits off for the load runs: one client (wrk) on loopback would be rate limited at once.
"$bin" serve --addr 127.0.0.1:0 --web-root dist --database-url "sqlite://$work/shares.db" \
  --plan-rate-per-min 0 --share-rate-per-min 0 > "$work/stdout" 2> "$work/stderr" &
server=$!
for _ in $(seq 100); do
  url=$(sed -n 's/^interdreamer listening on \(http[^ ]*\)\/$/\1/p' "$work/stdout")
  [ -n "$url" ] && break
  sleep 0.1
done
[ -n "$url" ] || { echo "the server did not start"; cat "$work/stderr"; exit 1; }
# One stored share to read back: a real generated sequence.
"$bin" generate --text "a person picks up the small box with both hands and carries it to the left" \
  --seed 1 --out "$work/seq.json" > /dev/null
id=$(curl -sf -H 'content-type: application/json' --data-binary @"$work/seq.json" "$url/api/share" \
  | sed -n 's/.*"id":"\([a-z0-9]*\)".*/\1/p')
[ -n "$id" ] || { echo "cannot store the share"; exit 1; }
echo "server $url (pid $server), share $id ($(wc -c < "$work/seq.json") bytes)"
rss() { awk '/VmRSS/ {print $2}' "/proc/$server/status"; }
case "$mode" in
  load)
    # As browsers ask (gzip accepted), then without compression.
    echo "== GET /api/share/{id}, gzip accepted, 200 connections, 30 s" | tee "$out/share.txt"
    wrk -t2 -c200 -d30s --latency -H "Accept-Encoding: gzip" "$url/api/share/$id" | tee -a "$out/share.txt"
    echo "== GET /api/share/{id}, identity, 200 connections, 30 s" | tee -a "$out/share.txt"
    wrk -t2 -c200 -d30s --latency "$url/api/share/$id" | tee -a "$out/share.txt"
    echo "== POST /api/plan (built-in planner), 50 connections, 30 s" | tee "$out/plan.txt"
    wrk -t2 -c50 -d30s --latency -s tests/load/plan.lua "$url" | tee -a "$out/plan.txt"
    echo "server RSS after the load: $(rss) kB" | tee -a "$out/plan.txt"
    ;;
  soak)
    seconds="${SOAK_SECONDS:-600}"
    echo "elapsed_s rss_kb" > "$out/soak-rss.txt"
    wrk -t1 -c4 -d"${seconds}s" --latency -s tests/load/soak.lua -H "Accept-Encoding: gzip" "$url/api/share/$id" > "$out/soak.txt" &
    load=$!
    for t in $(seq 0 10 "$seconds"); do
      echo "$t $(rss)" >> "$out/soak-rss.txt"
      sleep 10
    done
    wait "$load"
    cat "$out/soak.txt" "$out/soak-rss.txt"
    ;;
  *) echo "usage: $0 [load|soak]"; exit 2 ;;
esac
