#!/usr/bin/env python3
"""Multiresolution streaming benchmark: a hierarchy store against a
single-level store of the same DPs (its finest level, `dpbench
--single-level`), streamed by dpserve to a headless dpview through an
emulated link, for four views of each model.

  bench/multires.py [--bin build/bin] [--out DIR] [--cache DIR] [--smoke]
                    [NAME=HIERARCHY.dps ...]
  bench/multires.py --local [--single SINGLE.dps] NAME=HIERARCHY.dps ...

The link: the benchmark re-runs itself in a network namespace of its own
(`unshare -n`), whose loopback carries the kernel's token bucket (`tc ...
tbf rate 10mbit burst 32kbit latency 400ms`, one per direction, on the
forwarder's port only, MTU 1500), and a forwarder there
(tests/bench/delay_forwarder.py) delays each direction by half the round
trip. Where no namespace can be made (not root), it falls back to
`dpserve --rate` with no added delay and says so in run.json.

Per model and view, for the hierarchy and the single level: every
`--progress-dir` frame is compared (dpcompare --margin 2) with the
`--shading reference` render of the same camera: PSNR against bytes, and the
first frame with no hole inside the reference silhouette. Writes frames.csv,
views.csv, run.json, summary.md and one PSNR-against-bytes plot per model
(gnuplot) into --out. --smoke builds two tiny hierarchies itself (seconds).
Nothing here asserts a speed: the seconds are one run's, on a loaded machine.

--local streams nothing: per view, the hierarchy's local cut at --sse 1
(`dpview --store`, what a finished stream draws: the streamed cut equals
the local cut) and the full-detail picture (--single's store, else the
hierarchy at --sse 0.001: every node in view at its finest) against the
reference render, and the cut's bytes. Prints one JSON line a view; minutes
where the streamed run takes an hour.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
FORWARDER = os.path.join(REPO, "tests", "bench", "delay_forwarder.py")
# Per store kind: dpserve's port and the forwarder's (the link's) inside the
# private namespace, so fixed ports cannot collide with anything. dpserve
# serves a model by its header's name, so each kind has a server of its own.
PORTS = {"hierarchy": (7301, 7300), "single": (7311, 7310)}
LINK_PORTS = [link for _, link in PORTS.values()]

# (label, dpinfo --select arguments, width, height); the smoke run divides the sizes by 5.
VIEWS = [
    ("three-quarter 800x600", ["--select", "three-quarter"], 800, 600),
    ("three-quarter 1920x1080", ["--select", "three-quarter"], 1920, 1080),
    ("front@0.2 800x600", ["--select", "front", "--select-distance", "0.2"], 800, 600),
    ("far 60 px 800x600", ["--select", "three-quarter", "--select-height-px", "60"], 800, 600),
]
SMOKE_MODELS = [("teapot", 24), ("geomdl_surface01", 30)]
SMOKE_VIEWS = [VIEWS[0], VIEWS[3]]  # a whole-model view and the far one


def log(msg):
    print(f"multires: {msg}", file=sys.stderr, flush=True)


def run(cmd, **kw):
    """Runs cmd, failing loudly (its stderr) on a non-zero exit; returns its stdout."""
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"multires: {' '.join(cmd)} exited {r.returncode}:\n{r.stderr[-3000:]}")
    return r.stdout


def run_json(cmd):
    return json.loads(run(cmd))


# ---- the emulated link ----------------------------------------------------

def link_setup(rate_mbit):
    """Inside the namespace: loopback up at MTU 1500, a token bucket per
    direction on the LINK_PORTS' traffic (htb only sorts packets into classes;
    the tbf leaves shape), everything else unshaped."""
    tc = [
        "ip link set lo up",
        "ip link set lo mtu 1500",
        "tc qdisc add dev lo root handle 1: htb default 3",
    ]
    tc += [f"tc class add dev lo parent 1: classid 1:{c} htb rate 10gbit quantum 60000" for c in (1, 2, 3)]
    tc += [f"tc qdisc add dev lo parent 1:{c} handle {c}0: tbf rate {rate_mbit}mbit burst 32kbit latency 400ms"
           for c in (1, 2)]
    for port in LINK_PORTS:
        tc += [f"tc filter add dev lo parent 1: protocol ip prio 1 u32 match ip sport {port} 0xffff flowid 1:1",
               f"tc filter add dev lo parent 1: protocol ip prio 1 u32 match ip dport {port} 0xffff flowid 1:2"]
    for c in tc:
        run(c.split())


def wait_for(path, what, proc, seconds=60):
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        if os.path.exists(path) and open(path).read().strip():
            return open(path).read()
        if proc.poll() is not None:
            sys.exit(f"multires: {what} exited {proc.returncode} before it was ready")
        time.sleep(0.1)
    sys.exit(f"multires: {what} not ready within {seconds} s")


class Link:
    """dpserve on the served folder and, with a namespace, the delaying
    forwarder in front of it; .port is what clients connect to."""

    def __init__(self, args, kind, root, work, namespace):
        self.procs = []
        serve_log = open(os.path.join(work, f"dpserve-{kind}.log"), "w")
        ready = os.path.join(work, f"dpserve-{kind}.ready")
        cmd = [os.path.join(args.bin, "dpserve"), "--root", root, "--bind", "127.0.0.1", "--idle-timeout", "600",
               "--port", str(PORTS[kind][0] if namespace else 0)]
        if not namespace:
            cmd += ["--rate", str(args.rate_mbit * 1e6 / 8)]
        server = subprocess.Popen(cmd, stdout=open(ready, "w"), stderr=serve_log)
        self.procs.append(server)
        line = wait_for(ready, "dpserve", server)
        server_port = int(line.strip().rsplit(":", 1)[1])
        self.port = server_port
        if namespace:
            fw_ready = os.path.join(work, f"forwarder-{kind}.ready")
            fw = subprocess.Popen([sys.executable, FORWARDER, "--listen", str(PORTS[kind][1]), "--to", str(server_port),
                                   "--delay-ms", str(args.rtt_ms / 2), "--ready", fw_ready],
                                  stderr=open(os.path.join(work, f"forwarder-{kind}.log"), "w"))
            self.procs.append(fw)
            self.port = int(wait_for(fw_ready, "delay_forwarder", fw).strip())

    def close(self):
        for p in reversed(self.procs):
            p.terminate()
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


# ---- stores, cameras, pictures --------------------------------------------

def smoke_stores(args):
    stores = []
    for name, grid in SMOKE_MODELS:
        path = os.path.join(args.cache, f"{name}-g{grid}-h.dps")
        if not os.path.exists(path):
            run([os.path.join(args.bin, "dpbuild"), name, "--grid", str(grid), "--levels", "0", "-o", path, "-q"])
        stores.append((name, path))
    return stores


def single_level_store(args, name, hierarchy):
    """The finest level as a single-level store, in the cache, made once per hierarchy file."""
    path = os.path.join(args.cache, f"{name}-single-{os.path.basename(hierarchy)}")
    if not os.path.exists(path) or os.path.getmtime(path) < os.path.getmtime(hierarchy):
        log(f"{name}: writing the finest level of {hierarchy} as one level")
        run([os.path.join(args.bin, "dpbench"), "--single-level", hierarchy, "-o", path])
    return path


def view_camera(args, store, select, width, height):
    """dpinfo --select's cut and camera for the view (the hierarchy's figures)."""
    j = run_json([os.path.join(args.bin, "dpinfo"), store, "--json", *select, "--select-width", str(width),
                  "--select-height", str(height)])
    return j["selection"]


def camera_args(sel, width, height):
    vec = lambda v: ",".join(repr(float(x)) for x in v)
    return ["--size", f"{width}x{height}", "--eye", vec(sel["eye"]), "--target", vec(sel["target"]),
            "--up", vec(sel["up"]), "--fov", repr(float(sel["fov_y_degrees"]))]


def render(args, store, cam, out, shading="dp"):
    run([os.path.join(args.bin, "dpview"), "--store", store, "--headless", *cam, "--shading", shading, "--out", out])


def compare(args, test, reference):
    return run_json([os.path.join(args.bin, "dpcompare"), test, reference, "--margin", "2", "--json"])


# ---- one streamed run -----------------------------------------------------

def stream(args, link, model, cam, work, reference, budget):
    """Streams `model` through the link; per frame: seconds, bytes, DPs, and
    the picture against the reference (PSNR, holes inside its silhouette)."""
    progress = os.path.join(work, "progress")
    shutil.rmtree(progress, ignore_errors=True)
    stats = os.path.join(work, "stats.json")
    run([os.path.join(args.bin, "dpview"), "--connect", f"127.0.0.1:{link.port}", "--model", model, "--headless",
         *cam, "--progress-dir", progress, "--stats", stats, "--out", os.path.join(work, "final.png"),
         "--timeout", "900",
         # dpview takes a memory budget or a node count a frame, not both: a budget run draws what came.
         *(["--memory-mb", str(args.memory_mb)] if budget else ["--chunks-per-frame", str(args.chunks_per_frame)])])
    s = json.load(open(stats))
    # Bytes a frame needed: the payloads of the nodes it was drawn from (--chunks-per-frame more a
    # frame, in the order they came) and every other byte of the session (Welcome, ModelInfo, framing), counted
    # from the start. Not the bytes received by the time it was drawn: a frame here takes longer
    # to draw (llvmpipe, shared cores) than its node takes to arrive.
    overhead = s["bytes_received"] - s["stream_frames"][-1]["bytes_held"]
    rate = args.rate_mbit * 1e6 / 8
    frames = []
    for k, f in enumerate(s["stream_frames"]):
        png = os.path.join(progress, f"frame_{k:04d}.png")
        c = compare(args, png, reference)
        frames.append({"frame": k, "bytes": f["bytes_held"] + overhead, "chunks": f["chunks"],
                       # On the link alone (computed): the ModelInfo as measured, the View's round trip, the payloads.
                       "link_seconds": s["seconds_to_model_info"] + args.rtt_ms / 1000 + f["bytes_held"] / rate,
                       "seconds_drawn": f["seconds"], "bytes_received": f["bytes_received"], "dps": f["dps"],
                       "worst_error_pixels": f["worst_error_pixels"], "psnr_foreground": c["psnr_foreground"],
                       "psnr_interior": c["psnr_interior"], "interior_hole_pixels": c["interior_hole_pixels"]})
    return s, frames


def holes_after_whole(frames):
    """After the first hole-free frame: how many frames had a hole inside the
    reference silhouette, the most hole pixels of one, and the first frame
    from which every frame is hole-free (None: the last one has a hole)."""
    first = next((k for k, f in enumerate(frames) if f["interior_hole_pixels"] == 0 and f["dps"] > 0), None)
    after = frames[first:] if first is not None else []
    holed = [f for f in after if f["interior_hole_pixels"] > 0]
    last_holed = max((k for k, f in enumerate(frames) if f["interior_hole_pixels"] > 0), default=-1)
    stays = frames[last_holed + 1] if last_holed + 1 < len(frames) else None
    return {"frames_holed_after_whole": len(holed),
            "max_hole_pixels_after_whole": max((f["interior_hole_pixels"] for f in holed), default=0),
            "hole_free_from_bytes": stays and stays["bytes"]}


def summarise(s, frames, full_cmp, store_bytes):
    """The table's figures for one run (None where a frame never met the test)."""
    final = frames[-1]
    whole = next((f for f in frames if f["interior_hole_pixels"] == 0 and f["dps"] > 0), None)
    near = next((f for f in frames if f["psnr_foreground"] >= final["psnr_foreground"] - 1.0), None)
    total = s["bytes_received"]
    return {
        "bytes_received": total,
        "fraction_of_store": total / store_bytes,
        "frames": len(frames),
        "whole_bytes": whole and whole["bytes"],
        "whole_link_seconds": whole and whole["link_seconds"],
        "seconds_to_model_info": s["seconds_to_model_info"],
        "client_startup_seconds": s["seconds_to_first_view"] - s["seconds_to_model_info"],
        "whole_dps": whole and whole["dps"],
        "near_bytes": near["bytes"],
        "near_fraction": near["bytes"] / total,
        "final_psnr_reference": final["psnr_foreground"],
        "final_psnr_interior": final["psnr_interior"],
        "final_psnr_full": full_cmp["psnr_foreground"],
        "final_identical_to_full": full_cmp["psnr_foreground"] > 140,  # dpcompare's floor on mse 0
        "final_interior_hole_pixels": final["interior_hole_pixels"],
        **holes_after_whole(frames),
        "cut_dps": s.get("cut_dps", s["model_dps"]),
        "cut_nodes": s.get("cut_nodes", s["model_chunks"]),
        "worst_error_pixels": s.get("worst_error_pixels"),
        "memory_held_max_bytes": s.get("memory_held_max_bytes"),
        "memory_budget_bytes": s.get("memory_budget_bytes"),
        "sse_pixels": s.get("sse_pixels"),
        "seconds_to_complete": s["seconds_to_complete"],
    }


