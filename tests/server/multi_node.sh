#!/usr/bin/env bash
# Many nodes on one PostgreSQL database (issue 28): three `shearbox serve` processes, one worker
# each, leases of 2 s. ROUNDS times: submit 30 small jobs, each to the next node in turn (three
# more at a time while the queue is empty and the victim has not been caught running one);
# once the round's victim node runs one of them, in odd rounds SIGKILL
# it and start a new node in its place (a new name, so its old leases must expire and be reaped
# by the others); in even rounds stop it (SIGSTOP) for longer than its lease and let it go on
# (SIGCONT): a stalled node that comes back must find its lease taken and write nothing (the
# fencing token). Then every job of the round must end succeeded, with all its results, and:
#   - none is lost: the history holds every accepted job;
#   - each ran to success exactly once: across every node's log, one success line per job, and
#     the node the job names is the one that logged it (or none, when that node was SIGKILLed
#     between its commit and its log line);
#   - the work was spread: at least three nodes ran jobs in the round;
#   - the job the victim was running ran again with attempt 2 or more (a killed node's job
#     elsewhere; a stalled node logs that it lost the lease and dropped its run).
# Before the rounds: a long-poll on one node woken by another, a cancel sent to a node that does
# not run the job, and one Idempotency-Key sent to two nodes at once (one job, both answers name it).
# Loopback only; only the servers this script started are signalled, by pid; every wait has a
# deadline. Usage: multi_node.sh path/to/shearbox [ROUNDS] (needs SHEARBOX_TEST_PG_URL_FILE);
# SHEARBOX_MULTI_NODE_ROUNDS overrides ROUNDS (.ci/run's sanitizer suite runs fewer).
set -euo pipefail
bin=${1:?usage: multi_node.sh path/to/shearbox [ROUNDS]}
rounds=${SHEARBOX_MULTI_NODE_ROUNDS:-${2:-20}}
[ -n "${SHEARBOX_TEST_PG_URL_FILE:-}" ] || { echo "multi_node: needs SHEARBOX_TEST_PG_URL_FILE" >&2; exit 1; }
# shellcheck source=server_lib.sh
source "$(dirname "$0")/server_lib.sh"

spec='{"preset":"D","specimen":{"box_length_mm":9,"box_height_mm":9},"test":{"max_displacement_mm":0.2},"analysis":{"window_height_mm":4.5,"snapshots_mm":[0.2]}}'
jobs_per_round=30

pids=()
ports=()
names=()
stop_nodes() {
  for p in "${pids[@]}"; do
    if [ -n "$p" ] && kill -0 "$p" 2>/dev/null; then kill -KILL "$p" 2>/dev/null || true; fi
  done
}
trap 'stop_nodes; cleanup' EXIT

start_node() {  # start_node SLOT NAME: a node in slot SLOT (0-2), logging to $tmp/log-NAME
  local log="$tmp/log-$2"
  SHEARBOX_DB="$db" "$bin" serve --host 127.0.0.1 --port 0 --workers 1 --threads-per-job 1 \
    --node "$2" --lease-s 2 --queue-limit 1000 --specimen-cache off >"$log" 2>&1 &
  pids[$1]=$!
  names[$1]=$2
  ports[$1]=""
  for _ in $(seq 1 200); do
    ports[$1]=$(grep -m 1 -o 'listening host=127.0.0.1 port=[0-9]*' "$log" | sed 's/.*port=//') || true
    [ -n "${ports[$1]}" ] && return 0
    kill -0 "${pids[$1]}" 2>/dev/null || fail "node $2 exited at start-up"
    sleep 0.05
  done
  fail "node $2 did not start listening"
}

on() { port=${ports[$1]}; }  # on SLOT: the next http call goes to that node

for k in 0 1 2; do start_node "$k" "node$k"; done
on 0
http GET /v1/health
[ "$(field kind)" = postgresql ] || fail "/v1/health names the database $(field kind)"
[ "$(field node)" = node0 ] || fail "/v1/health of node0 names the node $(field node)"

# Across nodes, before the rounds: a long-poll on one node wakes when another node starts the
# job, and a cancellation sent to one node stops the job another node runs.
long='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":3}}'
on 0
http POST /v1/jobs "$long"
[ "$HTTP_STATUS" = 201 ] || fail "submit of the long job answered $HTTP_STATUS"
long_id=$(field id)
on 1
http GET "/v1/jobs/$long_id?wait_s=30"
[ "$(field status)" = running ] || fail "the long-poll on node1 ended with status $(field status)"
holder=$(field node)
for k in 0 1 2; do [ "${names[$k]}" = "$holder" ] && other=$(((k + 1) % 3)); done
[ -n "${other:-}" ] || fail "the long job runs on an unknown node '$holder'"
on "$other"
http POST "/v1/jobs/$long_id/cancel"
[ "$HTTP_STATUS" = 202 ] || fail "cancel on ${names[$other]} answered $HTTP_STATUS"
# The answer is the job as it stands after the request: still running with cancel_requested, or
# already cancelled when the running node heard the notification and stopped within that time.
grep -q '"cancel_requested": true' "$tmp/body" || [ "$(field status)" = cancelled ] ||
  fail "the cancel answer says neither cancel_requested nor cancelled: $(field status)"
