#!/usr/bin/env bash
# `shearbox series` and the service agree (issue 25): the same series on the small box at
# three stresses, run by the command line and by the built server, gives the same envelope to
# the last digit (the fit rows of envelope.csv, phi_deg and cohesion_kPa included) and the same
# envelope plot byte for byte, and `shearbox export` writes an AGS4 file of it. Loopback only; only our own server is
# signalled, by pid; every wait has a deadline. Usage: series_cli.sh path/to/shearbox
set -euo pipefail
bin=${1:?usage: series_cli.sh path/to/shearbox}
# shellcheck source=server_lib.sh
source "$(dirname "$0")/server_lib.sh"

"$bin" series --preset D --set specimen.box_length_mm=22 --set specimen.box_height_mm=14 \
  --set test.max_displacement_mm=0.5 --normal-stresses 300,100,500 --out "$tmp/cli" \
  >"$tmp/cli.out" 2>"$tmp/log-cli" || fail "shearbox series failed"
for f in envelope.json envelope.csv plots/envelope.svg 100kPa/result.json 300kPa/curves.csv 500kPa/result.json; do
  [ -s "$tmp/cli/$f" ] || fail "shearbox series did not write $f"
done
grep -q "^peak: phi' " "$tmp/cli.out" || fail "no peak envelope line: $(cat "$tmp/cli.out")"

"$bin" export --format ags4 --out "$tmp/cli.ags" "$tmp/cli" || fail "shearbox export failed"
head -c 16 "$tmp/cli.ags" | grep -q '^"GROUP","PROJ"' || fail "the AGS4 file does not start with PROJ"
[ "$(grep -c $'\r$' "$tmp/cli.ags")" = "$(wc -l <"$tmp/cli.ags")" ] || fail "a line without CR LF"
[ "$(grep -c '^"DATA","SIM"' "$tmp/cli.ags")" -ge 5 ] || fail "SAMP, SHBG and 3 SHBT rows missing"

start_server "$tmp/log-server"
spec='{"preset":"D","specimen":{"box_length_mm":22,"box_height_mm":14},"test":{"max_displacement_mm":0.5},"normal_stresses_kPa":[100,300,500]}'
http POST /v1/series "$spec"
[ "$HTTP_STATUS" = 201 ] || fail "submit answered $HTTP_STATUS: $(cat "$tmp/body")"
id=$(field id)
deadline=$((SECONDS + 600))
while :; do
  http GET "/v1/series/$id/envelope?format=csv"
  [ "$HTTP_STATUS" = 200 ] && break
  [ "$HTTP_STATUS" = 409 ] || fail "envelope answered $HTTP_STATUS: $(cat "$tmp/body")"
  [ $SECONDS -lt $deadline ] || fail "the series did not finish within 600 s"
  sleep 0.2
done
cp "$tmp/body" "$tmp/server.csv"
grep -E '^(fit|through_origin),' "$tmp/cli/envelope.csv" >"$tmp/cli.fits"
grep -E '^(fit|through_origin),' "$tmp/server.csv" >"$tmp/server.fits"
[ "$(wc -l <"$tmp/cli.fits")" = 4 ] || fail "the command line's envelope has no 4 fit rows"
cmp -s "$tmp/cli.fits" "$tmp/server.fits" ||
  fail "the envelopes differ: $(diff "$tmp/cli.fits" "$tmp/server.fits")"
http GET "/v1/series/$id/plots/envelope.svg"
[ "$HTTP_STATUS" = 200 ] || fail "the envelope plot answered $HTTP_STATUS"
# (http() reads the body through $(...), which drops trailing newlines: compare likewise.)
cmp -s <(printf '%s' "$(cat "$tmp/cli/plots/envelope.svg")") "$tmp/body" ||
  fail "the command line's envelope plot differs from the server's"
http GET "/v1/series/$id/export?format=ags4"
[ "$HTTP_STATUS" = 200 ] || fail "export answered $HTTP_STATUS"

kill -TERM "$pid"
for _ in $(seq 1 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
wait "$pid" || fail "the server exited with an error on SIGTERM"
pid=""
echo "series_cli: ok ($(grep '^fit,peak' "$tmp/server.fits"))"