def bench_view(args, links, name, stores, view, work):
    label, select, width, height = view
    if args.smoke:
        width, height = width // 5, height // 5
    os.makedirs(work, exist_ok=True)
    sel = view_camera(args, stores["hierarchy"], select, width, height)
    cam = camera_args(sel, width, height)
    render(args, stores["hierarchy"], cam, os.path.join(work, "reference.png"), "reference")
    render(args, stores["single"], cam, os.path.join(work, "full.png"))
    rows, frames_out = {}, []
    for kind in ("hierarchy", "single"):
        run_dir = os.path.join(work, kind)
        os.makedirs(run_dir, exist_ok=True)
        log(f"{name}, {label}: streaming the {kind} store")
        s, frames = stream(args, links[kind], name, cam, run_dir, os.path.join(work, "reference.png"),
                           kind == "hierarchy" and args.memory_mb > 0)
        full_cmp = compare(args, os.path.join(run_dir, "final.png"), os.path.join(work, "full.png"))
        rows[kind] = summarise(s, frames, full_cmp, stores[kind + "_bytes"])
        frames_out += [{"model": name, "view": label, "store": kind, **f} for f in frames]
    # dpinfo selects at 1 px; under a memory budget the client chose a coarser threshold, its cut's bytes unknown here.
    rows["hierarchy"]["cut_bytes"] = sel["cut_bytes"] if args.memory_mb == 0 else None
    rows["hierarchy"]["select_cut_dps"] = sel["cut_dps"]
    rows["single"]["cut_bytes"] = stores["single_payload_bytes"]
    full = compare(args, os.path.join(work, "full.png"), os.path.join(work, "reference.png"))
    for r in rows.values():
        r["full_psnr_reference"] = full["psnr_foreground"]
    return rows, frames_out


