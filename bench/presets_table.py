#!/usr/bin/env python3
"""The preset table of bench/presets.sh: one row per run directory OUT/P-sS/result.json, written
to OUT/presets.md (as docs/CALIBRATION.md shows it) and OUT/presets.csv, and printed."""
import csv
import json
import pathlib
import sys

# (column, parameter, format): the figures the calibration is judged by (docs/CALIBRATION.md).
COLUMNS = [
    ("porosity", "porosity", "{:.3f}"),
    ("Dr %", "relative_density", "{:.0f}"),
    ("Z", "coordination_number", "{:.2f}"),
    ("psi6", "order_psi6", "{:.2f}"),
    ("peak phi_ds", "peak_phi_ds_deg", "{:.1f}"),
    ("at mm", "peak_displacement_mm", "{:.2f}"),
    ("critical phi_ds", "critical_phi_ds_deg", "{:.1f}"),
    ("source", "critical_source", "{}"),
    ("peak psi", "peak_psi_deg", "{:.1f}"),
    ("window phi_ps", "window_peak_phi_ps_deg", "{:.1f}"),
    ("theta_C", "theta_C_deg", "{:.1f}"),
    ("theta_R", "theta_R_deg", "{:.1f}"),
    ("band angle", "band_angle_deg", "{:.1f}"),
    ("band d50", "band_thickness_d50", "{:.1f}"),
    ("wall s", "wall_time_s", "{:.0f}"),
]


# The paper's Table 1 relative densities (%), MODEL.md §2.3: the order the presets' Dr should keep.
TABLE1_DR = {"A": 112, "B": 118, "C": 82, "D": 89, "E": 80, "F": 96, "G": 65, "H": 87, "I": 53,
             "J": 46, "K": 46}


def ranks(values):
    """Ranks 1..n, ties sharing their mean rank (as Spearman's rho needs)."""
    order = sorted(range(len(values)), key=lambda k: values[k])
    r = [0.0] * len(values)
    k = 0
    while k < len(order):
        j = k
        while j + 1 < len(order) and values[order[j + 1]] == values[order[k]]:
            j += 1
        for m in range(k, j + 1):
            r[order[m]] = (k + j) / 2 + 1
        k = j + 1
    return r


def spearman(x, y):
    rx, ry = ranks(x), ranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    cov = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    vx = sum((a - mx) ** 2 for a in rx)
    vy = sum((b - my) ** 2 for b in ry)
    return cov / (vx * vy) ** 0.5


def value(params, name):
    v = params.get(name)
    return v.get("value") if isinstance(v, dict) else v


def main(out):
    rows, raw_dr = [], {}
    for result in sorted(pathlib.Path(out).glob("*-s*/result.json")):
        doc = json.loads(result.read_text())
        spec, params = doc.get("spec", {}), doc.get("parameters", {})
        preset, seed = result.parent.name.rsplit("-s", 1)
        row = {
            "preset": preset,
            "seed": seed,
            "mu_p": spec.get("specimen", {}).get("consolidation_friction"),
            "sigma_n kPa": spec.get("test", {}).get("normal_stress_kPa"),
        }
        for col, name, fmt in COLUMNS:
            v = value(params, name)
            row[col] = "–" if v is None else (fmt.format(v) if not isinstance(v, bool) else str(v))
        rows.append(row)
        if seed == "1" and value(params, "relative_density") is not None:
            raw_dr[preset] = value(params, "relative_density")
    if not rows:
        sys.exit(f"no results under {out}")
    header = list(rows[0].keys())
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(r[h]) for h in header) + " |" for r in rows]
    table = "\n".join(lines) + "\n"
    pathlib.Path(out, "presets.md").write_text(table)
    with open(pathlib.Path(out, "presets.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        w.writerows(rows)
    print(table, end="")
    # Rank correlation of the seed-1 presets' Dr with Table 1's (all eleven needed).
    dr = raw_dr
    if set(dr) >= set(TABLE1_DR):
        names = sorted(TABLE1_DR)
        rho = spearman([dr[n] for n in names], [TABLE1_DR[n] for n in names])
        line = f"Spearman rank correlation of Dr (seed 1) with Table 1: {rho:.3f}\n"
        print(line, end="")
        with open(pathlib.Path(out, "presets.md"), "a") as f:
            f.write("\n" + line)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else sys.exit("usage: presets_table.py OUT"))
