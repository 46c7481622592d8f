#!/usr/bin/env python3
"""Run time against error (docs/BENCHMARKS.md, "Run time against error").

Runs the study's cases with a built `shearbox`, each as `shearbox run` into OUT/<case>/, two at
a time by default (a case whose result.json exists is not run again, so the study resumes), then
compares every case with the reference of its preset and writes OUT/study.csv, OUT/study.md and
OUT/study.svg (error against cost, the Pareto front marked).

    bench/error_study.py build/shearbox OUT [--jobs 2] [--only PREFIX] [--report-only]

Cost is the CPU time of the run (user + system of the child process), which the other jobs
sharing the machine change far less than they change wall time; the runs are single-threaded.
Standard library only.
"""
import argparse
import csv
import json
import math
import os
import resource
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

# The study box: a quarter of the paper's area (44 x 28 mm, ~2 400 disks), window half its
# height, as the full box's 28 mm window is half of 56 mm. [choice] docs/BENCHMARKS.md says why.
STUDY_BOX = {"specimen.box_length_mm": 44, "specimen.box_height_mm": 28,
             "analysis.window_height_mm": 14, "numerics.threads": 1}
# In both, the shearing stage follows numerics.time_step_safety (null), as every stage did when
# this study ran (the shipped shearing default is 0.8 since; docs/NUMERICS.md §1): varying
# time_step_safety then varies the whole run's step, and the stored figures stay reproducible.
# The reference: small step, slow shear, fine records (issue: safety small, I = 1e-4).
REFERENCE = {"test.inertial_number": 1e-4, "numerics.time_step_safety": 0.25,
             "numerics.shear_time_step_safety": "null", "test.record_interval_mm": 0.025}
# Everything is varied from this point, one factor at a time.
BASE = {"test.inertial_number": 1e-3, "numerics.time_step_safety": 0.5,
        "numerics.shear_time_step_safety": "null", "test.record_interval_mm": 0.05}


def cases():
    out = []
    for preset in ("D", "I"):
        def case(name, factor, value, **over):
            s = dict(STUDY_BOX)
            s.update(BASE)
            s.update({k.replace("__", "."): v for k, v in over.items()})
            out.append({"name": f"{preset}-{name}", "preset": preset, "factor": factor,
                        "value": value, "set": s})
        ref = dict(STUDY_BOX)
        ref.update(REFERENCE)
        out.append({"name": f"ref-{preset}-s1", "preset": preset, "factor": "reference",
                    "value": "", "set": ref})
        case("base", "base", "I 1e-3, safety 0.5")
        for s in (0.25, 0.8, 1.0):
            case(f"safety{s}", "time_step_safety", s, numerics__time_step_safety=s)
        for i in (3e-4, 2e-3, 5e-3):
            case(f"I{i:g}", "inertial_number", i, test__inertial_number=i)
        for r in (0.025, 0.1, 0.2):
            case(f"rec{r}", "record_interval_mm", r, test__record_interval_mm=r)
        for i, s in ((1e-3, 1.0), (2e-3, 0.8), (2e-3, 1.0)):
            case(f"I{i:g}-safety{s}", "combined", f"I {i:g}, safety {s}",
                 test__inertial_number=i, numerics__time_step_safety=s)
        case("box22", "box", "22 x 14 mm", specimen__box_length_mm=22,
             specimen__box_height_mm=14, analysis__window_height_mm=7)
        for seed in (2, 3, 4, 5):
            case(f"seed{seed}", "seed", seed, seed=seed)
        # The same seeds at the fast candidate: its mean over 5 specimens against the base's
        # says whether a difference is systematic or the seed scatter.
        for seed in (2, 3, 4, 5):
            case(f"fast-seed{seed}", "fast seed", seed, seed=seed, test__inertial_number=2e-3,
                 numerics__time_step_safety=1.0)
    return out