# ---- output ---------------------------------------------------------------

def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def plot(out, name, frames):
    """PSNR (foreground, against reference) against KiB received, one curve per view and store."""
    blocks, titles = [], []
    for label, *_ in VIEWS:
        for kind in ("hierarchy", "single"):
            pts = [f for f in frames if f["model"] == name and f["view"] == label and f["store"] == kind and f["dps"] > 0]
            if not pts:
                continue
            blocks.append("\n".join(f"{f['bytes'] / 1024:.3f},{f['psnr_foreground']:.4f}" for f in pts))
            titles.append((label, kind))
    gp = os.path.join(out, f"psnr_bytes_{name}.gp")
    png = f"psnr_bytes_{name}.png"
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
    with open(gp, "w") as f:
        f.write("set terminal pngcairo size 1100,500 noenhanced\nset datafile separator ','\nset grid\nset key outside right\n")
        f.write(f"set output '{png}'\nset logscale x\nset xlabel 'KiB received'\nset ylabel 'PSNR vs reference, dB'\n")
        f.write(f"set title '{name}: PSNR against bytes received (solid: hierarchy, dashed: single level)'\n")
        for i, block in enumerate(blocks):
            f.write(f"$d{i} << EOD\n{block}\nEOD\n")
        plots = []
        for i, (label, kind) in enumerate(titles):
            colour = colours[[v[0] for v in VIEWS].index(label)]
            dash = 1 if kind == "hierarchy" else 2
            plots.append(f"$d{i} using 1:2 with linespoints lw 2 pt 7 ps 0.5 dt {dash} lc rgb '{colour}' "
                         f"title '{label}, {kind}'")
        f.write("plot " + ", \\\n     ".join(plots) + "\n")
    run(["gnuplot", os.path.basename(gp)], cwd=out)


