#!/usr/bin/env bash
# End to end (docs/BENCHMARKS.md): preset D at the shipped defaults through the service, from the
# POST to the stored results, on a fresh server (default workers, cores and specimen cache) with a
# temporary database; then the same specimen sheared again at another friction, which the
# specimen cache serves. Loopback only; only our own server is signalled, by pid.
# Usage: bench/end_to_end.sh path/to/shearbox [SPEC_JSON]
set -euo pipefail
bin=${1:?usage: end_to_end.sh path/to/shearbox [SPEC_JSON]}
spec=${2:-'{"preset":"D"}'}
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
  local t0 t1 id
  t0=$(date +%s.%N)
  http POST /v1/jobs "$2"
  [ "$HTTP_STATUS" = 201 ] || fail "submit answered $HTTP_STATUS: $(cat "$tmp/body")"
  id=$(field id)
  while :; do
    http GET "/v1/jobs/$id?wait_s=20"
    case $(field status) in succeeded) break ;; failed|cancelled) fail "job $id $(field status)" ;; esac
  done
  t1=$(date +%s.%N)
  http GET "/v1/jobs/$id/parameters"
  python3 - "$1" "$id" "$(python3 -c "print('%.1f' % ($t1 - $t0))")" "$tmp/body" <<'PY'
import json, sys
label, job, total, body = sys.argv[1:5]
p = {k: v["value"] for k, v in json.load(open(body))["parameters"].items()}
print(f"{label}: job {job}, submission to stored results {total} s; engine wall_time_s "
      f"{p['wall_time_s']:.1f}, threads {p['threads']}, specimen_from_cache "
      f"{p['specimen_from_cache']}, steps {p['steps']}, peak_phi_ds_deg {p['peak_phi_ds_deg']:.2f}, "
      f"peak_psi_deg {p['peak_psi_deg']:.2f}, energy_balance_error {p['energy_balance_error']:.4f}")
PY
}
one "cold" "$spec"
one "same specimen, friction 0.4" "$(python3 -c "import json,sys; d=json.loads(sys.argv[1]); d.setdefault('material',{})['friction']=0.4; print(json.dumps(d))" "$spec")"
kill -TERM "$pid"
for _ in $(seq 1 400); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || true
pid=""
