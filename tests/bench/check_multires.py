#!/usr/bin/env python3
"""Checks a bench/multires.py output folder for complete, finite, consistent
results (shape and streaming invariants, never a speed):
  check_multires.py OUT_DIR MODELS VIEWS
Every model x view x store has figures, a hole-free frame and a final frame
with no hole; in the hierarchy's runs no frame after the first hole-free one
has a hole; a far view costs the hierarchy fewer bytes than the single level;
frames.csv, views.csv and one plot per model exist."""
import csv
import json
import math
import os
import sys

out, models, views = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


run = json.load(open(os.path.join(out, "run.json")))
check(len(run["models"]) == models, f"{models} models")
check(len(run["views"]) == models * views * 2, f"{models * views * 2} runs (model x view x store)")
for v in run["views"]:
    name = f"{v['model']}, {v['view']}, {v['store']}"
    r = v["figures"]
    numbers = [x for x in r.values() if isinstance(x, (int, float)) and not isinstance(x, bool)]
    check(all(math.isfinite(x) for x in numbers), f"{name}: every figure finite")
    check(r["whole_bytes"] is not None and r["whole_bytes"] <= r["bytes_received"], f"{name}: a hole-free frame")
    check(r["final_interior_hole_pixels"] == 0, f"{name}: the final frame has no hole")
    check(0 < r["near_bytes"] <= r["bytes_received"], f"{name}: bytes to within 1 dB within the view's bytes")
frames = list(csv.DictReader(open(os.path.join(out, "frames.csv"))))
runs = {}
for f in frames:
    runs.setdefault((f["model"], f["view"], f["store"]), []).append(f)
check(len(runs) == models * views * 2, "frames.csv holds every run")
for (model, view, store), fs in runs.items():
    if store != "hierarchy":
        continue
    holes = [int(f["interior_hole_pixels"]) for f in fs]
    first = next((k for k, f in enumerate(fs) if holes[k] == 0 and int(f["dps"]) > 0), None)
    check(first is not None and all(h == 0 for h in holes[first:]),
          f"{model}, {view}: no hole after the first hole-free frame")
far = {(v["model"], v["store"]): v["figures"]["bytes_received"] for v in run["views"] if v["view"].startswith("far")}
far_cut = {v["model"]: v["figures"]["cut_dps"] for v in run["views"]
           if v["view"].startswith("far") and v["store"] == "hierarchy"}
for m in run["models"]:
    h, s = far[(m["model"], "hierarchy")], far[(m["model"], "single")]
    if far_cut[m["model"]] >= m["finest_dps"]:
        # A far view that needs the whole finest level (the 2-level grid-24 teapot's root is
        # too coarse even 60 px tall) streams the same DPs both ways: nothing to compare
        # but the two node tables.
        print(f"skip {m['model']}: the far view's cut is the whole finest level")
    else:
        check(h < s, f"{m['model']}: the far view costs the hierarchy fewer bytes ({h} < {s})")
    png = os.path.join(out, f"psnr_bytes_{m['model']}.png")
    check(os.path.isfile(png) and os.path.getsize(png) > 1000, f"{m['model']}: the plot")
check(os.path.isfile(os.path.join(out, "views.csv")), "views.csv")
print(f"{len(failures)} failed")
sys.exit(1 if failures else 0)
