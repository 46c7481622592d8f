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


def value(params, name):
    v = params.get(name)
    return v.get("value") if isinstance(v, dict) else v


def main(out):
    rows = []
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


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else sys.exit("usage: presets_table.py OUT"))
