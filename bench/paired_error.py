#!/usr/bin/env python3
"""Paired error of the numerical settings (docs/BENCHMARKS.md, "Run time against error").

The one-at-a-time study (error_study.py) compares runs on different specimens, and the specimen
scatter (~2 degrees at its box size) hides any error below that. Here every setting shears the
*same* consolidated specimen as the reference does (one specimen cache, and the reference's finer
step given as numerics.shear_time_step_safety so it does not change the specimen's key). The
difference to the reference is then the error of the shearing stage's numerics on that
specimen; over several seeds its mean is the systematic error and its spread says how far the
trajectories part (a granular shear is chaotic: two settings never follow one path).

    bench/paired_error.py build/shearbox OUT [--seeds 5] [--jobs 2] [--report-only]
        [--extend 10 --extend-presets D --extend-variants default]
        [--variants default,safety0.8] [--stored-references docs/study/paired.csv
        [--run-missing-references 9]]

--stored-references takes each reference's figures from an earlier study's paired.csv instead of
running it again (a D reference costs ~840 CPU-s on the EPYC). That is valid only while the
binary shears every specimen exactly as the one that made the CSV did, so the default of every
seed is run as well, and the report refuses a seed whose default differs from the stored
default's figures in any bit. --run-missing-references N runs, beside the stored ones, the
references of the seeds up to N that the stored study lacks (more pairs against the reference
where a bound is close to its limit); without it those seeds are compared with the default only.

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
from error_study import BASE, KEYS, LIMITS, STUDY_BOX, metrics, panel, run_case  # noqa: E402

# The reference's shearing stage (issue: small step, I = 1e-4, fine records), on the base's
# specimen: consolidation keeps the base's safety 0.5.
# Its step, 0.1 of the springs' bound (docs/NUMERICS.md §1), is the absolute step of the
# stored studies' reference (0.25 of the explicit-dashpot bound, 0.095 of the springs').
REFERENCE_SHEAR = {"test.inertial_number": 1e-4, "numerics.shear_time_step_safety": 0.1,
                   "test.record_interval_mm": 0.025}
PRESETS = ("D", "I")  # --presets narrows them
# The settings compared with it. "default" is the base of error_study (I 1e-3, safety 0.5 in
# every stage): the shipped setting until the shearing stage's default became 0.8 (the
# "safety0.8" variant), decided from this study's figures; it stays the study's baseline, so the
# stored studies remain reproducible and it still consolidates the specimen the others shear.
VARIANTS = {
    "default": {},
    "I5e-4": {"test.inertial_number": 5e-4},
    "fast": {"test.inertial_number": 2e-3, "numerics.shear_time_step_safety": 1.0},
    # The default's trajectory recorded as finely as the reference: what of the difference is
    # the record interval (a measurement setting) rather than the motion.
    "rec0.025": {"test.record_interval_mm": 0.025},
    # The reference's step at the default's speed: what of the difference is the time step.
    "safety0.25": {"numerics.shear_time_step_safety": 0.25},
    # Coarser shearing steps at the default's speed: is the default's step finer than its
    # accuracy needs? (The stable bound lies at 1.1-1.25 x the engine's estimate,
    # docs/STABILITY.md §1.)
    "safety0.8": {"numerics.shear_time_step_safety": 0.8},
    "safety1.0": {"numerics.shear_time_step_safety": 1.0},
    # The default's step made 0.02 % longer: no numerical difference worth the name, but not
    # the same bits, so the trajectory parts from the default's as a chaotic shear does. Its
    # spread against the default is the floor under any setting's (the chaos, not the numerics).
    "safety0.5001": {"numerics.shear_time_step_safety": 0.5001},
}


def cases(out_dir, seeds, extend=0, extend_presets=(), extend_variants=(), variants=None):
    """Every setting on seeds 1..seeds; on seeds seeds+1..extend only extend_variants (and the
    reference) of extend_presets: more pairs where a bound is close to its limit."""
    cache = ["--specimen-cache", os.path.join(out_dir, "specimens")]
    groups = {"default": [], "variant": [], "reference": []}
    for seed in range(1, max(seeds, extend) + 1):
        for preset in PRESETS:
            if seed > seeds and preset not in extend_presets:
                continue
            wanted = VARIANTS if seed <= seeds else {v: VARIANTS[v] for v in extend_variants}
            if variants:
                wanted = {v: o for v, o in wanted.items() if v in variants}
            def case(variant, over):
                s = dict(STUDY_BOX)
                s.update(BASE)
                s.update(over)
                s["seed"] = seed
                return {"name": f"pair-{preset}-s{seed}-{variant}", "preset": preset,
                        "seed": seed, "variant": variant, "set": s, "args": cache}
            # The default always: it consolidates the specimen the others restore.
            groups["default"].append(case("default", {}))
            groups["variant"] += [case(v, o) for v, o in wanted.items() if v != "default"]
            groups["reference"].append(case("reference", REFERENCE_SHEAR))
    # The defaults first (each consolidates the specimen the others restore), the expensive
    # references last, D and I alternating per seed, so that a partial run still pairs.
    return groups["default"] + groups["variant"] + groups["reference"]


def student_t95(dof):
    """Two-sided 95 % quantile of Student's t (tabulated; 1.96 beyond the table)."""
    table = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
             9: 2.262, 10: 2.228}
    return table.get(dof, 1.96)


