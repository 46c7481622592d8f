#!/usr/bin/env python3
"""Paired shift of the eleven-preset table between two builds (docs/CALIBRATION.md).

    bench/presets_shift.py --before F [F ...] --after F [F ...]

Each file holds tables as bench/presets.sh writes them (OUT/presets.md; any text around them is
skipped, and a file may hold several): BEFORE the runs of one build, AFTER of the other. Rows
pair by (preset, seed); a run without a partner counts in the seed scatter only. For the
porosity, peak phi_ds, critical (end) phi_ds and peak psi it prints the mean difference
AFTER - BEFORE with its standard error (over the pairs; the pairs of one preset are independent
specimens, so each counts), the standard deviation of the differences, and the seed scatter: the
sd between seeds of one preset on one build, pooled over every preset and build with more than
one seed. A changed engine runs another trajectory, so single draws differ by about sqrt(2) x
that sd even when nothing shifts; the mean tells whether something did, and the bound of
docs/BENCHMARKS.md is that it stays below the seed scatter. Standard library only.
"""
import argparse
import math
import statistics

# (name, column, unit, decimals): the specimen, then the strength the calibration is judged by.
QUANTITIES = (("porosity", "porosity", "", 4), ("peak phi_ds", "peak phi_ds", "°", 2),
              ("end phi_ds", "critical phi_ds", "°", 2), ("peak psi", "peak psi", "°", 2))


def rows(path):
    """Every table row of the file as a dict keyed by its table's header."""
    header, out = None, []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("|"):
                header = None
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if header is None:
                header = cells
            elif not set(line) <= set("|-: \n") and "preset" in header:
                out.append(dict(zip(header, cells)))
    return out


def table(paths):
    """(preset, seed) -> row over the files; a later file's row replaces an earlier one's."""
    return {(r["preset"], r["seed"]): r for p in paths for r in rows(p)}


def pooled_sd(groups, column):
    """Within-group sd pooled over the groups with more than one value, and its dof."""
    values = [[float(r[column]) for r in g] for g in groups if len(g) > 1]
    dof = sum(len(v) - 1 for v in values)
    if dof == 0:
        return float("nan"), 0
    return math.sqrt(sum(statistics.variance(v) * (len(v) - 1) for v in values) / dof), dof


def by_preset(t):
    groups = {}
    for (preset, _), r in sorted(t.items()):
        groups.setdefault(preset, []).append(r)
    return list(groups.values())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", nargs="+", required=True)
    ap.add_argument("--after", nargs="+", required=True)
    args = ap.parse_args()
    b, a = table(args.before), table(args.after)
    common = sorted(set(a) & set(b))
    # Seed groups: each build's runs of one preset (BEFORE and AFTER are different engines).
    groups = by_preset(b) + by_preset(a)
    print(f"{len(common)} pairs: {', '.join(f'{p}-s{s}' for p, s in common)}")
    print("| quantity | mean difference ± se | sd of the differences | seed sd (dof) "
          "| √2 × seed sd |")
    print("|---|---|---|---|---|")
    for name, column, u, n in QUANTITIES:
        d = [float(a[k][column]) - float(b[k][column]) for k in common]
        sd = statistics.stdev(d)
        seed_sd, dof = pooled_sd(groups, column)
        print(f"| {name} | {statistics.mean(d):+.{n}f} ± {sd / math.sqrt(len(d)):.{n}f}{u} "
              f"| {sd:.{n}f}{u} | {seed_sd:.{n}f}{u} ({dof}) | {math.sqrt(2) * seed_sd:.{n}f}{u} |")


if __name__ == "__main__":
    main()
