#!/usr/bin/env python3
"""Paired error of the numerical settings (docs/BENCHMARKS.md, "Paired error").

The one-at-a-time study (error_study.py) compares runs on different specimens, and the specimen
scatter (~2 degrees at its box size) hides any error below that. Here every setting shears the
*same* consolidated specimen as the reference does (one specimen cache, and the reference's finer
step given as numerics.shear_time_step_safety so it does not change the specimen's key). The
difference to the reference is then the error of the shearing stage's numerics on that
specimen; over several seeds its mean is the systematic error and its spread says how far the
trajectories part (a granular shear is chaotic: two settings never follow one path).

    bench/paired_error.py build/shearbox OUT [--seeds 5] [--jobs 2] [--report-only]

Writes OUT/paired.md and OUT/paired.csv. Resumable: a case whose result.json exists is not run
again. Standard library only.
"""
import argparse
import csv
import json
import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from error_study import BASE, KEYS, LIMITS, STUDY_BOX, metrics, run_case  # noqa: E402

# The reference's shearing stage (issue: small step, I = 1e-4, fine records), on the base's
# specimen: consolidation keeps the base's safety 0.5.
REFERENCE_SHEAR = {"test.inertial_number": 1e-4, "numerics.shear_time_step_safety": 0.25,
                   "test.record_interval_mm": 0.025}
# The settings compared with it; "default" is the shipped one.
VARIANTS = {
    "default": {},
    "I5e-4": {"test.inertial_number": 5e-4},
    "fast": {"test.inertial_number": 2e-3, "numerics.shear_time_step_safety": 1.0},
}


def cases(out_dir, seeds):
    cache = ["--specimen-cache", os.path.join(out_dir, "specimens")]
    groups = {"default": [], "variant": [], "reference": []}
    for seed in range(1, seeds + 1):
        for preset in ("D", "I"):
            def case(variant, over):
                s = dict(STUDY_BOX)
                s.update(BASE)
                s.update(over)
                s["seed"] = seed
                return {"name": f"pair-{preset}-s{seed}-{variant}", "preset": preset,
                        "seed": seed, "variant": variant, "set": s, "args": cache}
            groups["default"].append(case("default", {}))
            groups["variant"] += [case(v, o) for v, o in VARIANTS.items() if v != "default"]
            groups["reference"].append(case("reference", REFERENCE_SHEAR))
    # The defaults first (each consolidates the specimen the others restore), the expensive
    # references last, D and I alternating per seed, so that a partial run still pairs.
    return groups["default"] + groups["variant"] + groups["reference"]


def porosity(out_dir, name):
    try:
        return json.load(open(os.path.join(out_dir, name, "result.json")))["parameters"]["porosity"]
    except (OSError, ValueError, KeyError):
        return None


def report(out_dir, all_cases):
    m = {c["name"]: metrics(out_dir, c["name"]) for c in all_cases}
    rows, lines = [], []
    lines.append("| preset | setting | seeds | Δpeak φds (mean ± sd) | Δend φds | Δpeak ψ | ΔθR | "
                 "within limits (mean + 2 se) | CPU s (median) |")
    lines.append("|" + "---|" * 9)
    for preset in ("D", "I"):
        for variant in list(VARIANTS) + ["reference"]:
            diffs = {k: [] for k in KEYS}
            cpu = []
            for c in all_cases:
                if c["preset"] != preset or c["variant"] != variant:
                    continue
                ref_name = f"pair-{preset}-s{c['seed']}-reference"
                ref = m.get(ref_name)
                mine = m.get(c["name"])
                if mine is None:
                    continue
                # A pair must shear one specimen: the consolidated porosity, bit for bit.
                if ref is not None and porosity(out_dir, c["name"]) != porosity(out_dir, ref_name):
                    raise SystemExit(f"{c['name']}: not the reference's specimen")
                cpu.append(mine["cpu_s"])
                if ref is None:
                    continue
                row = {"preset": preset, "variant": variant, "seed": c["seed"],
                       "cpu_s": mine["cpu_s"], "ref_cpu_s": ref["cpu_s"],
                       "quasi_static_mismatch": mine["quasi_static_mismatch"]}
                for k in KEYS:
                    row[k] = mine[k]
                    row["ref_" + k] = ref[k]
                    if mine[k] is not None and ref[k] is not None:
                        diffs[k].append(mine[k] - ref[k])
                        row["err_" + k] = mine[k] - ref[k]
                rows.append(row)
            n = len(diffs[KEYS[0]])
            if not cpu:
                continue
            cpu_med = sorted(cpu)[len(cpu) // 2]
            if variant == "reference":
                # The reference's own seed-to-seed scatter (standard deviation): the issue asks
                # for it beside the errors.
                refs = [m[c["name"]] for c in all_cases if c["preset"] == preset and
                        c["variant"] == "reference" and m.get(c["name"])]
                cells = []
                for k in KEYS:
                    xs = [r[k] for r in refs if r[k] is not None]
                    if len(xs) > 1:
                        mean = sum(xs) / len(xs)
                        sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1))
                        cells.append(f"{mean:.2f} (sd {sd:.2f})")
                    else:
                        cells.append("–")
                lines.append(f"| {preset} | reference: mean (seed sd) | {len(refs)} | " +
                             " | ".join(cells) + f" | | {cpu_med:.0f} |")
                continue
            if n == 0:
                continue

            def stat(xs):
                mean = sum(xs) / len(xs)
                sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 \
                    else float("nan")
                return mean, sd

            cells, verdict = [], []
            for k in KEYS:
                xs = diffs[k]
                if not xs:
                    cells.append("–")
                    continue
                mean, sd = stat(xs)
                cells.append(f"{mean:+.2f} ± {sd:.2f}")
                if k in LIMITS and len(xs) > 1:
                    # Within the limit with ~95 % confidence: |mean| + 2 standard errors.
                    bound = abs(mean) + 2.0 * sd / math.sqrt(len(xs))
                    verdict.append(f"{'yes' if bound <= LIMITS[k] else 'NO'} "
                                   f"({bound:.2f}/{LIMITS[k]:g})")
            lines.append(f"| {preset} | {variant} | {n} | " + " | ".join(cells) + " | " +
                         ", ".join(verdict) + f" | {cpu_med:.0f} |")
    lines.append("")
    lines.append("Δ = setting − reference on the same specimen (seed); the reference shears it "
                 "at I = 1e-4, shear safety 0.25, records every 0.025 mm. The verdict column "
                 "gives |mean| + 2 standard errors against the limit, for peak φds, end φds and "
                 "peak ψ in that order. The reference row gives its values' mean and their "
                 "standard deviation over the seeds (the specimen scatter).")
    if rows:
        with open(os.path.join(out_dir, "paired.csv"), "w", newline="") as f:
            fields = sorted({k for r in rows for k in r})
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            for r in rows:
                w.writerow(r)
    open(os.path.join(out_dir, "paired.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    a = argparse.ArgumentParser()
    a.add_argument("binary")
    a.add_argument("out")
    a.add_argument("--seeds", type=int, default=5)
    a.add_argument("--jobs", type=int, default=2)
    a.add_argument("--report-only", action="store_true")
    o = a.parse_args()
    os.makedirs(o.out, exist_ok=True)
    all_cases = cases(o.out, o.seeds)
    if not o.report_only:
        with ThreadPoolExecutor(o.jobs) as pool:
            list(pool.map(lambda c: run_case(o.binary, o.out, c), all_cases))
    report(o.out, all_cases)


if __name__ == "__main__":
    sys.exit(main())
