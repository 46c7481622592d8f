#!/usr/bin/env bash
# End to end (docs/BENCHMARKS.md): preset D at the shipped defaults through the service, from the
# POST to the stored results, on a fresh server (default workers, cores and specimen cache) with a
# temporary database; then the same specimen sheared again at another friction, which the
# specimen cache serves. Loopback only; only our own server is signalled, by pid.
# Usage: bench/end_to_end.sh path/to/shearbox [SPEC_JSON]
# ETA_POLL_S=5: poll the status every 5 s (default: long-polls of 20 s) and print, per run, how
# the shown eta_s compared with the time that was really left (docs/SERVICE.md, "Progress").
set -euo pipefail
bin=${1:?usage: end_to_end.sh path/to/shearbox [SPEC_JSON]}
spec=${2:-'{"preset":"D"}'}
case ${ETA_POLL_S:-20} in [1-9] | [1-5][0-9] | 60) ;; *) echo "ETA_POLL_S: a whole number of seconds, 1-60" >&2; exit 2 ;; esac
# shellcheck source=../tests/server/server_lib.sh
source "$(dirname "$0")/../tests/server/server_lib.sh"

SHEARBOX_DB="$tmp/jobs.db" "$bin" serve --host 127.0.0.1 --port 0 >"$tmp/log" 2>&1 &
pid=$!
for _ in $(seq 1 200); do
  port=$(grep -m 1 -o 'listening host=127.0.0.1 port=[0-9]*' "$tmp/log" | sed 's/.*port=//') || true
  [ -n "$port" ] && break
  sleep 0.05
done
[ -n "$port" ] || fail "the server did not start listening"

one() {  # one LABEL BODY: submit, long-poll until it ends, print the times
  local t0 t1 id trace=$tmp/eta.trace
  : > "$trace"
  t0=$(date +%s.%N)
  http POST /v1/jobs "$2"
  [ "$HTTP_STATUS" = 201 ] || fail "submit answered $HTTP_STATUS: $(cat "$tmp/body")"
  id=$(field id)
  while :; do
    http GET "/v1/jobs/$id?wait_s=${ETA_POLL_S:-20}"
    python3 - "$t0" "$tmp/body" >> "$trace" <<'PY'
import json, sys, time
p = json.load(open(sys.argv[2])).get("progress") or {}
print(time.time() - float(sys.argv[1]), p.get("stage"), p.get("fraction"), p.get("eta_s"))
PY
    case $(field status) in succeeded) break ;; failed|cancelled) fail "job $id $(field status)" ;; esac
  done
  t1=$(date +%s.%N)
  http GET "/v1/jobs/$id/parameters"
  python3 - "$1" "$id" "$(python3 -c "print('%.1f' % ($t1 - $t0))")" "$tmp/body" <<'PY'
import json, sys
label, job, total, body = sys.argv[1:5]
p = {k: v["value"] for k, v in json.load(open(body))["parameters"].items()}
print(f"{label}: job {job}, submission to stored results {total} s; engine wall_time_s "
      f"{p['wall_time_s']:.1f}, shearing particle_steps_per_s {p['particle_steps_per_s']:.3g}, threads {p['threads']}, specimen_from_cache "
      f"{p['specimen_from_cache']}, steps {p['steps']}, peak_phi_ds_deg {p['peak_phi_ds_deg']:.2f}, "
      f"peak_psi_deg {p['peak_psi_deg']:.2f}, energy_balance_error {p['energy_balance_error']:.4f}")
PY
  [ -n "${ETA_POLL_S:-}" ] || return 0
  python3 - "$1" "$(python3 -c "print($t1 - $t0)")" "$trace" <<'PY'
import sys
label, total, trace = sys.argv[1], float(sys.argv[2]), sys.argv[3]
rows = [l.split() for l in open(trace)]
shown = [(float(t), st, float(eta)) for t, st, f, eta in rows if eta not in ("None", "null")]
out = []
for share in (0.1, 0.25, 0.5, 0.75, 0.9):  # the first sample at or after this share of the run
    hit = next((r for r in shown if r[0] >= share * total), None)
    if hit:
        out.append(f"{share:.0%} ({hit[1]}): shown {hit[2]:.0f} s, left {total - hit[0]:.0f} s")
first = next((r[0] for r in shown), None)
print(f"{label}: eta first shown at {first if first is None else round(first, 1)} s; " + "; ".join(out))
PY
}
one "cold" "$spec"
one "same specimen, friction 0.4" "$(python3 -c "import json,sys; d=json.loads(sys.argv[1]); d.setdefault('material',{})['friction']=0.4; print(json.dumps(d))" "$spec")"
kill -TERM "$pid"
for _ in $(seq 1 400); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || true
pid=""