def fmt(v, spec=",", none="-"):
    return none if v is None else format(v, spec)


def view_table(views):
    hdr = ("| model | view | store | bytes received | of store | first hole-free frame: bytes | s (link) | "
           "DPs | frames with holes after it (most pixels) | hole-free from bytes | bytes to within 1 dB | of view's bytes | final PSNR vs reference | "
           "full-detail render vs reference | final vs full-detail | cut DPs | cut bytes |")
    lines = [hdr, "|" + "---|" * (hdr.count("|") - 1)]
    for v in views:
        r = v["figures"]
        full = "identical" if r["final_identical_to_full"] else f"{r['final_psnr_full']:.2f}"
        lines.append(
            f"| {v['model']} | {v['view']} | {v['store']} | {fmt(r['bytes_received'])} | "
            f"{100 * r['fraction_of_store']:.2f}% | {fmt(r['whole_bytes'])} | {fmt(r['whole_link_seconds'], '.2f')} | "
            f"{fmt(r['whole_dps'])} | {r['frames_holed_after_whole']} ({r['max_hole_pixels_after_whole']}) | "
            f"{fmt(r['hole_free_from_bytes'])} | {fmt(r['near_bytes'])} | "
            f"{100 * r['near_fraction']:.1f}% | {r['final_psnr_reference']:.2f} | {r['full_psnr_reference']:.2f} | "
            f"{full} | {fmt(r['cut_dps'])} | {fmt(r['cut_bytes'])} |")
    return lines


