#!/usr/bin/env python3
"""Paired shift of the eleven-preset table between two builds (docs/CALIBRATION.md).

    bench/presets_shift.py BEFORE.md AFTER.md SEEDS.md

Each file holds a table as bench/presets.sh writes it (OUT/presets.md; any text around it is
skipped): BEFORE and AFTER one row per preset (the same seed), SEEDS several seeds of some presets.
For peak phi_ds, critical (end) phi_ds and peak psi it prints the mean difference AFTER - BEFORE
with its standard error, the standard deviation of the differences, and what two independent
draws of one preset would give: sqrt(2) x the seed scatter pooled over the presets of SEEDS. A
changed engine runs another trajectory, so single draws differ by about that much even when
nothing shifts; the mean tells whether something did. Standard library only.
"""
import math
import statistics
import sys

QUANTITIES = (("peak phi_ds", "peak phi_ds"), ("end phi_ds", "critical phi_ds"),
              ("peak psi", "peak psi"))


def rows(path):
    """The table's rows as dicts keyed by its header."""
    header, out = None, []
    with open(path, encoding="utf-8") as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not line.startswith("|"):
                if out:
                    break
                header = None
                continue
            if header is None:
                header = cells
            elif not set(line) <= set("|-: \n"):
                out.append(dict(zip(header, cells)))
    return out


def pooled_sd(seed_rows, column):
    groups = {}
    for r in seed_rows:
        groups.setdefault(r["preset"], []).append(float(r[column]))
    groups = [v for v in groups.values() if len(v) > 1]
    dof = sum(len(v) - 1 for v in groups)
    return math.sqrt(sum(statistics.variance(v) * (len(v) - 1) for v in groups) / dof), dof


def main(before, after, seeds):
    b = {r["preset"]: r for r in rows(before)}
    a = {r["preset"]: r for r in rows(after)}
    s = rows(seeds)
    common = sorted(set(a) & set(b))
    print(f"{len(common)} pairs: {', '.join(common)}")
    print("| quantity | mean difference ± se | sd of the differences | √2 × seed sd |")
    print("|---|---|---|---|")
    for name, column in QUANTITIES:
        d = [float(a[p][column]) - float(b[p][column]) for p in common]
        sd = statistics.stdev(d)
        seed_sd, dof = pooled_sd(s, column)
        print(f"| {name} | {statistics.mean(d):+.2f} ± {sd / math.sqrt(len(d)):.2f}° | {sd:.2f}° "
              f"| {math.sqrt(2) * seed_sd:.2f}° (seed sd {seed_sd:.2f}°, {dof} dof) |")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