for _ in 1 2 3 4 5 6; do  # each long-poll ends at a change of status or stage
  http GET "/v1/jobs/$long_id?wait_s=30"
  [ "$(field status)" = cancelled ] && break
done
[ "$(field status)" = cancelled ] || fail "a cancel sent to ${names[$other]} did not stop the job on $holder: $(field status)"
grep -q "job_id=$long_id transition=running->cancelled" "$tmp/log-$holder" ||
  fail "$holder did not log the cancellation of $long_id"
echo "cross-node: long-poll woke on node1; a cancel sent to ${names[$other]} stopped the job on $holder"
all=("$long_id")

# One Idempotency-Key sent to two nodes at the same moment: one job, and both answers name it.
# Whichever node loses the race either finds the other's row at its look-up (a replay) or has
# its insert refused by the unique index and answers with the other's job (logged as
# idempotency_race=true); a duplicate job, or a 500, fails here.
post_keyed() {  # post_keyed SLOT KEY BODY OUT: the answer's body in OUT, its status in OUT.status
  on "$1"
  HTTP_HEADER="Idempotency-Key: $2" HTTP_OUT="$4" http POST /v1/jobs "$3"
  echo "$HTTP_STATUS" >"$4.status"
}
keyed_spec=${spec/\"preset\":\"D\"/\"preset\":\"D\",\"label\":\"keyed\"}
for k in $(seq 1 10); do
  post_keyed 1 "race-$k" "$keyed_spec" "$tmp/keyed-a" &
  a=$!
  post_keyed 2 "race-$k" "$keyed_spec" "$tmp/keyed-b" &
  b=$!
  wait "$a" "$b"
  ida=$(grep -m 1 -o '"id": "[0-9a-f]*"' "$tmp/keyed-a" | sed 's/.*: "//; s/"//') || true
  idb=$(grep -m 1 -o '"id": "[0-9a-f]*"' "$tmp/keyed-b" | sed 's/.*: "//; s/"//') || true
  statuses="$(cat "$tmp/keyed-a.status") $(cat "$tmp/keyed-b.status")"
  [ -n "$ida" ] && [ "$ida" = "$idb" ] ||
    fail "key race-$k sent to node1 and node2 at once: answers name '$ida' and '$idb' ($statuses)"
  case "$statuses" in
    "201 200" | "200 201") ;;
    *) fail "key race-$k: the two answers were $statuses, not one 201 and one 200 replay" ;;
  esac
  all+=("$ida")
done
races=$(cat "$tmp/log-node1" "$tmp/log-node2" | grep -c 'idempotency_race=true' || true)
echo "idempotency: 10 keys each sent to two nodes at once, one job per key ($races lost the race at the insert)"

submit_round_jobs() {  # submit_round_jobs N: N more jobs of the round, each to the next node in turn
  local k
  for k in $(seq 1 "$1"); do
    on $((k % 3))
    http POST /v1/jobs "$spec"
    [ "$HTTP_STATUS" = 201 ] || fail "round $round: submit to ${names[$((k % 3))]} answered $HTTP_STATUS"
    ids+=("$(field id)")
  done
}

