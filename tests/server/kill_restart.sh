#!/usr/bin/env bash
# Crash recovery of the built server as a process: start `shearbox serve` on a free loopback
# port with a temporary database (SQLite, or PostgreSQL: server_lib.sh), finish one job, submit a second, SIGKILL the server while the
# second runs, start it again on the same file and check that the first job and its results are
# intact and the second runs to success with attempt 2. Talks HTTP through bash's /dev/tcp (no
# curl needed). Only the processes this script started are signalled, by pid; every wait has a
# deadline. Usage: kill_restart.sh path/to/shearbox
set -euo pipefail
bin=${1:?usage: kill_restart.sh path/to/shearbox}
# shellcheck source=server_lib.sh
source "$(dirname "$0")/server_lib.sh"

spec='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":0.3}}'
# The job that is killed shears ten times as far: it takes the first job's cached specimen, and
# shearing 0.3 mm alone can end between the poll that sees it running and the kill.
long_spec='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":3}}'

start_server "$tmp/log1"
http GET /v1/health
[ "$(field kind)" = "$db_kind" ] || fail "/v1/health names the database $(field kind), not $db_kind"
http POST /v1/jobs "$spec"
[ "$HTTP_STATUS" = 201 ] || fail "submit answered $HTTP_STATUS"
first=$(field id)
wait_for "$first" succeeded 600
http GET "/v1/jobs/$first/curves?format=csv"
[ "$HTTP_STATUS" = 200 ] || fail "curves answered $HTTP_STATUS"
cp "$tmp/body" "$tmp/curves_before.csv"

http POST /v1/jobs "$long_spec"
[ "$HTTP_STATUS" = 201 ] || fail "second submit answered $HTTP_STATUS"
second=$(field id)
wait_for "$second" running 120
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
pid=""

start_server "$tmp/log2"
grep -q "database path=$logged_db " "$tmp/log2" && grep -q "recovered_running=1" "$tmp/log2" ||
  fail "the restart did not recover the running job from the same database"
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
