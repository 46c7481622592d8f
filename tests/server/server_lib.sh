#!/usr/bin/env bash
# Shared by the process-level server checks (kill_restart.sh, crash_rounds.sh): start the built
# `shearbox serve` on a free loopback port with the database $db, talk HTTP through bash's
# /dev/tcp, wait with deadlines. The caller sets `bin` and sources this file. Only the server
# this script started is signalled, by pid.
#
# $db is the SQLite file $tmp/jobs.db, or, when SHEARBOX_TEST_PG_URL_FILE names the url file of
# the tests' PostgreSQL cluster (scripts/pg-test-cluster), a database of its own created there
# (psql) and dropped at the end. $logged_db is how the server's start-up line names it, $db_kind
# how /v1/health does.
tmp=$(mktemp -d)
pid=""
db="$tmp/jobs.db"
logged_db=$db
db_kind=sqlite  # what /v1/health names
pg_admin=""
pg_name=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  if [ -n "$pg_name" ]; then
    psql -X -q "$pg_admin" -c "DROP DATABASE IF EXISTS $pg_name WITH (FORCE)" >/dev/null 2>&1 || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT
if [ -n "${SHEARBOX_TEST_PG_URL_FILE:-}" ]; then
  pg_admin=$(cat "$SHEARBOX_TEST_PG_URL_FILE") || { echo "FAIL: no $SHEARBOX_TEST_PG_URL_FILE" >&2; exit 1; }
  pg_name="shearbox_test_$$_$RANDOM"
  psql -X -q "$pg_admin" -c "CREATE DATABASE $pg_name" >/dev/null
  db="${pg_admin%/*}/$pg_name"
  logged_db=-  # a URL is never logged (it may hold a password)
  db_kind=postgresql
fi
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/log*; do echo "--- $f" >&2; tail -n 30 "$f" >&2 || true; done
  exit 1
}

port=""
start_server() {  # $1: log file. The database path comes from the environment, the rest from flags.
  # One node name across restarts: a restart takes the killed server's leases back at once.
  SHEARBOX_DB="$db" "$bin" serve --host 127.0.0.1 --port 0 --workers 1 --node test-node >"$1" 2>&1 &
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
# HTTP_HEADER (one "Name: value") is sent with the request if set; HTTP_OUT replaces $tmp/body.
HTTP_STATUS=""
http() {
  local body=${3:-} response extra=""
  [ -n "${HTTP_HEADER:-}" ] && extra="$HTTP_HEADER"$'\r\n'
  exec 3<>"/dev/tcp/127.0.0.1/$port" || fail "cannot connect to port $port"
  printf '%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\n%sContent-Length: %d\r\n\r\n%s' \
    "$1" "$2" "$extra" "${#body}" "$body" >&3
  response=$(timeout 20 cat <&3) || true
  exec 3<&-
  # Parameter expansion, not a pipe into head: with pipefail a writer cut off by head's early
  # exit (SIGPIPE) would fail the script.
  local status_line=${response%%$'\r\n'*}
  HTTP_STATUS=${status_line#* }
  HTTP_STATUS=${HTTP_STATUS%% *}
  printf '%s' "${response#*$'\r\n\r\n'}" >"${HTTP_OUT:-$tmp/body}"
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

