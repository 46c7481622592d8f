#!/usr/bin/env bash
# Load on the status and history routes while the workers run jobs (issue 7): starts the built
# server on a free loopback port with a temporary database, keeps every worker busy with real
# engine jobs, and runs wrk (Debian package `wrk`) against one job's status document and the
# history page, bounded in time. Loopback only; only our own server is signalled, by pid.
# Usage: bench/load.sh path/to/shearbox [SECONDS] [CONNECTIONS]
set -euo pipefail
bin=${1:?usage: load.sh path/to/shearbox [SECONDS] [CONNECTIONS]}
secs=${2:-10}
conns=${3:-16}
command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install wrk)" >&2; exit 2; }
# shellcheck source=../tests/server/server_lib.sh
source "$(dirname "$0")/../tests/server/server_lib.sh"

start_server "$tmp/log"
# A full-size preset D keeps the worker busy for minutes; a few tiny jobs fill the history.
http POST /v1/jobs '{"preset":"D"}'
busy=$(field id)
for _ in $(seq 1 30); do
  http POST /v1/jobs '{"preset":"D","specimen":{"box_length_mm":9,"box_height_mm":9},"test":{"max_displacement_mm":0.2},"analysis":{"window_height_mm":4.5}}'
done
wait_for "$busy" running 60
echo "worker busy with job $busy (preset D, full size); wrk ${secs}s, $conns connections, 2 threads"
for path in "/v1/jobs/$busy" "/v1/jobs?limit=20"; do
  echo "== GET $path"
  wrk -t2 -c"$conns" -d"${secs}s" --latency "http://127.0.0.1:$port$path" | \
    grep -E "Requests/sec|Latency|50%|90%|99%|requests in|Non-2xx|Socket errors" || true
done
http GET "/v1/jobs/$busy"
echo "job $busy still $(field status) after the load"
kill -TERM "$pid"
for _ in $(seq 1 400); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || true
pid=""
