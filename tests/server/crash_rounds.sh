#!/usr/bin/env bash
# Crash rounds (issue 7): ROUNDS times, start the server on the same database, submit a job,
# SIGKILL the server after a random delay (the job may be queued, running or writing its
# results), and start again. At the end every accepted job is present, runs to success, and no
# job ever shows partial results: a job that has not succeeded has no result sections (409), a
# succeeded one has all of them. Loopback only; only our own server is signalled, by pid; every
# wait has a deadline. Usage: crash_rounds.sh path/to/shearbox [ROUNDS] [SEED]
set -euo pipefail
bin=${1:?usage: crash_rounds.sh path/to/shearbox [ROUNDS] [SEED]}
rounds=${2:-20}
RANDOM=${3:-7}
# shellcheck source=server_lib.sh
source "$(dirname "$0")/server_lib.sh"

# The smallest box the spec allows: a job takes well under a second in Release.
spec='{"preset":"D","specimen":{"box_length_mm":9,"box_height_mm":9},"test":{"max_displacement_mm":0.2},"analysis":{"window_height_mm":4.5,"snapshots_mm":[0.2]}}'

# Results are all there (succeeded) or none are (anything else). A job may finish between two
# requests, so each section is read between two looks at the status: a section present means
# the job has succeeded by the second look; a section missing means it had not by the first.
check_whole() {  # check_whole ID
  local before after code
  for section in curves parameters bands fields columns; do
    http GET "/v1/jobs/$1"
    before=$(field status)
    http GET "/v1/jobs/$1/$section"
    code=$HTTP_STATUS
    http GET "/v1/jobs/$1"
    after=$(field status)
    case "$code" in
      200) [ "$after" = succeeded ] || fail "job $1 ($after): /$section is there before success" ;;
      409) [ "$before" != succeeded ] || fail "job $1 succeeded but /$section is missing" ;;
      *) fail "job $1: /$section answered $code" ;;
    esac
  done
}

accepted=()
for round in $(seq 1 "$rounds"); do
  start_server "$tmp/log$round"
  for id in "${accepted[@]}"; do
    http GET "/v1/jobs/$id"
    [ "$HTTP_STATUS" = 200 ] || fail "round $round: accepted job $id is gone ($HTTP_STATUS)"
  done
  http POST /v1/jobs "$spec"
  [ "$HTTP_STATUS" = 201 ] || fail "round $round: submit answered $HTTP_STATUS"
  accepted+=("$(field id)")
  # 0-1.5 s: queued behind the re-run jobs, running, or writing results.
  sleep "$((RANDOM % 16))e-1"
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null || true
  pid=""
  # Between rounds nothing runs: the database holds exactly what was committed.
done

start_server "$tmp/log-final"
for id in "${accepted[@]}"; do check_whole "$id"; done
for id in "${accepted[@]}"; do wait_for "$id" succeeded 600; done
for id in "${accepted[@]}"; do check_whole "$id"; done
http GET "/v1/jobs?limit=200"
[ "$(grep -c '"id":' "$tmp/body")" = "${#accepted[@]}" ] ||
  fail "the history does not hold exactly the ${#accepted[@]} accepted jobs"
reruns=$(grep -o '"attempt": [0-9]*' "$tmp/body" | awk '$2 > 1' | wc -l)
kill -TERM "$pid"
for _ in $(seq 1 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || fail "the server exited with an error on SIGTERM"
pid=""
echo "crash_rounds: ok ($rounds rounds, ${#accepted[@]} jobs accepted and succeeded, $reruns ran more than once)"