def mean_sd(xs):
    """Mean and sample standard deviation (nan for a single value)."""
    mean = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 \
        else float("nan")
    return mean, sd


def porosity(out_dir, name):
    try:
        return json.load(open(os.path.join(out_dir, name, "result.json")))["parameters"]["porosity"]
    except (OSError, ValueError, KeyError):
        return None


def stored_references(path):
    """From an earlier study's paired.csv: (preset, seed) -> the reference's figures, and
    (preset, seed) -> the default's figures (what this binary must reproduce)."""
    refs, defaults = {}, {}
    num = lambda v: float(v) if v not in ("", None) else None
    for r in csv.DictReader(open(path)):
        key = (r["preset"], int(r["seed"]))
        refs[key] = {k: num(r["ref_" + k]) for k in KEYS}
        refs[key]["cpu_s"] = float(r["ref_cpu_s"])
        refs[key]["quasi_static_mismatch"] = None  # not kept for the references
        if r["variant"] == "default":
            defaults[key] = {k: num(r[k]) for k in KEYS}
    return refs, defaults


def stored_seed(stored, preset, seed):
    """Whether the stored study (--stored-references) gives this seed's reference: it ran its
    default there, which this binary must reproduce."""
    return bool(stored) and (preset, seed) in stored[1]


def against_default(out_dir, all_cases, m):
    """Each setting minus the default on the same specimen: needs no reference, so it can use
    every seed that ran. A setting that changes nothing numerically but the bits (safety0.5001)
    gives the spread that chaos alone puts into these differences."""
    per_seed = []
    lines = ["", "Against the default on the same specimen (setting − default, mean ± sd over "
             "the seeds; steps: the mean ratio of the steps the results report):", "",
             "| preset | setting | seeds | steps | Δpeak φds | Δend φds | Δpeak ψ | ΔθR |",
             "|" + "---|" * 8]
    for preset in PRESETS:
        for variant in VARIANTS:
            if variant == "default":
                continue
            diffs, steps = {k: [] for k in KEYS}, []
            for c in all_cases:
                if c["preset"] != preset or c["variant"] != variant:
                    continue
                base = f"pair-{preset}-s{c['seed']}-default"
                mine, ref = m.get(c["name"]), m.get(base)
                if mine is None or ref is None or "steps" not in ref:
                    continue
                if porosity(out_dir, c["name"]) != porosity(out_dir, base):
                    raise SystemExit(f"{c['name']}: not the default's specimen")
                steps.append(mine["steps"] / ref["steps"])
                row = {"preset": preset, "variant": variant, "seed": c["seed"],
                       "steps": mine["steps"], "default_steps": ref["steps"],
                       "cpu_s": mine["cpu_s"], "default_cpu_s": ref["cpu_s"]}
                for k in KEYS:
                    row[k], row["default_" + k] = mine[k], ref[k]
                    if mine[k] is not None and ref[k] is not None:
                        diffs[k].append(mine[k] - ref[k])
                per_seed.append(row)
            if len(steps) < 2:
                continue
            cells = []
            for k in KEYS:
                if not diffs[k]:
                    cells.append("–")
                    continue
                mean, sd = mean_sd(diffs[k])
                cells.append(f"{mean:+.2f} ± {sd:.2f}")
            lines.append(f"| {preset} | {variant} | {len(steps)} | "
                         f"{sum(steps) / len(steps):.2f}× | " + " | ".join(cells) + " |")
    if per_seed:
        with open(os.path.join(out_dir, "paired_vs_default.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(per_seed[0]))
            w.writeheader()
            w.writerows(per_seed)
    return lines


def report(out_dir, all_cases, stored=None):
    m = {c["name"]: metrics(out_dir, c["name"]) for c in all_cases}
    if stored:
        refs, defaults = stored
        for c in all_cases:
            mine = m.get(c["name"])
            if c["variant"] != "default" or mine is None:
                continue
            key = (c["preset"], c["seed"])
            if not stored_seed(stored, *key):
                # A seed the stored study did not run: its own reference if it was run
                # (--run-missing-references), which must shear the default's specimen, else
                # compared with the default only.
                ref_name = f"pair-{c['preset']}-s{c['seed']}-reference"
                if m.get(ref_name) and porosity(out_dir, ref_name) != porosity(out_dir, c["name"]):
                    raise SystemExit(f"{ref_name}: not the default's specimen")
                continue
            if any(mine[k] != defaults[key][k] for k in KEYS):
                raise SystemExit(f"{c['name']}: {[mine[k] for k in KEYS]} differs from the stored "
                                 f"default {[defaults[key][k] for k in KEYS]}: this binary does "
                                 "not shear the stored references' specimens as theirs did")
            m[f"pair-{c['preset']}-s{c['seed']}-reference"] = refs[key]
    rows, lines, summary = [], [], []
    lines.append("| preset | setting | seeds | Δpeak φds (mean ± sd) | Δend φds | Δpeak ψ | ΔθR | "
                 "within limits (abs. mean + t se, 95 %) | CPU s (median) |")
    lines.append("|" + "---|" * 9)
    for preset in PRESETS:
        for variant in list(VARIANTS) + ["reference"]:
            diffs = {k: [] for k in KEYS}
            cpu, stored_cpu = [], []
            for c in all_cases:
                if c["preset"] != preset or c["variant"] != variant:
                    continue
                ref_name = f"pair-{preset}-s{c['seed']}-reference"
                ref = m.get(ref_name)
                mine = m.get(c["name"])
                if mine is None:
                    continue
                # A pair must shear one specimen: the consolidated porosity, bit for bit (a
                # stored reference: the default's, which reproduced the stored default).
                same = f"pair-{preset}-s{c['seed']}-default" if stored else ref_name
                if ref is not None and variant != "reference" and \
                        porosity(out_dir, c["name"]) != porosity(out_dir, same):
                    raise SystemExit(f"{c['name']}: not the reference's specimen")
                # Where the reference's figures come from: a stored study (its CPU s from that
                # study's machine) or a run in OUT.
                ref_source = "stored" if stored_seed(stored, preset, c["seed"]) else "run"
                if variant != "reference" or ref_source == "run":
                    cpu.append(mine["cpu_s"])
                else:
                    stored_cpu.append(mine["cpu_s"])
                if ref is None:
                    continue
                row = {"preset": preset, "variant": variant, "seed": c["seed"],
                       "cpu_s": mine["cpu_s"], "ref_cpu_s": ref["cpu_s"], "ref_source": ref_source,
                       "quasi_static_mismatch": mine["quasi_static_mismatch"]}
                for k in KEYS:
                    row[k] = mine[k]
                    row["ref_" + k] = ref[k]
                    if mine[k] is not None and ref[k] is not None:
                        diffs[k].append(mine[k] - ref[k])
                        row["err_" + k] = mine[k] - ref[k]
                rows.append(row)
            n = len(diffs[KEYS[0]])
            # The reference row's CPU: of the references run here if there are any, else of the
            # stored ones; never a median over two machines.
            cpu = cpu or stored_cpu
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
                summary.append({"preset": preset, "variant": variant, "cpu_s": cpu_med,
                                "norm_mean": 0.0, "norm_bound": 0.0, "norm_peak": 0.0})
                continue
            if n == 0:
                continue

            cells, verdict = [], []
            norm_mean = norm_bound = norm_peak = 0.0
            for k in KEYS:
                xs = diffs[k]
                if not xs:
                    cells.append("–")
                    continue
                mean, sd = mean_sd(xs)
                cells.append(f"{mean:+.2f} ± {sd:.2f}")
                if k in LIMITS and len(xs) > 1:
                    # Within the limit with 95 % confidence: |mean| + t standard errors, t the
                    # two-sided 95 % Student quantile for len(xs) - 1 degrees of freedom.
                    bound = abs(mean) + student_t95(len(xs) - 1) * sd / math.sqrt(len(xs))
                    norm_mean = max(norm_mean, abs(mean) / LIMITS[k])
                    if k != "end_phi_ds_deg":
                        norm_peak = max(norm_peak, abs(mean) / LIMITS[k])
                    norm_bound = max(norm_bound, bound / LIMITS[k])
                    verdict.append(f"{'yes' if bound <= LIMITS[k] else 'NO'} "
                                   f"({bound:.2f}/{LIMITS[k]:g})")
            lines.append(f"| {preset} | {variant} | {n} | " + " | ".join(cells) + " | " +
                         ", ".join(verdict) + f" | {cpu_med:.0f} |")
            summary.append({"preset": preset, "variant": variant, "cpu_s": cpu_med,
                            "norm_mean": norm_mean, "norm_bound": norm_bound,
                            "norm_peak": norm_peak})
    lines.append("")
    lines.append("Δ = setting − reference on the same specimen (seed); the reference shears it "
                 "at I = 1e-4, shear safety %g, records every 0.025 mm. The verdict column "
                 % REFERENCE_SHEAR["numerics.shear_time_step_safety"] +
                 "gives |mean| + t standard errors (95 %, Student t, n - 1 degrees of freedom) "
                 "against the limit, for peak φds, end φds and "
                 "peak ψ in that order. The reference row gives its values' mean and their "
                 "standard deviation over the seeds (the specimen scatter).")
    if stored:
        lines.append("")
        lines.append("The references are stored figures (--stored-references): their CPU s were "
                     "measured on the machine of that study and compare with the other rows only "
                     "if this run's machine is the same. Every default reproduced its stored "
                     "figures bit for bit." + (
                         " The references of seeds the stored study lacks are runs in OUT "
                         "(--run-missing-references), and the reference row's CPU s is theirs "
                         "alone." if any(
                             c["variant"] == "reference" and
                             not stored_seed(stored, c["preset"], c["seed"]) and m.get(c["name"])
                             for c in all_cases) else ""))
    if rows:
        with open(os.path.join(out_dir, "paired.csv"), "w", newline="") as f:
            fields = sorted({k for r in rows for k in r})
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            for r in rows:
                w.writerow(r)
    # Pareto front per preset over (CPU, the estimated normalised error |mean| / limit). Not
    # over the 95 % bound: with a few seeds the bound is set by how far the trajectories part
    # (chaos, the same for every setting), and would rank settings by that noise.
    for r in summary:
        r["pareto"] = not any(o is not r and o["preset"] == r["preset"] and
                              o["cpu_s"] <= r["cpu_s"] and o["norm_mean"] <= r["norm_mean"] and
                              (o["cpu_s"] < r["cpu_s"] or o["norm_mean"] < r["norm_mean"])
                              for o in summary)
    def front(key):
        return [r for r in summary if not any(
            o is not r and o["preset"] == r["preset"] and o["cpu_s"] <= r["cpu_s"] and
            o[key] <= r[key] and (o["cpu_s"] < r["cpu_s"] or o[key] < r[key]) for o in summary)]

    lines.append("")
    lines.append("Pareto front (CPU against |mean| / limit, the largest over the three limited "
                 "quantities): " + "; ".join(
        f"{r['preset']} {r['variant']}" for r in summary if r["pareto"]) + ".")
    lines.append("The same over peak φds and peak ψ only (the end φds left out where its paired "
                 "spread is larger than the differences between settings): " + "; ".join(
        f"{r['preset']} {r['variant']} ({r['norm_peak']:.2f})" for r in front("norm_peak")) + ".")
    lines += against_default(out_dir, all_cases, m)
    open(os.path.join(out_dir, "paired.md"), "w").write("\n".join(lines) + "\n")
    if summary:
        svg(os.path.join(out_dir, "paired.svg"), summary)
    print("\n".join(lines))


def svg(path, summary):
    """Normalised paired error against CPU time, log-x, one panel per preset: a bar from
    |mean| to |mean| + t se (95 %), Pareto points ringed, the limit dashed."""
    W, H, M = 720, 300, 55
    presets = sorted({r["preset"] for r in summary})
    pw = (W - M * (len(presets) + 1)) / len(presets)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           'font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>']
    for n, preset in enumerate(presets):
        rs = [r for r in summary if r["preset"] == preset]
        x0 = M + n * (pw + M)
        ymax = max(2.0, max(r["norm_bound"] for r in rs) * 1.15)
        tmin, tmax = min(r["cpu_s"] for r in rs) / 1.6, max(r["cpu_s"] for r in rs) * 1.6
        X, Y = panel(out, x0, pw, H, M, tmin, tmax, ymax,
                     f"preset {preset}, paired (44 x 28 mm)")
        front = sorted((r for r in rs if r["pareto"]), key=lambda r: r["cpu_s"])
        if len(front) > 1:
            pts = " ".join(f"{X(r['cpu_s']):.1f},{Y(r['norm_mean']):.1f}" for r in front)
            out.append(f'<polyline points="{pts}" fill="none" stroke="#000"/>')
        for r in rs:
            cx = X(r["cpu_s"])
            color = "#d62728" if r["variant"] == "default" else "#1f77b4"
            out.append(f'<line x1="{cx:.1f}" x2="{cx:.1f}" y1="{Y(r["norm_mean"]):.1f}" '
                       f'y2="{Y(r["norm_bound"]):.1f}" stroke="{color}" stroke-width="2"/>')
            out.append(f'<circle cx="{cx:.1f}" cy="{Y(r["norm_mean"]):.1f}" r="4" '
                       f'fill="{color}"/>')
            if r["pareto"]:
                out.append(f'<circle cx="{cx:.1f}" cy="{Y(r["norm_mean"]):.1f}" r="7" '
                           'fill="none" stroke="#000"/>')
            out.append(f'<text x="{cx + 7:.1f}" y="{Y(r["norm_bound"]) - 6:.1f}">'
                       f'{r["variant"]}</text>')
        out.append(f'<text x="{x0 + pw / 2}" y="{H - M + 30}" text-anchor="middle">CPU time '
                   'of the run (s, log)</text>')
    out.append(f'<text x="14" y="{H / 2}" transform="rotate(-90 14 {H / 2})" '
               'text-anchor="middle">paired error / limit (dot |mean|, bar to + t se)</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    global PRESETS
    a = argparse.ArgumentParser()
    a.add_argument("binary")
    a.add_argument("out")
    a.add_argument("--seeds", type=int, default=5)
    a.add_argument("--extend", type=int, default=0,
                   help="run seeds up to this for --extend-presets/--extend-variants only")
    a.add_argument("--extend-presets", default="D")
    a.add_argument("--extend-variants", default="default")
    a.add_argument("--jobs", type=int, default=2)
    a.add_argument("--variants", default="",
                   help="comma-separated subset of the settings (the default always runs)")
    a.add_argument("--stored-references", default="",
                   help="an earlier paired.csv whose reference figures are used instead of runs")
    a.add_argument("--run-missing-references", type=int, default=0, metavar="N",
                   help="with --stored-references: run the references of seeds <= N it lacks")
    a.add_argument("--presets", default=",".join(PRESETS),
                   help="comma-separated subset of D,I")
    a.add_argument("--report-only", action="store_true")
    o = a.parse_args()
    PRESETS = tuple(p for p in o.presets.split(",") if p)
    if o.run_missing_references and not o.stored_references:
        a.error("--run-missing-references needs --stored-references (without it every reference "
                "runs)")
    os.makedirs(o.out, exist_ok=True)
    variants = {v for v in o.variants.split(",") if v}
    if variants:
        variants.add("default")
    all_cases = cases(o.out, o.seeds, o.extend, o.extend_presets.split(","),
                      [v for v in o.extend_variants.split(",") if v], variants)
    stored = stored_references(o.stored_references) if o.stored_references else None
    if not o.report_only:
        def stored_or_skipped(c):
            return bool(stored) and c["variant"] == "reference" and (
                stored_seed(stored, c["preset"], c["seed"]) or c["seed"] > o.run_missing_references)
        to_run = [c for c in all_cases if not stored_or_skipped(c)]
        with ThreadPoolExecutor(o.jobs) as pool:
            list(pool.map(lambda c: run_case(o.binary, o.out, c), to_run))
    report(o.out, all_cases, stored)


if __name__ == "__main__":
    sys.exit(main())