def goal_lines(models, views):
    """The issue's goals, per model, from the hierarchy's figures."""
    lines = ["| model | figure | measured | required | goal |", "|---|---|---|---|---|"]
    for m in models:
        name = m["model"]
        h = {v["view"]: v["figures"] for v in views if v["model"] == name and v["store"] == "hierarchy"}
        if len(h) < len(VIEWS):
            continue  # the smoke run's two views
        for label in ("three-quarter 800x600", "three-quarter 1920x1080"):
            r = h[label]
            lines.append(f"| {name} | first whole-model hole-free frame, {label} | {fmt(r['whole_bytes'])} bytes "
                         f"({r['whole_bytes'] / 1024:.1f} KiB), {fmt(r['whole_link_seconds'], '.2f')} s on the link "
                         f"(ModelInfo measured at {r['seconds_to_model_info']:.2f} s) | <= 256 KiB, <= 1 s | <= 64 KiB, <= 0.25 s |")
        lines.append(f"| {name} | bytes to within 1 dB of the final picture | " +
                     ", ".join(f"{label}: {100 * r['near_fraction']:.1f}%" for label, r in h.items()) +
                     " | <= 40% | <= 25% |")
        r = h["three-quarter 800x600"]
        lines.append(f"| {name} | final cut bytes, three-quarter 800x600 | {fmt(r['cut_bytes'])} = "
                     f"{100 * r['cut_bytes'] / m['hierarchy_bytes']:.1f}% of the store | <= 25% | <= 10% |")
        r = h["far 60 px 800x600"]
        lines.append(f"| {name} | far view (60 px) bytes | {fmt(r['bytes_received'])} = "
                     f"{100 * r['fraction_of_store']:.2f}% of the store | <= 2% | <= 0.5% |")
        lines.append(f"| {name} | final picture vs the full-detail store's, PSNR vs reference | " +
                     ", ".join(f"{label}: {r['final_psnr_reference'] - r['full_psnr_reference']:+.2f} dB"
                               for label, r in h.items()) + " | within 0.5 dB | equal or better |")
        lines.append(f"| {name} | store size, hierarchy / single level | {m['ratio']:.3f} ({fmt(m['hierarchy_bytes'])} / "
                     f"{fmt(m['single_bytes'])}); against the finest level's own bytes "
                     f"{m['hierarchy_bytes'] / m['levels'][-1]['bytes']:.3f} | <= 1.4x | <= 1.25x |")
    return lines


def summary_md(out, meta, views):
    lines = [f"Link: {meta['link']}.", "", "Command: `" + meta["command"] + "`", ""]
    for m in meta["models"]:
        lines.append(f"- {m['model']}: {m['hierarchy']}, {len(m['levels'])} levels, {fmt(m['finest_dps'])} DPs at the "
                     f"finest; {fmt(m['hierarchy_bytes'])} bytes, the single level {fmt(m['single_bytes'])}")
    lines += [""] + view_table(views) + ["", "Goals (the hierarchy's figures):", ""] + goal_lines(meta["models"], views)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


# ---- main -----------------------------------------------------------------

def bench_model(args, serve_root, name, hierarchy):
    single = single_level_store(args, name, hierarchy)
    for kind, path in (("hierarchy", hierarchy), ("single", single)):
        dst = os.path.join(serve_root, kind, f"{name}.dps")
        if os.path.lexists(dst):
            os.remove(dst)
        os.symlink(os.path.abspath(path), dst)
    hi = run_json([os.path.join(args.bin, "dpinfo"), hierarchy, "--json"])
    si = run_json([os.path.join(args.bin, "dpinfo"), single, "--json"])
    stores = {"hierarchy": hierarchy, "single": single, "hierarchy_bytes": hi["file_bytes"],
              "single_bytes": si["file_bytes"], "single_payload_bytes": si["levels"][0]["bytes"]}
    info = {"model": name, "hierarchy": hierarchy, "hierarchy_bytes": hi["file_bytes"], "single_bytes": si["file_bytes"],
            "ratio": hi["file_bytes"] / si["file_bytes"], "finest_dps": si["dps"], "levels": hi["levels"]}
    return stores, info