def run_case(binary, out_dir, c):
    target = os.path.join(out_dir, c["name"])
    if os.path.exists(os.path.join(target, "result.json")):
        return
    # A claim, made atomically, lets two runners share one OUT without running a case twice.
    # A runner killed mid-case leaves its claim: delete OUT/*.claim of unfinished cases to resume.
    try:
        os.close(os.open(target + ".claim", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return
    cmd = [binary, "run", "--preset", c["preset"], "--out", target]
    for k, v in c["set"].items():
        cmd += ["--set", f"{k}={v}"]
    cmd += c.get("args", [])  # e.g. a specimen cache shared by paired runs
    t0 = time.monotonic()
    with open(target + ".log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - t0
    cpu = usage.ru_utime + usage.ru_stime
    with open(target + ".cost.json", "w") as f:
        json.dump({"cpu_s": cpu, "wall_s": wall, "status": os.waitstatus_to_exitcode(status),
                   "command": cmd}, f)
    print(f"{c['name']}: cpu {cpu:.0f} s, wall {wall:.0f} s, exit "
          f"{os.waitstatus_to_exitcode(status)}", flush=True)


def metrics(out_dir, name):
    """peak phi_ds, phi_ds over the last 2 mm (the critical-state value; the paper's is the
    plateau, and where our criterion says the state is not yet reached this is the end-of-test
    value), peak psi, theta_R at the window's peak, and the cost."""
    d = os.path.join(out_dir, name)
    try:
        p = json.load(open(os.path.join(d, "result.json")))["parameters"]
        cost = json.load(open(d + ".cost.json"))
    except (OSError, ValueError):
        return None
    rows = list(csv.DictReader(open(os.path.join(d, "curves.csv"))))
    u = [float(r["displacement_mm"]) for r in rows]
    ratio = [float(r["stress_ratio"]) for r in rows]
    end = max(u)
    tail = [x for uu, x in zip(u, ratio) if uu >= end - 2.0]
    phi_end = math.degrees(math.atan(sum(tail) / len(tail)))
    return {"peak_phi_ds_deg": p["peak_phi_ds_deg"], "end_phi_ds_deg": phi_end,
            "peak_psi_deg": p["peak_psi_deg"], "theta_R_deg": p.get("theta_R_deg"),
            "cpu_s": cost["cpu_s"], "wall_s": cost["wall_s"],
            "energy_balance_error": p.get("energy_balance_error"),
            "quasi_static_mismatch": p.get("quasi_static_mismatch"),
            "particles": p["particle_count"], "steps": p["steps"]}


KEYS = ("peak_phi_ds_deg", "end_phi_ds_deg", "peak_psi_deg", "theta_R_deg")
LIMITS = {"peak_phi_ds_deg": 1.0, "end_phi_ds_deg": 1.0, "peak_psi_deg": 1.5}


def report(out_dir, all_cases):
    rows = []
    refs = {}
    for c in all_cases:
        m = metrics(out_dir, c["name"])
        if m is None:
            continue
        if c["factor"] == "reference":
            refs[c["preset"]] = m
        rows.append((c, m))
    table = []
    for c, m in rows:
        ref = refs.get(c["preset"])
        if ref is None:
            continue
        err = {k: (m[k] - ref[k]) if m[k] is not None and ref[k] is not None else None
               for k in KEYS}
        # Normalised error: the largest of |error| / limit over the three limited quantities; a
        # case within every limit has it <= 1.
        norm = max(abs(err[k]) / LIMITS[k] for k in LIMITS)
        table.append({"case": c["name"], "preset": c["preset"], "factor": c["factor"],
                      "value": c["value"], **{k: m[k] for k in KEYS},
                      **{"err_" + k: err[k] for k in KEYS}, "normalised_error": norm,
                      "cpu_s": m["cpu_s"], "wall_s": m["wall_s"], "steps": m["steps"],
                      "energy_balance_error": m["energy_balance_error"],
                      "quasi_static_mismatch": m["quasi_static_mismatch"]})
    # Seed scatter: standard deviation of each quantity over seed 1 (base) and seeds 2-5.
    scatter = {}
    for preset in refs:
        vals = [r for r in table if r["preset"] == preset and r["factor"] in ("seed", "base")]
        fast = [r for r in table if r["preset"] == preset and
                (r["factor"] == "fast seed" or r["case"].endswith("I0.002-safety1.0"))]
        if len(vals) >= 2:
            scatter[preset] = {}
            for k in KEYS:
                xs = [r[k] for r in vals if r[k] is not None]
                mean = sum(xs) / len(xs)
                scatter[preset][k] = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1))
            scatter[preset]["n"] = len(vals)
            # Means over the seeds at the base and at the fast candidate, and their difference.
            for label, group in (("base_mean", vals), ("fast_mean", fast)):
                scatter[preset][label] = {
                    k: sum(r[k] for r in group) / len(group) for k in KEYS if group} if group else {}
            scatter[preset]["n_fast"] = len(fast)
    # Pareto front per preset over (cpu_s, normalised_error), among the numerical settings
    # (seeds and box size are not settings one trades for time).
    for preset in refs:
        cand = [r for r in table if r["preset"] == preset and
                r["factor"] not in ("seed", "box", "fast seed")]
        for r in cand:
            r["pareto"] = not any(o is not r and o["cpu_s"] <= r["cpu_s"] and
                                  o["normalised_error"] <= r["normalised_error"] and
                                  (o["cpu_s"] < r["cpu_s"] or
                                   o["normalised_error"] < r["normalised_error"]) for o in cand)
    for r in table:
        r.setdefault("pareto", False)
    with open(os.path.join(out_dir, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()) + ["pareto"], extrasaction="ignore")
        w.writeheader()
        for r in table:
            w.writerow(r)
    fmt = lambda x, p=1: "–" if x is None else f"{x:.{p}f}"
    lines = ["| case | factor | value | peak φds | end φds | peak ψ | θR | Δpeak φ | Δend φ | Δψ |"
             " ΔθR | norm. error | CPU s | Pareto |", "|" + "---|" * 14]
    for r in table:
        lines.append(f"| {r['case']} | {r['factor']} | {r['value']} | {fmt(r['peak_phi_ds_deg'])}"
                     f" | {fmt(r['end_phi_ds_deg'])} | {fmt(r['peak_psi_deg'])} | "
                     f"{fmt(r['theta_R_deg'])} | {fmt(r['err_peak_phi_ds_deg'], 2)} | "
                     f"{fmt(r['err_end_phi_ds_deg'], 2)} | {fmt(r['err_peak_psi_deg'], 2)} | "
                     f"{fmt(r['err_theta_R_deg'], 2)} | {r['normalised_error']:.2f} | "
                     f"{r['cpu_s']:.0f} | {'yes' if r.get('pareto') else ''} |")
    lines.append("")
    for preset, s in scatter.items():
        lines.append(f"Seed scatter, preset {preset} (standard deviation over {s['n']} seeds at "
                     f"the base settings): peak φds {s['peak_phi_ds_deg']:.2f}°, end φds "
                     f"{s['end_phi_ds_deg']:.2f}°, peak ψ {s['peak_psi_deg']:.2f}°, θR "
                     f"{s['theta_R_deg']:.2f}°.")
        b, f = s.get("base_mean", {}), s.get("fast_mean", {})
        if b and f and s["n_fast"] >= 2:
            lines.append(f"Means over seeds, preset {preset}: base ({s['n']} seeds) / fast "
                         f"I 2e-3 + safety 1.0 ({s['n_fast']} seeds): " + ", ".join(
                             f"{k} {b[k]:.2f} / {f[k]:.2f} (Δ {f[k] - b[k]:+.2f})" for k in KEYS))
    open(os.path.join(out_dir, "study.md"), "w").write("\n".join(lines) + "\n")
    svg(os.path.join(out_dir, "study.svg"), table)
    print("\n".join(lines))


def panel(out, x0, pw, H, M, tmin, tmax, ymax, title):
    """One panel of an error-against-CPU plot: frame, title, the limit line at 1, log-x and
    y ticks. Returns the maps X(cpu seconds) and Y(normalised error) to SVG coordinates."""
    X = lambda t: x0 + pw * math.log(t / tmin) / math.log(tmax / tmin)
    Y = lambda e: H - M - (H - 2 * M) * min(e, ymax) / ymax
    out.append(f'<rect x="{x0}" y="{M}" width="{pw}" height="{H - 2 * M}" fill="none" '
               'stroke="#444"/>')
    out.append(f'<text x="{x0 + pw / 2}" y="{M - 20}" text-anchor="middle" '
               f'font-weight="bold">{title}</text>')
    out.append(f'<line x1="{x0}" x2="{x0 + pw}" y1="{Y(1)}" y2="{Y(1)}" stroke="#d62728" '
               'stroke-dasharray="4 3"/>')
    out.append(f'<text x="{x0 + pw - 3}" y="{Y(1) - 4}" text-anchor="end" fill="#d62728">'
               'limit (1° φ, 1.5° ψ)</text>')
    t = 10 ** math.floor(math.log10(tmin))
    while t <= tmax:
        for f in (1, 2, 5):
            if tmin <= t * f <= tmax:
                out.append(f'<text x="{X(t * f)}" y="{H - M + 14}" text-anchor="middle">'
                           f'{t * f:g}</text>')
        t *= 10
    for e in range(0, int(ymax) + 1):
        out.append(f'<text x="{x0 - 5}" y="{Y(e) + 4}" text-anchor="end">{e}</text>')
    return X, Y


def svg(path, table):
    """Normalised error against CPU time, log-x, one panel per preset; Pareto points ringed."""
    W, H, M = 760, 330, 55
    presets = sorted({r["preset"] for r in table})
    pw = (W - M * (len(presets) + 1)) / len(presets)
    colors = {"reference": "#000", "base": "#d62728", "time_step_safety": "#1f77b4",
              "inertial_number": "#2ca02c", "record_interval_mm": "#9467bd", "combined": "#ff7f0e",
              "box": "#8c564b", "seed": "#7f7f7f", "fast seed": "#17becf"}
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif" font-size="11">', f'<rect width="{W}" height="{H}" '
           'fill="white"/>']
    for n, preset in enumerate(presets):
        rows = [r for r in table if r["preset"] == preset]
        x0 = M + n * (pw + M)
        ymax = max(2.0, max(min(r["normalised_error"], 6.0) for r in rows) * 1.1)
        tmin = min(r["cpu_s"] for r in rows) / 1.5
        tmax = max(r["cpu_s"] for r in rows) * 1.5
        X, Y = panel(out, x0, pw, H, M, tmin, tmax, ymax, f"preset {preset} (44 x 28 mm)")
        front = sorted((r for r in rows if r.get("pareto")), key=lambda r: r["cpu_s"])
        if len(front) > 1:
            pts = " ".join(f"{X(r['cpu_s']):.1f},{Y(r['normalised_error']):.1f}" for r in front)
            out.append(f'<polyline points="{pts}" fill="none" stroke="#000" stroke-width="1"/>')
        for r in rows:
            cx, cy = X(r["cpu_s"]), Y(r["normalised_error"])
            out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="4" '
                       f'fill="{colors.get(r["factor"], "#000")}"><title>{r["case"]}</title>'
                       '</circle>')
            if r.get("pareto"):
                out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="7" fill="none" '
                           'stroke="#000"/>')
            if r["factor"] in ("base", "combined", "reference"):
                label = "reference" if r["factor"] == "reference" else r["case"][2:]
                out.append(f'<text x="{cx + 8:.1f}" y="{cy - 6:.1f}">{label}</text>')
        out.append(f'<text x="{x0 + pw / 2}" y="{H - M + 30}" text-anchor="middle">CPU time of '
                   'the run (s, log)</text>')
    out.append(f'<text x="14" y="{H / 2}" transform="rotate(-90 14 {H / 2})" '
               'text-anchor="middle">normalised error (max |Δ| / limit)</text>')
    ly = H - 12
    lx = M
    for k, c in colors.items():
        out.append(f'<circle cx="{lx}" cy="{ly - 4}" r="4" fill="{c}"/><text x="{lx + 7}" '
                   f'y="{ly}">{k}</text>')
        lx += 12 + 6 * len(k)
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    a = argparse.ArgumentParser()
    a.add_argument("binary")
    a.add_argument("out")
    a.add_argument("--jobs", type=int, default=2)
    a.add_argument("--only", default="")
    a.add_argument("--report-only", action="store_true")
    o = a.parse_args()
    os.makedirs(o.out, exist_ok=True)
    all_cases = cases()
    todo = [c for c in all_cases if c["name"].startswith(o.only)]
    if not o.report_only:
        with ThreadPoolExecutor(o.jobs) as pool:
            list(pool.map(lambda c: run_case(o.binary, o.out, c), todo))
    report(o.out, all_cases)


if __name__ == "__main__":
    sys.exit(main())
