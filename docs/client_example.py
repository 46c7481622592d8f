#!/usr/bin/env python3
"""Submit a direct shear test to a shearbox server, wait for it, save its curves as CSV.

Standard library only, as laboratory software would do it:

    python3 docs/client_example.py --server http://127.0.0.1:8080 --preset D \
        --set specimen.box_length_mm=22 --set specimen.box_height_mm=14 \
        --set test.max_displacement_mm=0.3 --out curves-D.csv

The submission carries an Idempotency-Key, so re-running the script after a network error
returns the same job instead of starting a second one. Polling uses the server's long-poll
(?wait_s=) and ETag, so it costs a request per stage change rather than a request per second.
"""
import argparse
import json
import os
import sys
import time
import urllib.error
import urllib.request
import uuid


def request(server, method, path, body=None, headers=None, token=None):
    """One HTTP request; returns (status, headers, body bytes). Problem documents are raised."""
    data = None if body is None else json.dumps(body).encode()
    h = {"Accept": "application/json"}
    if data is not None:
        h["Content-Type"] = "application/json"  # never form-encoded (see README)
    if token:
        h["Authorization"] = "Bearer " + token
    h.update(headers or {})
    req = urllib.request.Request(server + path, data=data, method=method, headers=h)
    try:
        with urllib.request.urlopen(req, timeout=90) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        if e.code == 304:
            return 304, e.headers, b""
        problem = e.read().decode(errors="replace")
        if e.code == 429:  # queue full: wait as told, then try again
            return 429, e.headers, problem.encode()
        sys.exit(f"{method} {path}: HTTP {e.code}\n{problem}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--server", default=os.environ.get("SHEARBOX_URL", "http://127.0.0.1:8080"))
    p.add_argument("--token", default=os.environ.get("SHEARBOX_TOKEN"))
    p.add_argument("--preset", default="D")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="a spec field, e.g. test.normal_stress_kPa=300")
    p.add_argument("--out", default="curves.csv")
    a = p.parse_args()

    spec = {"preset": a.preset}
    for item in a.set:
        path, _, text = item.partition("=")
        *groups, name = path.split(".")
        node = spec
        for g in groups:
            node = node.setdefault(g, {})
        try:
            node[name] = json.loads(text)
        except json.JSONDecodeError:
            node[name] = text

    key = str(uuid.uuid4())
    while True:
        status, headers, body = request(a.server, "POST", "/v1/jobs", spec,
                                        {"Idempotency-Key": key}, a.token)
        if status != 429:
            break
        time.sleep(int(headers.get("Retry-After", "5")))
    job = json.loads(body)
    location = headers["Location"]
    print(f"job {job['id']} {job['status']}", file=sys.stderr)

    etag = None
    while job["status"] in ("queued", "running"):
        h = {"If-None-Match": etag} if etag else {}
        status, headers, body = request(a.server, "GET", location + "?wait_s=30", None, h,
                                        a.token)
        if status == 200:
            job = json.loads(body)
            etag = headers.get("ETag")
            pr = job["progress"]
            if pr.get("stage"):
                eta = pr.get("eta_s")
                print(f"  {job['status']} {pr['stage']} {100 * pr['fraction']:.0f}%"
                      + (f", about {eta:.0f} s left" if eta is not None else ""),
                      file=sys.stderr)

    if job["status"] != "succeeded":
        sys.exit(f"job {job['id']} {job['status']}: {json.dumps(job.get('error'), indent=2)}")
    _, _, csv = request(a.server, "GET", location + "/curves?format=csv", token=a.token)
    with open(a.out, "wb") as f:
        f.write(csv)
    s = job["summary"]
    print(f"peak phi_ds {s['peak_phi_ds_deg']:.1f} deg at {s['peak_displacement_mm']:.2f} mm; "
          f"curves in {a.out}")


if __name__ == "__main__":
    main()