killed_nodes=()
for round in $(seq 1 "$rounds"); do
  ids=()
  submit_round_jobs $jobs_per_round
  top_ups=0

  # The victim: once it runs a job of this round.
  victim=$((round % 3))
  vname=${names[$victim]}
  vlog="$tmp/log-$vname"
  running=""
  deadline=$((SECONDS + 120))
  while [ $SECONDS -lt $deadline ]; do
    on "$victim"
    http GET /v1/health
    now_running=$(tr -d ' \n' <"$tmp/body" | grep -o '"running_jobs":\["[0-9a-f]*"' | sed 's/.*\["//; s/"//') || true
    if [ -n "$now_running" ] && printf '%s\n' "${ids[@]}" | grep -qx "$now_running"; then
      # Stopped first, so that what it runs can be read from its log before the signal of the
      # round; a job that ended in between sends us round again.
      kill -STOP "${pids[$victim]}"
      for id in $(grep -o 'job_id=[0-9a-f]* transition=queued->running' "$vlog" | sed 's/job_id=//; s/ .*//'); do
        # A run cancelled or dropped (its lease lost) earlier is not running either.
        grep -q "job_id=$id \(transition=running->succeeded\|transition=running->cancelled\|lease_lost=true\)" "$vlog" ||
          running="$running $id"
      done
      [ -n "$running" ] && break
      kill -CONT "${pids[$victim]}"
    elif [ "$(field depth)" = 0 ] && [ $top_ups -lt 10 ]; then
      # The nodes ran the round dry while it was being submitted (small jobs on a fast machine,
      # or slow submissions): three more jobs give the victim something to be caught running.
      submit_round_jobs 3
      top_ups=$((top_ups + 1))
    fi
    sleep 0.02
  done
  all+=("${ids[@]}")
  if [ -z "$running" ]; then
    on "$victim"
    http GET /v1/health
    echo "health of $vname: $(tr -d '\n' <"$tmp/body")" >&2
    echo "its log, without the requests:" >&2
    grep -v "request method=" "$vlog" | tail -n 40 >&2
    fail "round $round: $vname ran no job of the round within 120 s"
  fi
  if [ $((round % 2)) = 1 ]; then
    how=killed
    killed_nodes+=("$vname")
    kill -KILL "${pids[$victim]}"
    wait "${pids[$victim]}" 2>/dev/null || true
    start_node "$victim" "node${victim}r$round"
  else
    how=stalled
    sleep 3.5  # the lease (2 s) and a reaper's period (0.7 s) with a margin
    kill -CONT "${pids[$victim]}"
  fi

  for id in "${ids[@]}"; do
    on $(((round + 1) % 3))
    deadline=$((SECONDS + 300))
    while :; do
      http GET "/v1/jobs/$id"
      [ "$(field status)" = succeeded ] && break
      case "$(field status)" in failed | cancelled) fail "round $round: job $id ended $(field status)" ;; esac
      [ $SECONDS -lt $deadline ] || fail "round $round: job $id did not succeed (last: $(field status))"
      sleep 0.05
    done
  done

  ran_on=()
  for id in "${ids[@]}"; do
    on $((RANDOM % 3))
    http GET "/v1/jobs/$id"
    node=$(field node)
    attempt=$(field attempt)
    n=$(cat "$tmp"/log-* | grep -c "job_id=$id transition=running->succeeded" || true)
    case "$n" in
      1)
        grep -q "job_id=$id transition=running->succeeded" "$tmp/log-$node" ||
          fail "round $round: job $id names node $node, whose log has no success for it" ;;
      0)
        # Committed, and killed before the log line: only a SIGKILLed node can do that.
        case " ${killed_nodes[*]} " in *" $node "*) ;; *)
          fail "round $round: job $id succeeded on $node, which never logged it" ;;
        esac ;;
      *) fail "round $round: job $id succeeded $n times across the nodes' logs" ;;
    esac
    http GET "/v1/jobs/$id/parameters"
    [ "$HTTP_STATUS" = 200 ] || fail "round $round: parameters of $id answered $HTTP_STATUS"
    # The victim's job ran again (or had committed its end just before the signal).
    case " $running " in *" $id "*)
      if [ "$how" = killed ]; then
        [ "$node" = "$vname" ] || [ "$attempt" -ge 2 ] ||
          fail "round $round: the killed node's job $id ran on $node with attempt $attempt"
      elif [ "$attempt" -ge 2 ]; then
        grep -q "job_id=$id lease_lost=true" "$vlog" ||
          fail "round $round: the stalled node did not log that it lost the lease of $id"
      else
        [ "$node" = "$vname" ] ||
          fail "round $round: the stalled node's job $id ran on $node with attempt 1"
      fi ;;
    esac
    ran_on+=("$node")
  done
  spread=$(printf '%s\n' "${ran_on[@]}" | sort -u | wc -l)
  [ "$spread" -ge 3 ] || fail "round $round: the jobs ran on $spread nodes only"
  echo "round $round: ${#ids[@]} jobs succeeded once each on $spread nodes; $vname $how while running$running"
done

on 0
cursor_url="/v1/jobs?limit=200"
seen=0
while :; do
  http GET "$cursor_url"
  seen=$((seen + $(grep -c '"self": "/v1/jobs/[0-9a-f]*"' "$tmp/body" || true)))
  next=$(grep -o '"next": "[^"]*"' "$tmp/body" | sed 's/"next": "//; s/"$//') || true
  [ -n "$next" ] || break
  cursor_url=$next
done
total=${#all[@]}
[ "$seen" = "$total" ] || fail "the history holds $seen jobs, not the $total accepted"
for k in 0 1 2; do
  kill -TERM "${pids[$k]}"
  wait "${pids[$k]}" || fail "node ${names[$k]} exited with an error on SIGTERM"
  pids[$k]=""
done
echo "multi_node: ok ($rounds rounds, $total jobs (one cancelled across nodes, the rest succeeded exactly once), none lost)"
