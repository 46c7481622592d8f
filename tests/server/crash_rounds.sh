#!/usr/bin/env bash
# Crash rounds (issue 7): ROUNDS times, start the server on the same database, submit a job,
# SIGKILL the server after a random delay (the job may be queued, running or writing its
# results), and start again. At the end every accepted job is present, runs to success, and no
# job ever shows partial results: a job that has not succeeded has no result sections (409), a
# succeeded one has all of them. The first round also submits a series of three jobs (issue 25):
# it is there after each restart with all its jobs, and its envelope exists exactly when all of
# them have succeeded. Loopback only; only our own server is signalled, by pid; every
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

series_spec='{"preset":"D","specimen":{"box_length_mm":9,"box_height_mm":9},"test":{"max_displacement_mm":0.2},"analysis":{"window_height_mm":4.5,"snapshots_mm":[0.2]},"normal_stresses_kPa":[100,200,400]}'

# The jobs of a series, from its status document.
series_jobs() {  # series_jobs ID
  http GET "/v1/series/$1"
  [ "$HTTP_STATUS" = 200 ] || fail "accepted series $1 is gone ($HTTP_STATUS)"
  grep -o '"self": "/v1/jobs/[0-9a-f]*"' "$tmp/body" | sed 's|.*/||; s/"//'
}

# A series has its three jobs, and an envelope only once all three have succeeded (read
# between two looks at the jobs, as check_whole does for sections).
check_series() {  # check_series ID
  local jobs before=0 after=0 code
  jobs=$(series_jobs "$1")
  [ "$(echo "$jobs" | wc -l)" = 3 ] || fail "series $1 does not hold 3 jobs: $jobs"
  for j in $jobs; do http GET "/v1/jobs/$j"; [ "$(field status)" = succeeded ] && before=$((before + 1)); done
  http GET "/v1/series/$1/envelope"
  code=$HTTP_STATUS
  for j in $jobs; do http GET "/v1/jobs/$j"; [ "$(field status)" = succeeded ] && after=$((after + 1)); done
  case "$code" in
    200) [ "$after" = 3 ] || fail "series $1 has an envelope with $after jobs succeeded" ;;
    409) [ "$before" != 3 ] || fail "series $1: 3 jobs succeeded but no envelope" ;;
    *) fail "series $1: /envelope answered $code" ;;
  esac
}

accepted=()
accepted_series=()
for round in $(seq 1 "$rounds"); do
  start_server "$tmp/log$round"
  for id in "${accepted[@]}"; do
    http GET "/v1/jobs/$id"
    [ "$HTTP_STATUS" = 200 ] || fail "round $round: accepted job $id is gone ($HTTP_STATUS)"
  done
  for id in "${accepted_series[@]}"; do check_series "$id"; done
  if [ "$round" = 1 ]; then
    http POST /v1/series "$series_spec"
    [ "$HTTP_STATUS" = 201 ] || fail "round $round: series submit answered $HTTP_STATUS"
    accepted_series+=("$(field id)")
  fi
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
for id in "${accepted_series[@]}"; do
  check_series "$id"
  for j in $(series_jobs "$id"); do accepted+=("$j"); done
done
for id in "${accepted[@]}"; do check_whole "$id"; done
for id in "${accepted[@]}"; do wait_for "$id" succeeded 600; done
for id in "${accepted[@]}"; do check_whole "$id"; done
for id in "${accepted_series[@]}"; do
  check_series "$id"
  http GET "/v1/series/$id/envelope"
  [ "$HTTP_STATUS" = 200 ] || fail "series $id has no envelope after all its jobs succeeded"
done
http GET "/v1/jobs?limit=200"
[ "$(grep -c '"id":' "$tmp/body")" = "${#accepted[@]}" ] ||
  fail "the history does not hold exactly the ${#accepted[@]} accepted jobs"
reruns=$(grep -o '"attempt": [0-9]*' "$tmp/body" | awk '$2 > 1' | wc -l)
kill -TERM "$pid"
for _ in $(seq 1 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || fail "the server exited with an error on SIGTERM"
pid=""
echo "crash_rounds: ok ($rounds rounds, ${#accepted[@]} jobs accepted and succeeded, ${#accepted_series[@]} series of 3 among them, $reruns ran more than once)"