def inside(args):
    namespace = not args.no_namespace
    if namespace:
        link_setup(args.rate_mbit)
    os.makedirs(args.out, exist_ok=True)
    os.makedirs(args.cache, exist_ok=True)
    stores_arg = [s.split("=", 1) for s in args.stores] if args.stores else smoke_stores(args)
    work = tempfile.mkdtemp(prefix="multires.")
    serve_root = os.path.join(work, "serve")
    for kind in PORTS:
        os.makedirs(os.path.join(serve_root, kind))
    models, prepared = [], []
    for name, path in stores_arg:
        stores, info = bench_model(args, serve_root, name, path)
        models.append(info)
        prepared.append((name, stores))
    links = {}
    views, frames = [], []
    try:
        for kind in PORTS:
            links[kind] = Link(args, kind, os.path.join(serve_root, kind), work, namespace)
        for name, stores in prepared:
            for view in [v for k, v in enumerate(SMOKE_VIEWS if args.smoke else VIEWS) if k in args.views]:
                rows, fr = bench_view(args, links, name, stores, view, os.path.join(work, name, view[0].replace(" ", "_")))
                frames += fr
                for kind, r in rows.items():
                    views.append({"model": name, "view": view[0], "store": kind, "figures": r})
    finally:
        for link in links.values():
            link.close()
    command = [os.path.relpath(os.path.abspath(sys.argv[0]), REPO)] + [a for a in sys.argv[1:] if a != "--in-namespace"]
    meta = {"command": " ".join(command), "smoke": args.smoke, "models": models,
            "chunks_per_frame": args.chunks_per_frame, "memory_mb": args.memory_mb,
            "link": (f"{args.rate_mbit} Mbit/s token bucket per direction (tc tbf, burst 32kbit, latency 400ms, "
                     f"MTU 1500) and {args.rtt_ms:g} ms round trip (delay_forwarder.py), in a network namespace"
                     if namespace else f"dpserve --rate {args.rate_mbit * 1e6 / 8:.0f} B/s, no added delay "
                                       "(no network namespace could be made)"),
            "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    json.dump({**meta, "views": views}, open(os.path.join(args.out, "run.json"), "w"), indent=1)
    write_csv(os.path.join(args.out, "frames.csv"), frames)
    write_csv(os.path.join(args.out, "views.csv"),
              [{"model": v["model"], "view": v["view"], "store": v["store"], **v["figures"]} for v in views])
    for name, _ in prepared:
        plot(args.out, name, frames)
    summary_md(args.out, meta, views)
    if args.keep:
        log(f"frames kept in {work}")
    else:
        shutil.rmtree(work)
    log(f"done: {args.out}/summary.md")


def report(out):
    """summary.md and plots again from a run's files (figures added since are derived from frames.csv)."""
    meta = json.load(open(os.path.join(out, "run.json")))
    frames = list(csv.DictReader(open(os.path.join(out, "frames.csv"))))
    for f in frames:
        for k, v in f.items():
            if k not in ("model", "view", "store"):
                f[k] = float(v) if "." in v or "e" in v else int(v)
    for v in meta["views"]:
        mine = [f for f in frames if (f["model"], f["view"], f["store"]) == (v["model"], v["view"], v["store"])]
        v["figures"].update(holes_after_whole(mine))
    json.dump(meta, open(os.path.join(out, "run.json"), "w"), indent=1)
    write_csv(os.path.join(out, "views.csv"),
              [{"model": v["model"], "view": v["view"], "store": v["store"], **v["figures"]} for v in meta["views"]])
    for m in meta["models"]:
        plot(out, m["model"], frames)
    summary_md(out, meta, meta["views"])


def local(args):
    """--local: the final cut's picture against full detail, per view, without streaming."""
    for name, store in (x.split("=", 1) for x in args.stores):
        store_bytes = run_json([os.path.join(args.bin, "dpinfo"), store, "--json"])["file_bytes"]
        work = tempfile.mkdtemp(prefix="multires-local.")
        for i in args.views:
            label, select, w, h = VIEWS[i]
            sel = view_camera(args, store, select, w, h)
            cam = camera_args(sel, w, h)
            pics = {k: os.path.join(work, f"{i}-{k}.png") for k in ("reference", "cut", "full")}
            render(args, store, cam, pics["reference"], "reference")
            run([os.path.join(args.bin, "dpview"), "--store", store, "--headless", *cam, "--sse", "1", "--out", pics["cut"]])
            full = ["--store", args.single] if args.single else ["--store", store, "--sse", "0.001"]
            run([os.path.join(args.bin, "dpview"), *full, "--headless", *cam, "--out", pics["full"]])
            cut, fullc = compare(args, pics["cut"], pics["reference"]), compare(args, pics["full"], pics["reference"])
            print(json.dumps({"model": name, "view": label, "cut_dps": sel["cut_dps"], "cut_bytes": sel["cut_bytes"],
                              "cut_of_store": sel["cut_bytes"] / store_bytes, "fetch_bytes": sel["fetch_bytes"],
                              "fetch_of_store": sel["fetch_fraction_of_store"],
                              "cut_psnr": cut["psnr_foreground"], "full_psnr": fullc["psnr_foreground"],
                              "cut_vs_full_db": cut["psnr_foreground"] - fullc["psnr_foreground"],
                              "cut_holes": cut["hole_pixels"], "full_detail": "single" if args.single else "sse 0.001"}),
                  flush=True)
        if not args.keep:
            shutil.rmtree(work)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("stores", nargs="*", help="NAME=HIERARCHY.dps (default with --smoke: two tiny ones, built)")
    p.add_argument("--bin", default=os.path.join(REPO, "build", "bin"))
    p.add_argument("--out", default=os.path.join(REPO, "bench", "results", "multires"))
    p.add_argument("--cache", default=os.path.join(REPO, "build", "multires-cache"))
    p.add_argument("--rate-mbit", type=float, default=10.0)
    p.add_argument("--rtt-ms", type=float, default=50.0)
    p.add_argument("--chunks-per-frame", type=int, default=1,
                   help="nodes added a frame (dpview --chunks-per-frame): 1 draws a frame per node")
    p.add_argument("--memory-mb", type=float, default=0,
                   help="the hierarchy's client holds at most this many MiB (dpview --memory-mb; 0: no budget)")
    p.add_argument("--views", type=lambda t: [int(x) for x in t.split(",")], default=list(range(len(VIEWS))),
                   help="indices of the views to run, e.g. 0,3 (default all)")
    p.add_argument("--smoke", action="store_true", help="tiny stores and viewports (a few seconds a run)")
    p.add_argument("--no-namespace", action="store_true", help="dpserve --rate, no delay (also the fallback)")
    p.add_argument("--keep", action="store_true", help="keep the frames (the work folder is printed)")
    p.add_argument("--report", action="store_true",
                   help="rewrite summary.md and the plots of --out from its run.json and frames.csv")
    p.add_argument("--local", action="store_true",
                   help="no stream: each view's local cut and full-detail picture against the reference (JSON lines)")
    p.add_argument("--single", help="with --local: the full-detail store (default: the hierarchy at --sse 0.001)")
    p.add_argument("--in-namespace", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if not args.stores and not args.smoke and not args.report:
        p.error("give NAME=HIERARCHY.dps stores, or --smoke")
    for s in args.stores:
        if "=" not in s or not os.path.isfile(s.split("=", 1)[1]):
            p.error(f"'{s}' is not NAME=EXISTING_STORE.dps")
    args.bin, args.out, args.cache = (os.path.abspath(x) for x in (args.bin, args.out, args.cache))
    if args.report:
        return report(args.out)
    if args.local:
        return local(args)
    if args.in_namespace or args.no_namespace:
        return inside(args)
    # A network namespace of our own (root, or user namespaces): the whole run happens inside it.
    probe = subprocess.run(["unshare", "-n", "tc", "qdisc", "show"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    if probe.returncode != 0:
        log("no network namespace (unshare -n failed): falling back to dpserve --rate, no added delay")
        args.no_namespace = True
        return inside(args)
    cmd = ["unshare", "-n", sys.executable, os.path.abspath(__file__), "--in-namespace"] + sys.argv[1:]
    sys.exit(subprocess.run(cmd).returncode)


if __name__ == "__main__":
    main()
