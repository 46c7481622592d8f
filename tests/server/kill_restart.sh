#!/usr/bin/env bash
# Crash recovery of the built server as a process: start `shearbox serve` on a free loopback
# port with a temporary database, finish one job, submit a second, SIGKILL the server while the
# second runs, start it again on the same file and check that the first job and its results are
# intact and the second runs to success with attempt 2. Talks HTTP through bash's /dev/tcp (no
# curl needed). Only the processes this script started are signalled, by pid; every wait has a
# deadline. Usage: kill_restart.sh path/to/shearbox
set -euo pipefail
bin=${1:?usage: kill_restart.sh path/to/shearbox}
tmp=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/log*; do echo "--- $f" >&2; tail -n 30 "$f" >&2 || true; done
  exit 1
}

port=""
start_server() {  # $1: log file. The database path comes from the environment, the rest from flags.
  SHEARBOX_DB="$tmp/jobs.db" "$bin" serve --host 127.0.0.1 --port 0 --workers 1 >"$1" 2>&1 &
  pid=$!
  port=""
  for _ in $(seq 1 200); do
    port=$(grep -m 1 -o 'listening host=127.0.0.1 port=[0-9]*' "$1" | sed 's/.*port=//') || true
    [ -n "$port" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "the server exited at start-up"
    sleep 0.05
  done
  fail "the server did not start listening"
}

# http METHOD PATH [BODY]: the response body goes to $tmp/body, its status code to HTTP_STATUS.
HTTP_STATUS=""
http() {
  local body=${3:-} response
  exec 3<>"/dev/tcp/127.0.0.1/$port" || fail "cannot connect to port $port"
  printf '%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n%s' \
    "$1" "$2" "${#body}" "$body" >&3
  response=$(timeout 20 cat <&3) || true
  exec 3<&-
  # Parameter expansion, not a pipe into head: with pipefail a writer cut off by head's early
  # exit (SIGPIPE) would fail the script.
  local status_line=${response%%$'\r\n'*}
  HTTP_STATUS=${status_line#* }
  HTTP_STATUS=${HTTP_STATUS%% *}
  printf '%s' "${response#*$'\r\n\r\n'}" >"$tmp/body"
}

field() {  # field NAME: the first "NAME": value of the last response (strings unquoted)
  grep -m 1 -o "\"$1\": [^,}]*" "$tmp/body" | sed -e "s/\"$1\": //" -e 's/"//g' -e 's/ *$//' || true
}

wait_for() {  # wait_for ID STATUS SECONDS
  local deadline=$((SECONDS + $3))
  while [ $SECONDS -lt $deadline ]; do
    http GET "/v1/jobs/$1"
    [ "$(field status)" = "$2" ] && return 0
    sleep 0.05
  done
  fail "job $1 did not reach $2 within $3 s (last: $(field status))"
}

spec='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":0.3}}'

start_server "$tmp/log1"
http POST /v1/jobs "$spec"
[ "$HTTP_STATUS" = 201 ] || fail "submit answered $HTTP_STATUS"
first=$(field id)
wait_for "$first" succeeded 600
http GET "/v1/jobs/$first/curves?format=csv"
[ "$HTTP_STATUS" = 200 ] || fail "curves answered $HTTP_STATUS"
cp "$tmp/body" "$tmp/curves_before.csv"

http POST /v1/jobs "$spec"
[ "$HTTP_STATUS" = 201 ] || fail "second submit answered $HTTP_STATUS"
second=$(field id)
wait_for "$second" running 120
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
pid=""

start_server "$tmp/log2"
grep -q "database path=$tmp/jobs.db .*recovered_running=1" "$tmp/log2" ||
  fail "the restart did not recover the running job from the same file"
http GET "/v1/jobs/$first"
[ "$(field status)" = succeeded ] || fail "the finished job changed: $(cat "$tmp/body")"
http GET "/v1/jobs/$first/curves?format=csv"
cmp -s "$tmp/body" "$tmp/curves_before.csv" || fail "the finished job's curves changed"
wait_for "$second" succeeded 600
[ "$(field attempt)" = 2 ] || fail "attempt is not 2: $(cat "$tmp/body")"
http GET "/v1/jobs/$second/parameters"
[ "$HTTP_STATUS" = 200 ] || fail "parameters of the re-run job answered $HTTP_STATUS"
http GET /v1/jobs
[ "$(grep -c '"id":' "$tmp/body")" = 2 ] || fail "the history does not hold exactly 2 jobs"

kill -TERM "$pid"
for _ in $(seq 1 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
kill -0 "$pid" 2>/dev/null && fail "the server did not stop on SIGTERM"
wait "$pid" || fail "the server exited with an error on SIGTERM"
pid=""
echo "kill_restart: ok (first=$first second=$second)"
