#!/usr/bin/env python3
"""Submit a direct shear test to a shearbox server, wait for it, save its curves as CSV.

Standard library only, as laboratory software would do it:

    python3 docs/client_example.py --server http://127.0.0.1:8080 --preset D \
        --set specimen.box_length_mm=22 --set specimen.box_height_mm=14 \
        --set test.max_displacement_mm=0.3 --out curves-D.csv

With --series 100,300,500 it submits a test series instead (one test per normal stress), waits
for all of them, prints the failure envelope (c' and phi' for peak and critical state) and saves
it as CSV.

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
    p.add_argument("--series", metavar="S1,S2,S3",
                   help="normal stresses in kPa: submit a series and print its envelope")
    p.add_argument("--out", default=None, help="curves.csv (a job) or envelope.csv (a series)")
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

    if a.series:
        spec["normal_stresses_kPa"] = [float(x) for x in a.series.split(",")]
        run_series(a, spec)
    else:
        run_job(a, spec)


def submit(a, path, spec):
    """POST with an Idempotency-Key, waiting as told while the queue is full."""
    key = str(uuid.uuid4())
    while True:
        status, headers, body = request(a.server, "POST", path, spec,
                                        {"Idempotency-Key": key}, a.token)
        if status != 429:
            return json.loads(body), headers["Location"]
        time.sleep(int(headers.get("Retry-After", "5")))


def follow(a, location, doc, describe):
    """Long-polls a job or a series until it has finished; prints each change."""
    etag = None
    while doc["status"] in ("queued", "running"):
        h = {"If-None-Match": etag} if etag else {}
        status, headers, body = request(a.server, "GET", location + "?wait_s=30", None, h,
                                        a.token)
        if status == 200:
            doc = json.loads(body)
            etag = headers.get("ETag")
            line = describe(doc)
            if line:
                print(line, file=sys.stderr)
    return doc


def job_line(job):
    pr = job["progress"]
    if not pr.get("stage"):
        return None
    eta = pr.get("eta_s")
    return (f"  {job['status']} {pr['stage']} {100 * pr['fraction']:.0f}%"
            + (f", about {eta:.0f} s left" if eta is not None else ""))


def series_line(series):
    pr = series["progress"]
    eta = pr.get("eta_s")
    return (f"  {series['status']} {100 * pr['fraction']:.0f}%, {pr['jobs_succeeded']} of "
            f"{pr['jobs']} tests done" + (f", about {eta:.0f} s left" if eta is not None else ""))


def run_job(a, spec):
    job, location = submit(a, "/v1/jobs", spec)
    print(f"job {job['id']} {job['status']}", file=sys.stderr)
    job = follow(a, location, job, job_line)
    if job["status"] != "succeeded":
        sys.exit(f"job {job['id']} {job['status']}: {json.dumps(job.get('error'), indent=2)}")
    out = a.out or "curves.csv"
    _, _, csv = request(a.server, "GET", location + "/curves?format=csv", token=a.token)
    with open(out, "wb") as f:
        f.write(csv)
    s = job["summary"]
    print(f"peak phi_ds {s['peak_phi_ds_deg']:.1f} deg at {s['peak_displacement_mm']:.2f} mm; "
          f"curves in {out}")


def run_series(a, spec):
    series, location = submit(a, "/v1/series", spec)
    print(f"series {series['id']} {series['status']}: {len(series['jobs'])} tests at "
          f"{series['normal_stresses_kPa']} kPa", file=sys.stderr)
    series = follow(a, location, series, series_line)
    if series["status"] != "succeeded":
        sys.exit(f"series {series['id']} {series['status']}: "
                 f"{json.dumps(series.get('error'), indent=2)}")
    envelope = series["envelope"]
    for state in ("peak", "critical"):
        e = envelope.get(state)
        if not e:
            print(f"{state}: not available")
            continue
        points = ", ".join(f"{p['normal_stress_kPa']:g} kPa: {p['shear_stress_kPa']:.1f}"
                           for p in e["points"])
        print(f"{state}: phi' {e['phi_deg']:.2f} +- {e['phi_se_deg']:.2f} deg, "
              f"c' {e['cohesion_kPa']:.2f} +- {e['cohesion_se_kPa']:.2f} kPa, r2 {e['r2']:.4f}; "
              f"through the origin phi' {e['through_origin']['phi_deg']:.2f} deg "
              f"(tau kPa at {points})")
    out = a.out or "envelope.csv"
    _, _, csv = request(a.server, "GET", location + "/envelope?format=csv", token=a.token)
    with open(out, "wb") as f:
        f.write(csv)
    print(f"envelope in {out}")


if __name__ == "__main__":
    main()
