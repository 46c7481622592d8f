#!/usr/bin/env bash
# Many nodes on one PostgreSQL database, measured (issue 28). On a throw-away cluster
# (scripts/pg-test-cluster, loopback, a temp folder; fsync off as in the tests):
#  1. throughput: REPS times, alternately, one node with two workers and two nodes with one worker
#     each (every job one engine thread) finish a batch of JOBS small jobs, submitted round-robin
#     to the nodes; a fresh database each run. Prints each run's wall time, from the first submit
#     to the last success, and the mean ratio two-nodes / one-node.
#  2. load: two nodes, each worker busy with a full-size preset D; wrk (Debian package `wrk`)
#     on node b against the status of the job node a runs, and against the history page, and on
#     node a against its own job's status.
# Loopback only; it stops only the servers and the cluster it started, by pid and by folder.
# Usage: bench/nodes.sh path/to/shearbox [REPS] [JOBS] [WRK_SECONDS]
set -euo pipefail
bin=${1:?usage: nodes.sh path/to/shearbox [REPS] [JOBS] [WRK_SECONDS]}
reps=${2:-3}
jobs=${3:-20}
secs=${4:-10}
top=$(cd "$(dirname "$0")/.." && pwd)
state=$(mktemp -d)
"$top/scripts/pg-test-cluster" start "$state" >/dev/null
admin=$(cat "$state/url")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  "$top/scripts/pg-test-cluster" stop "$state" >/dev/null || true
  rm -rf "$state"
}
trap cleanup EXIT

small='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":0.5},"numerics":{"threads":1}}'

ports=()
start_nodes() {  # start_nodes DB WORKERS N: N nodes on database DB, WORKERS workers each
  pids=()
  ports=()
  for k in $(seq 0 $(($3 - 1))); do
    "$bin" serve --host 127.0.0.1 --port 0 --db "$1" --workers "$2" --threads-per-job 1 \
      --node "n$k" --queue-limit 1000 --specimen-cache off >"$state/log$k" 2>&1 &
    pids+=($!)
    local port=""
    for _ in $(seq 1 200); do
      port=$(grep -m 1 -o 'listening host=127.0.0.1 port=[0-9]*' "$state/log$k" | sed 's/.*port=//') || true
      [ -n "$port" ] && break
      sleep 0.05
    done
    [ -n "$port" ] || { echo "node $k did not start" >&2; cat "$state/log$k" >&2; exit 1; }
    ports+=("$port")
  done
}
stop_nodes() {
  for p in "${pids[@]}"; do kill -TERM "$p"; wait "$p" || true; done
  pids=()
}
new_db() {  # new_db NAME: a fresh database, its URL on stdout
  psql -X -q "$admin" -c "DROP DATABASE IF EXISTS $1 WITH (FORCE)" -c "CREATE DATABASE $1" >/dev/null
  echo "${admin%/*}/$1"
}
submit() {  # submit PORT BODY: the new job's id
  curl -sf -X POST "http://127.0.0.1:$1/v1/jobs" -H 'Content-Type: application/json' -d "$2" |
    grep -m 1 -o '"id": "[0-9a-f]*"' | sed 's/.*: "//; s/"//'
}
status_of() { curl -sf "http://127.0.0.1:$1/v1/jobs/$2" | grep -m 1 -o '"status": "[a-z]*"' | sed 's/.*: "//; s/"//'; }

batch() {  # batch WORKERS NODES: seconds for $jobs small jobs
  local db ids=() t0 t1
  db=$(new_db "bench_nodes")
  start_nodes "$db" "$1" "$2"
  t0=$(date +%s.%N)
  for k in $(seq 0 $((jobs - 1))); do ids+=("$(submit "${ports[$((k % $2))]}" "$small")"); done
  for id in "${ids[@]}"; do
    until [ "$(status_of "${ports[0]}" "$id")" = succeeded ]; do sleep 0.05; done
  done
  t1=$(date +%s.%N)
  stop_nodes
  echo "$t1 - $t0" | bc
}

echo "== throughput: $jobs small jobs (22 x 14 mm box, 0.5 mm of shear, 1 engine thread), $reps runs each, alternating"
one_total=0 two_total=0
for r in $(seq 1 "$reps"); do
  one=$(batch 2 1)
  two=$(batch 1 2)
  echo "run $r: one node x 2 workers ${one} s; two nodes x 1 worker ${two} s"
  one_total=$(echo "$one_total + $one" | bc)
  two_total=$(echo "$two_total + $two" | bc)
done
echo "mean: one node $(echo "scale=2; $one_total / $reps" | bc) s, two nodes $(echo "scale=2; $two_total / $reps" | bc) s, two/one = $(echo "scale=3; $two_total / $one_total" | bc)"

command -v wrk >/dev/null || { echo "wrk is not installed (apt-get install wrk): no load part" >&2; exit 0; }
echo "== load: two nodes, each worker busy with a full-size preset D; wrk -t2 -c16 -d${secs}s"
db=$(new_db "bench_nodes_load")
start_nodes "$db" 1 2
da=$(submit "${ports[0]}" '{"preset":"D"}')
db_=$(submit "${ports[1]}" '{"preset":"D"}')
for k in $(seq 1 30); do submit "${ports[$((k % 2))]}" "$small" >/dev/null; done  # queued: a history to page
for _ in $(seq 1 600); do
  [ "$(status_of "${ports[0]}" "$da")" = running ] && [ "$(status_of "${ports[0]}" "$db_")" = running ] && break
  sleep 0.1
done
on_a=$(curl -sf "http://127.0.0.1:${ports[0]}/v1/health" | tr -d ' \n' | grep -o '"running_jobs":\["[0-9a-f]*"' | sed 's/.*\["//; s/"//')
echo "node n0 runs $on_a; node n1 runs the other"
for spec in "${ports[1]} /v1/jobs/$on_a node-n1-status-of-n0's-job" "${ports[1]} /v1/jobs?limit=20 node-n1-history" "${ports[0]} /v1/jobs/$on_a node-n0-status-of-its-own-job"; do
  read -r port path what <<<"$spec"
  echo "-- $what: GET $path"
  wrk -t2 -c16 -d"${secs}s" --latency "http://127.0.0.1:$port$path" |
    grep -E "Requests/sec|Latency|50%|90%|99%|requests in|Non-2xx|Socket errors" || true
done
echo "after the load: $da $(status_of "${ports[0]}" "$da"), $db_ $(status_of "${ports[0]}" "$db_")"
stop_nodes
