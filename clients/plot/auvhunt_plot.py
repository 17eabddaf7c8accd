#!/usr/bin/python3
"""Plot auvhunt trajectories (paper Fig. 10 style) and training curves (paper Fig. 9 style).

Runs with Debian's /usr/bin/python3 (matplotlib >= 3.6, numpy); nothing else is needed.

  auvhunt_plot.py trajectory run.json --out run.png [--title T]
  auvhunt_plot.py training s4ac.csv sac.jsonl --labels S4AC SAC --out fig9.png
  auvhunt_plot.py sweep sweep.csv --out delay-sweep.png

Frame (docs/model.md#world-and-obstacles): x east, y north, z depth *down*; the 3D view draws
depth downwards.
Exit status: 0 on success, 1 for bad input (one-line message on stderr), 2 for bad usage.
"""

import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

PROG = "auvhunt_plot"
TRAJECTORY_FORMAT = "auvhunt.trajectory.v1"
DEFAULT_VOLUME = ((0.0, 0.0, 0.0), (500.0, 500.0, 200.0))  # docs/model.md#world-and-obstacles
DEFAULT_CAPTURE_RADIUS_M = 40.0  # docs/model.md#capture-rule-and-termination
HUNTER_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#17becf", "#8c564b",
                  "#e377c2", "#bcbd22", "#7f7f7f", "#393b79", "#637939", "#8c6d31"]
EVADER_COLOUR = "#d62728"
OBSTACLE_FACE, OBSTACLE_EDGE = "#9a9a9a", "#4d4d4d"
RUN_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]
TRAINING_KEYS = ("episode", "reward_per_step", "steps")  # "outcome" is optional
SWEEP_KEYS = ("slot", "delay", "seed", "success")  # success in percent


class PlotError(Exception):
    """Bad input: reported as one line on stderr, exit status 1."""


# ----------------------------------------------------------------------------- input checks
def _require(obj, key, where=None):
    prefix = f"{where}: " if where else ""
    if not isinstance(obj, dict):
        raise PlotError(f"{prefix}expected a JSON object")
    if key not in obj:
        raise PlotError(f"{prefix}missing key '{key}'")
    return obj[key]


def _vector(value, where, n=3):
    """First n entries of a JSON list as finite floats."""
    if not isinstance(value, (list, tuple)) or len(value) < n:
        raise PlotError(f"{where}: expected a list of at least {n} numbers")
    out = []
    for i, v in enumerate(value[:n]):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise PlotError(f"{where}[{i}]: expected a finite number, got {json.dumps(v)}")
        out.append(float(v))
    return out


def _list(obj, key, where):
    value = obj.get(key, [])
    if not isinstance(value, list):
        raise PlotError(f"{where}.{key}: expected a list")
    return value


def _read_text(path):
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise PlotError(f"cannot read '{path}': {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise PlotError(f"{path}: not a UTF-8 text file") from None


def _output_format(out):
    ext = os.path.splitext(out)[1].lower().lstrip(".")
    supported = plt.figure().canvas.get_supported_filetypes()
    plt.close("all")
    if ext not in supported:
        raise PlotError(f"--out {out}: unsupported extension '.{ext}' "
                        f"(use .png, .svg or .pdf)")
    parent = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(parent):
        raise PlotError(f"--out {out}: directory '{parent}' does not exist")
    return ext


def _save(fig, out, dpi):
    try:
        fig.savefig(out, dpi=dpi)
    except OSError as e:
        raise PlotError(f"cannot write '{out}': {e.strerror or e}") from None
    finally:
        plt.close(fig)


# ----------------------------------------------------------------------------- trajectory
def parse_layout(layout):
    """Volume, hunter starts, evader start/goal and obstacle boxes from a layout (docs/layouts.md).

    Unknown keys (current, capture, max_steps, ...) are ignored; only the capture radius is read.
    Obstacles come back as (lo, hi) 3D corner pairs; a rect spans the full depth of the volume.
    """
    if not isinstance(layout, dict):
        raise PlotError("layout: expected a JSON object")
    lo, hi = DEFAULT_VOLUME
    if "volume" in layout:
        lo = _vector(_require(layout["volume"], "min", "layout.volume"), "layout.volume.min")
        hi = _vector(_require(layout["volume"], "max", "layout.volume"), "layout.volume.max")
    hunters = []
    for i, h in enumerate(_list(layout, "hunters", "layout")):
        where = f"layout.hunters[{i}]"
        hunters.append(_vector(_require(h, "pos", where) if isinstance(h, dict) else h, where))
    evader = layout.get("evader", {})
    if not isinstance(evader, dict):
        raise PlotError("layout.evader: expected a JSON object")
    start = _vector(evader["start"], "layout.evader.start") if "start" in evader else None
    goal = _vector(evader["goal"], "layout.evader.goal") if "goal" in evader else None
    obstacles = []
    for i, ob in enumerate(_list(layout, "obstacles", "layout")):
        where = f"layout.obstacles[{i}]"
        if isinstance(ob, dict) and "rect" in ob:
            x, y, diag, theta = _vector(ob["rect"], where + ".rect", 4)
            length = diag / math.sqrt(1.0 + theta * theta)
            half = (length / 2.0, theta * length / 2.0)
            obstacles.append(([x - half[0], y - half[1], lo[2]], [x + half[0], y + half[1], hi[2]]))
        elif isinstance(ob, dict) and "box" in ob:
            box = ob["box"]
            obstacles.append((_vector(_require(box, "min", where + ".box"), where + ".box.min"),
                              _vector(_require(box, "max", where + ".box"), where + ".box.max")))
        else:
            raise PlotError(f"{where}: expected {{\"rect\": [X, Y, H, Θ]}} or {{\"box\": ...}}")
    radius = DEFAULT_CAPTURE_RADIUS_M
    capture = layout.get("capture")
    if isinstance(capture, dict) and isinstance(capture.get("radius_m"), (int, float)):
        radius = float(capture["radius_m"])
    return {"name": layout.get("name"), "volume": (lo, hi), "hunters": hunters, "start": start,
            "goal": goal, "obstacles": obstacles, "capture_radius": radius}


def load_trajectory(path):
    """Reads an auvhunt.trajectory.v1 file; raises PlotError naming the file and the bad field."""
    text = _read_text(path)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise PlotError(f"{path}: bad JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    try:
        return parse_trajectory(doc)
    except PlotError as e:
        raise PlotError(f"{path}: {e}") from None


def parse_trajectory(doc):
    """The parsed JSON document of a trajectory file -> arrays for plotting; unknown keys ignored."""
    fmt = _require(doc, "format")
    if fmt != TRAJECTORY_FORMAT:
        raise PlotError(f"format is {json.dumps(fmt)}, expected \"{TRAJECTORY_FORMAT}\"")
    layout = parse_layout(_require(doc, "layout"))
    frames = _require(doc, "frames")
    if not isinstance(frames, list) or not frames:
        raise PlotError("frames: expected a non-empty list")
    hunters, evader, headings = [], [], []
    for k, fr in enumerate(frames):
        where = f"frames[{k}]"
        rows = _require(fr, "hunters", where)
        if not isinstance(rows, list) or not rows:
            raise PlotError(f"{where}.hunters: expected a non-empty list of rows")
        if hunters and len(rows) != len(hunters[0]):
            raise PlotError(f"{where}.hunters: {len(rows)} rows, frames[0] has {len(hunters[0])}")
        hunters.append([_vector(r, f"{where}.hunters[{i}]") for i, r in enumerate(rows)])
        headings.append([float(r[3]) if len(r) > 3 and isinstance(r[3], (int, float)) else None
                         for r in rows])
        evader.append(_vector(_require(fr, "evader", where), where + ".evader"))
    end = _vector(doc["end_point"], "end_point") if "end_point" in doc else evader[-1]
    return {"scenario": doc.get("scenario", layout["name"] or "?"), "seed": doc.get("seed", "?"),
            "outcome": doc.get("outcome", "?"), "steps": doc.get("steps", len(frames) - 1),
            "layout": layout, "hunters": np.asarray(hunters),  # (frames, N, 3)
            "evader": np.asarray(evader), "last_heading": headings[-1], "end": np.asarray(end),
            "moving": _moving_obstacles(doc, frames)}


def _moving_obstacles(doc, frames):
    """{obstacle index: (frames, 6) boxes} for the obstacles a trajectory says move."""
    indices = doc.get("moving_obstacles", [])
    if not isinstance(indices, list) or not indices:
        return {}
    boxes = {i: [] for i in indices}
    for k, fr in enumerate(frames):
        rows = fr.get("moving_boxes")
        if not isinstance(rows, list) or len(rows) != len(indices):
            raise PlotError(f"frames[{k}].moving_boxes: expected {len(indices)} boxes")
        for i, row in zip(indices, rows):
            boxes[i].append(_vector(row, f"frames[{k}].moving_boxes", 6))
    return {i: np.asarray(b) for i, b in boxes.items()}


def hunter_label(i):
    return chr(ord("A") + i) if i < 26 else f"H{i + 1}"


def _box_faces(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    c = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    idx = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 3, 7, 4)]
    return [[c[i] for i in face] for face in idx]


def _draw_top(ax, tr):
    lay = tr["layout"]
    (x0, y0, _), (x1, y1, _) = lay["volume"]
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.4, ec="black", zorder=1))
    for i, (lo, hi) in enumerate(lay["obstacles"]):
        ax.add_patch(Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fc=OBSTACLE_FACE,
                               ec=OBSTACLE_EDGE, lw=0.8, zorder=2))
        if i in tr.get("moving", {}):
            # A moving obstacle: drawn where it starts, its centre's track
            # dotted and its box at the last frame dashed.
            track = tr["moving"][i]
            ax.plot((track[:, 0] + track[:, 3]) / 2, (track[:, 1] + track[:, 4]) / 2, ":",
                    color=OBSTACLE_EDGE, lw=1.2, zorder=3)
            last = track[-1]
            ax.add_patch(Rectangle((last[0], last[1]), last[3] - last[0], last[4] - last[1],
                                   fill=False, ec=OBSTACLE_EDGE, lw=1.0, ls="--", zorder=3))
        ax.text((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, f"W{i + 1}", ha="center", va="center",
                fontsize=7, color="white", fontweight="bold", zorder=3)
    for i in range(tr["hunters"].shape[1]):
        path, colour = tr["hunters"][:, i, :], HUNTER_COLOURS[i % len(HUNTER_COLOURS)]
        ax.plot(path[:, 0], path[:, 1], color=colour, lw=1.6, zorder=4)
        ax.plot(*path[0, :2], "o", ms=7, mfc=colour, mec="black", mew=0.8, zorder=6)
        ax.annotate(hunter_label(i), path[0, :2], xytext=(5, 5), textcoords="offset points",
                    fontsize=9, fontweight="bold", color=colour, zorder=7)
        psi = tr["last_heading"][i]
        marker = (3, 0, math.degrees(psi) - 90.0) if psi is not None else "^"
        ax.plot(*path[-1, :2], marker=marker, ms=7, mfc=colour, mec="black", mew=0.6, zorder=6)
    ev = tr["evader"]
    ax.plot(ev[:, 0], ev[:, 1], color=EVADER_COLOUR, lw=2.0, ls=(0, (5, 2)), zorder=5)
    ax.plot(*ev[0, :2], "s", ms=8, mfc=EVADER_COLOUR, mec="black", mew=0.8, zorder=6)
    goal = lay["goal"]
    if goal is not None:
        d = np.asarray(goal[:2]) - ev[0, :2]
        if np.linalg.norm(d) > 1e-9:
            tip = ev[0, :2] + d / np.linalg.norm(d) * 0.14 * max(x1 - x0, y1 - y0)
            ax.annotate("", xy=tip, xytext=ev[0, :2], zorder=6,
                        arrowprops=dict(arrowstyle="-|>", color="black", lw=1.2))
        ax.plot(goal[0], goal[1], "X", ms=9, mfc="black", mec="white", zorder=6, clip_on=False)
        ax.annotate("T (goal)", goal[:2], xytext=(7, 2), textcoords="offset points", fontsize=8,
                    va="bottom", annotation_clip=False)
    end = tr["end"]
    if tr["outcome"] == "capture":
        ax.add_patch(Circle(end[:2], lay["capture_radius"], fill=False, ls="--", lw=0.9,
                            ec="black", alpha=0.7, zorder=5))
    ax.plot(end[0], end[1], "*", ms=17, mfc="gold", mec="black", mew=0.9, zorder=8)
    pts = np.vstack([tr["hunters"].reshape(-1, 3)[:, :2], ev[:, :2], [[x0, y0], [x1, y1]]])
    if goal is not None:
        pts = np.vstack([pts, [goal[:2]]])
    pad = 0.04 * max(np.ptp(pts[:, 0]), np.ptp(pts[:, 1]))
    ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
    ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.grid(True, lw=0.4, alpha=0.5)


def _draw_3d(ax, tr):
    lay = tr["layout"]
    lo, hi = lay["volume"]
    faces = [f for box in lay["obstacles"] for f in _box_faces(*box)]
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolor=OBSTACLE_FACE, alpha=0.22,
                                             edgecolor=OBSTACLE_EDGE, linewidth=0.4))
    for i in range(tr["hunters"].shape[1]):
        path, colour = tr["hunters"][:, i, :], HUNTER_COLOURS[i % len(HUNTER_COLOURS)]
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color=colour, lw=1.6)
        ax.scatter(*path[0], s=40, c=colour, edgecolors="black", linewidths=0.7, depthshade=False)
        ax.text(*path[0], " " + hunter_label(i), color=colour, fontsize=8, fontweight="bold")
    ev = tr["evader"]
    ax.plot(ev[:, 0], ev[:, 1], ev[:, 2], color=EVADER_COLOUR, lw=2.0, ls=(0, (5, 2)))
    ax.scatter(*ev[0], s=50, marker="s", c=EVADER_COLOUR, edgecolors="black", depthshade=False)
    if lay["goal"] is not None:
        d = np.asarray(lay["goal"]) - ev[0]
        if np.linalg.norm(d) > 1e-9:
            d = d / np.linalg.norm(d) * 0.14 * max(hi[0] - lo[0], hi[1] - lo[1])
            ax.quiver(*ev[0], *d, color="black", lw=1.2, arrow_length_ratio=0.3)
    end = tr["end"]
    ax.scatter(*end, s=220, marker="*", c="gold", edgecolors="black", linewidths=0.9,
               depthshade=False)
    pts = np.vstack([tr["hunters"].reshape(-1, 3), ev, [lo, hi]])
    ax.set_xlim(pts[:, 0].min(), pts[:, 0].max())
    ax.set_ylim(pts[:, 1].min(), pts[:, 1].max())
    ax.set_zlim(pts[:, 2].max(), pts[:, 2].min())  # depth grows downwards
    ax.set_box_aspect(np.ptp(pts, axis=0), zoom=1.1)
    ax.set_xlabel("x (east) [m]", labelpad=6)
    ax.set_ylabel("y (north) [m]", labelpad=6)
    ax.set_zlabel("depth z [m]", labelpad=4)
    ax.tick_params(labelsize=8)
    ax.view_init(elev=26, azim=-60)


def plot_trajectory(tr, out, title=None, dpi=150):
    fig = plt.figure(figsize=(15.5, 7.2))
    ax_top = fig.add_axes([0.05, 0.14, 0.40, 0.71])
    ax_3d = fig.add_axes([0.44, 0.05, 0.54, 0.82], projection="3d")
    _draw_top(ax_top, tr)
    _draw_3d(ax_3d, tr)
    fig.text(0.25, 0.865, "(a) Top view (XOY)", ha="center", fontsize=11)
    fig.text(0.71, 0.865, "(b) 3D view (depth drawn downwards)", ha="center", fontsize=11)
    n = tr["hunters"].shape[1]
    handles = [Line2D([], [], color=HUNTER_COLOURS[i % len(HUNTER_COLOURS)], lw=1.8, marker="o",
                      mec="black", label=f"hunter {hunter_label(i)}") for i in range(n)]
    end_label = "capture point" if tr["outcome"] == "capture" else f"end point ({tr['outcome']})"
    handles += [
        Line2D([], [], color=EVADER_COLOUR, lw=2.0, ls=(0, (5, 2)), marker="s", mec="black",
               label="evader"),
        Line2D([], [], color="black", lw=1.2, marker=">", ms=6, label="evader goal direction"),
        Line2D([], [], ls="", marker="*", ms=14, mfc="gold", mec="black", label=end_label),
        Line2D([], [], ls="", marker="^", ms=7, mfc="white", mec="black", label="final heading"),
        Patch(fc=OBSTACLE_FACE, ec=OBSTACLE_EDGE, label="obstacle"),
    ]
    fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.045, 0.005),
               ncol=min(len(handles), 6), fontsize=9, frameon=False,
               handlelength=2.4, columnspacing=1.4)
    steps = tr["steps"]
    info = (f"scenario {tr['scenario']} · seed {tr['seed']} · outcome {tr['outcome']} · "
            f"{steps} steps")
    fig.suptitle(f"{title}\n{info}" if title else info, fontsize=13, y=0.985 if title else 0.955)
    _save(fig, out, dpi)


# ----------------------------------------------------------------------------- training
def _number(value, where):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise PlotError(f"{where}: not a number: {json.dumps(value)}") from None
    if not math.isfinite(x):
        raise PlotError(f"{where}: not a finite number: {value}")
    return x


def _json_lines(path, text):
    """(line number, object) for every non-empty line of a JSONL text."""
    rows = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as e:
            raise PlotError(f"{path}:{n}: bad JSON at column {e.colno}: {e.msg}") from None
        if not isinstance(obj, dict):
            raise PlotError(f"{path}:{n}: expected a JSON object")
        rows.append((n, obj))
    return rows


def load_training(path):
    """Reads a CSV (with header) or JSONL training log; returns sorted columns as arrays."""
    text = _read_text(path)
    ext = os.path.splitext(path)[1].lower()
    is_jsonl = ext in (".jsonl", ".ndjson", ".json") or (
        ext != ".csv" and text.lstrip().startswith("{"))
    rows = []  # (line number, dict)
    if is_jsonl:
        rows = _json_lines(path, text)
    else:
        reader = csv.DictReader(text.splitlines())
        header = [h.strip() for h in (reader.fieldnames or [])]
        reader.fieldnames = header
        for key in TRAINING_KEYS:
            if key not in header:
                raise PlotError(f"{path}: missing column '{key}' (header: {', '.join(header)})")
        rows = [(n, r) for n, r in enumerate(reader, 2) if any((v or "").strip() for v in
                                                                 r.values() if isinstance(v, str))]
    if not rows:
        raise PlotError(f"{path}: no episodes")
    cols = {k: [] for k in TRAINING_KEYS}
    outcomes = []
    levels = []  # the curriculum's level of each episode (metrics.csv's last column), if any
    for n, r in rows:
        if r.get("level") not in (None, ""):
            levels.append(_number(r["level"], f"{path}:{n}: level"))
        for key in TRAINING_KEYS:
            if key not in r or r[key] is None:
                raise PlotError(f"{path}:{n}: missing key '{key}'")
            cols[key].append(_number(r[key], f"{path}:{n}: {key}"))
        outcomes.append(str(r["outcome"]).strip() if r.get("outcome") is not None else None)
    order = np.argsort(np.asarray(cols["episode"]), kind="stable")
    has_outcome = any(o for o in outcomes)
    has_level = len(levels) == len(rows)
    return {"episode": np.asarray(cols["episode"])[order],
            "reward_per_step": np.asarray(cols["reward_per_step"])[order],
            "steps": np.asarray(cols["steps"])[order],
            "capture": (np.asarray([o == "capture" for o in outcomes])[order]
                        if has_outcome else None),
            # A capture under the episode's own (curriculum) rule: "capture" or "level_capture".
            "level_success": (np.asarray([o in ("capture", "level_capture") for o in outcomes])[order]
                              if has_outcome and has_level else None),
            "level": np.asarray(levels)[order] if has_level else None}


def moving_average(values, window):
    """Trailing mean over `window` episodes (over fewer at the start)."""
    c = np.cumsum(np.insert(np.asarray(values, dtype=float), 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(idx - window, 0)
    return (c[idx] - c[lo]) / (idx - lo)


RUG_BAND = 0.035  # height of one row of capture ticks, in axes fractions


def _rug(ax, run_captures):
    """Reserves a strip at the bottom of the axes and ticks each run's captured episodes in it."""
    if not run_captures:
        return
    lo, hi = ax.get_ylim()
    frac = len(run_captures) * RUG_BAND + 0.015
    new_lo = lo - (hi - lo) * frac / (1.0 - frac)
    ticks = [t for t in ax.get_yticks() if lo <= t <= hi]
    ax.set_ylim(new_lo, hi)
    ax.set_yticks(ticks)  # no value ticks inside the strip
    for k, (episodes, colour) in enumerate(run_captures):
        ax.vlines(episodes, k * RUG_BAND + 0.004, (k + 1) * RUG_BAND - 0.004,
                  transform=ax.get_xaxis_transform(), color=colour, lw=0.6)
    ax.axhline(lo, color="0.55", lw=0.6)
    ax.text(-0.008, len(run_captures) * RUG_BAND / 2, "captures", transform=ax.transAxes,
            ha="right", va="center", fontsize=7.5, color="0.3")


def _darker(colour, amount=0.35):
    rgb = np.asarray(matplotlib.colors.to_rgb(colour))
    return tuple(rgb * (1.0 - amount))


def _legend_entries(runs, labels, group, window):
    handles, names = [], []
    lone = len(group) == 1
    for k in group:
        run, colour = runs[k], RUN_COLOURS[k % len(RUN_COLOURS)]
        handles.append(Line2D([], [], color=colour, lw=1.0, alpha=0.5 if lone else 0.4))
        names.append(f"{labels[k]}: per episode")
        handles.append(Line2D([], [], color=_darker(colour) if lone else colour, lw=2.0))
        names.append(f"{labels[k]}: {window}-episode moving average")
        if run["capture"] is not None:
            first = run["episode"][run["capture"]]
            when = f"first at episode {first[0]:g}" if len(first) else "none"
            handles.append(Line2D([], [], color=colour, ls="", marker="|", ms=10, mew=1.4))
            names.append(f"{labels[k]}: captures ({100.0 * run['capture'].mean():.1f} %, {when})")
    return handles, names


def _draw_levels(ax, runs, labels, group, window, letter):
    """The curriculum's climb: each run's ladder level (the highest reached so far) and its success
    under the episodes' own rule, a moving average on a second axis."""
    share = ax.twinx()
    for k in group:
        run, colour = runs[k], RUN_COLOURS[k % len(RUN_COLOURS)]
        if run.get("level") is None:
            continue
        ax.step(run["episode"], np.maximum.accumulate(run["level"]), where="post", color=colour,
                lw=1.9)
        if run.get("level_success") is not None:
            share.plot(run["episode"], 100 * moving_average(run["level_success"].astype(float),
                                                            window),
                       color=colour, lw=0.8, ls=":")
    ax.set_title(f"({letter}) Curriculum level (solid) and success at the episode's level "
                 f"(dotted, {window}-episode mean)", fontsize=11)
    ax.set_xlabel("episode")
    ax.set_ylabel("level")
    share.set_ylabel("success at the level (%)")
    share.set_ylim(0, 100)
    ax.grid(True, lw=0.4, alpha=0.5)


def plot_training(runs, labels, out, window=100, separate=False, title=None, dpi=150):
    """Paper Fig. 9: one row of (reward per step, steps) panels, or one row per run."""
    rows = len(runs) if separate else 1
    curriculum = any(run.get("level") is not None for run in runs)
    fig, axes = plt.subplots(rows, 3 if curriculum else 2,
                             figsize=(22 if curriculum else 15, 4.3 * rows + (0.5 if title else 0.1)),
                             squeeze=False, layout="constrained")
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    for r in range(rows):
        group = [r] if separate else list(range(len(runs)))
        lone = len(group) == 1
        for col, key, name, ylabel in ((0, "reward_per_step", "Average rewards per step",
                                        "mean reward per step"),
                                       (1, "steps", "Steps of episodes", "steps per episode")):
            ax = axes[r][col]
            for k in group:
                run, colour = runs[k], RUN_COLOURS[k % len(RUN_COLOURS)]
                ax.plot(run["episode"], run[key], color=colour, lw=0.6,
                        alpha=0.35 if lone else 0.22)
            for k in group:  # averages on top of every raw curve
                run, colour = runs[k], RUN_COLOURS[k % len(RUN_COLOURS)]
                ax.plot(run["episode"], moving_average(run[key], window),
                        color=_darker(colour) if lone else colour, lw=1.9)
            ax.margins(x=0.01)
            _rug(ax, [(runs[k]["episode"][runs[k]["capture"]], RUN_COLOURS[k % len(RUN_COLOURS)])
                      for k in group
                      if runs[k]["capture"] is not None and runs[k]["capture"].any()])
            # One run alone: the figure's title names it.
            suffix = f" of {labels[group[0]]}" if lone and rows > 1 else ""
            ax.set_title(f"({next(letters)}) {name}{suffix}", fontsize=11)
            ax.set_xlabel("episode")
            ax.set_ylabel(ylabel)
            ax.grid(True, lw=0.4, alpha=0.5)
        if curriculum:
            _draw_levels(axes[r][2], runs, labels, group, window, next(letters))
        handles, names = _legend_entries(runs, labels, group, window)
        axes[r][-1].legend(handles, names, fontsize=8.5, loc="upper left",
                           bbox_to_anchor=(1.02 if not curriculum else 1.12, 1.0), frameon=False,
                           borderaxespad=0.0)
    if title:
        fig.suptitle(title, fontsize=13)
    _save(fig, out, dpi)


# ----------------------------------------------------------------------------- CLI
def load_sweep(path):
    """Reads a delay-sweep CSV (slot, delay, seed, success %); returns {slot: [(delay, success)]}."""
    reader = csv.DictReader(_read_text(path).splitlines())
    header = [h.strip() for h in (reader.fieldnames or [])]
    reader.fieldnames = header
    for key in SWEEP_KEYS:
        if key not in header:
            raise PlotError(f"{path}: missing column '{key}' (header: {', '.join(header)})")
    slots = {}
    for n, r in enumerate(reader, 2):
        if not any((v or "").strip() for v in r.values() if isinstance(v, str)):
            continue
        slot = (r["slot"] or "").strip()
        if not slot:
            raise PlotError(f"{path}:{n}: empty slot")
        delay = _number(r["delay"], f"{path}:{n}: delay")
        success = _number(r["success"], f"{path}:{n}: success")
        if delay < 0:
            raise PlotError(f"{path}:{n}: delay must be >= 0")
        if not 0 <= success <= 100:
            raise PlotError(f"{path}:{n}: success must be a percentage in [0, 100]")
        slots.setdefault(slot, []).append((delay, success))
    if not slots:
        raise PlotError(f"{path}: no rows")
    return slots


def plot_sweep(slots, out, title=None, dpi=150):
    """Success against delay: one dot per run, a line through each slot's means."""
    delays = sorted({d for runs in slots.values() for d, _ in runs})
    position = {d: i for i, d in enumerate(delays)}  # evenly spaced: 0, 1, 2, 4, 8
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    spread = 0.06
    for k, (slot, runs) in enumerate(slots.items()):
        colour = RUN_COLOURS[k % len(RUN_COLOURS)]
        offset = (k - (len(slots) - 1) / 2) * spread
        xs = [position[d] + offset for d, _ in runs]
        ax.scatter(xs, [s for _, s in runs], s=18, color=colour, alpha=0.55, linewidths=0)
        means = sorted((d, float(np.mean([s for dd, s in runs if dd == d])))
                       for d in {d for d, _ in runs})
        ax.plot([position[d] + offset for d, _ in means], [m for _, m in means], "-o",
                color=colour, ms=4, lw=1.6, label=f"{slot} (mean)")
    ax.set_xticks(range(len(delays)))
    ax.set_xticklabels([f"{d:g}" for d in delays])
    _finish_success_plot(fig, ax, "latency L (steps)", "best",
                         title or "success against delay (dots: single training seeds)", out, dpi)


def _finish_success_plot(fig, ax, xlabel, legend_loc, title, out, dpi):
    """Labels a frozen-success axis (0-100 %), adds grid, legend and title, and saves."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel("frozen success (%)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc=legend_loc)
    ax.set_title(title)
    fig.tight_layout()
    _save(fig, out, dpi)


def load_milestones(path):
    """Reads a run's eval.csv (episode, success in [0, 1], ...); returns [(episode, percent)]."""
    reader = csv.DictReader(_read_text(path).splitlines())
    header = [h.strip() for h in (reader.fieldnames or [])]
    reader.fieldnames = header
    for key in ("episode", "success"):
        if key not in header:
            raise PlotError(f"{path}: missing column '{key}' (header: {', '.join(header)})")
    points = []
    for n, r in enumerate(reader, 2):
        episode = _number(r["episode"], f"{path}:{n}: episode")
        success = _number(r["success"], f"{path}:{n}: success")
        if not 0 <= success <= 1:
            raise PlotError(f"{path}:{n}: success must be a share in [0, 1]")
        points.append((episode, 100 * success))
    if not points:
        raise PlotError(f"{path}: no rows")
    return points


def parse_reference(text):
    """'NAME=PERCENT' -> (name, percent)."""
    name, sep, value = text.rpartition("=")
    if not sep or not name:
        raise PlotError(f"--reference: '{text}' is not NAME=PERCENT")
    percent = _number(value, f"--reference {name}")
    if not 0 <= percent <= 100:
        raise PlotError(f"--reference {name}: must be a percentage in [0, 100]")
    return name, percent


def plot_milestones(runs, labels, references, out, title=None, dpi=150):
    """Frozen success of the milestone evaluations against training episodes, one line per
    run, with horizontal reference lines (e.g. the scripted hunters' success)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for k, (points, label) in enumerate(zip(runs, labels)):
        ax.plot([e for e, _ in points], [v for _, v in points], "-o", ms=3, lw=1.4,
                color=RUN_COLOURS[k % len(RUN_COLOURS)], label=label)
    for k, (name, percent) in enumerate(references):
        ax.axhline(percent, ls="--", lw=1.0, color="0.35" if k == 0 else "0.6")
        ax.annotate(f"{name} {percent:g} %", (0.01, percent), xycoords=("axes fraction", "data"),
                    xytext=(0, 3), textcoords="offset points", fontsize=8, color="0.3")
    _finish_success_plot(fig, ax, "training episodes", "center right",
                         title or "milestone evaluations (frozen)", out, dpi)


def load_reach(path):
    """Reads `auvhunt run --json` lines (keys layout, reach_ratio, outcome); returns
    [(reach ratio, success percent, episodes)] per layout."""
    per_layout = {}
    for n, row in _json_lines(path, _read_text(path)):
        for key in ("layout", "reach_ratio", "outcome"):
            _require(row, key, f"{path}:{n}")
        ratio = _number(row["reach_ratio"], f"{path}:{n}: reach_ratio")
        entry = per_layout.setdefault(str(row["layout"]), [ratio, 0, 0])
        entry[1] += row["outcome"] == "capture"
        entry[2] += 1
    if not per_layout:
        raise PlotError(f"{path}: no episodes")
    return sorted((r, 100.0 * c / t, t) for r, c, t in per_layout.values())


def plot_reach(runs, labels, out, title=None, dpi=150):
    """Success per layout against its reach ratio (one dot per layout), one colour per run,
    with each run's mean over ratio bins of 0.05 as a line."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for k, (points, label) in enumerate(zip(runs, labels)):
        colour = RUN_COLOURS[k % len(RUN_COLOURS)]
        ratios = np.array([r for r, _, _ in points])
        success = np.array([s for _, s, _ in points])
        jitter = (k - (len(runs) - 1) / 2) * 0.002
        ax.scatter(ratios + jitter, success, s=14, color=colour, alpha=0.45, linewidths=0)
        bins = np.floor(ratios / 0.05)
        centres = sorted(set(bins))
        ax.plot([(b + 0.5) * 0.05 for b in centres],
                [float(success[bins == b].mean()) for b in centres], "-o", ms=4, lw=1.6,
                color=colour, label=f"{label} (mean {success.mean():.1f} %)")
    _finish_success_plot(fig, ax, "reach ratio (docs/layouts.md)", "best",
                         title or "success per layout against its reach ratio", out, dpi)


# The paper's Table 5 (docs/model.md#where-the-project-departs-from-the-paper): success (%) on
# test-a with and without the current, online
# (finetune) figures; drawn beside the finetune cells of methods of the same algorithm.
PAPER_TABLE5 = {("s4ac", "test-a"): 86.7, ("s4ac", "test-a-current"): 85.3,
                ("maddpg", "test-a"): 77.5, ("maddpg", "test-a-current"): 65.2}


def load_compare(folder):
    """Reads `auvhunt compare`'s table.csv and cells/*.json in `folder`; returns
    (rows of table.csv as dicts, {(method, scenario): [hunting steps of the captures]},
    {method: algorithm or None})."""
    path = os.path.join(folder, "table.csv")
    rows = list(csv.DictReader(_read_text(path).splitlines()))
    if not rows:
        raise PlotError(f"{path}: no rows")
    for key in ("method", "scenario", "protocol", "success", "low", "high"):
        if key not in rows[0]:
            raise PlotError(f"{path}: missing column '{key}'")
    steps, algorithms = {}, {}
    cells = os.path.join(folder, "cells")
    for name in sorted(os.listdir(cells)) if os.path.isdir(cells) else []:
        if not name.endswith(".json"):
            continue
        try:
            cell = json.loads(_read_text(os.path.join(cells, name)))
            key = (cell["label"], cell["scenario_name"])
            steps[key] = [e["steps"] for e in cell["episodes"] if e["outcome"] == "capture"]
            match = [a for a in ("s4ac", "maddpg") if f"({a} trained" in cell["description"]]
            algorithms[cell["label"]] = match[0] if match else None
        except (KeyError, TypeError, ValueError) as e:
            raise PlotError(f"{cells}/{name}: {e}")
    return rows, steps, algorithms


def plot_compare_trajectories(folder, dpi=150):
    """Draws FOLDER/trajectories/NAME.png for every cells/NAME.json with a recorded
    trajectories/NAME.json (skipping figures newer than their file); returns their count."""
    cells, tdir = os.path.join(folder, "cells"), os.path.join(folder, "trajectories")
    drawn = 0
    for name in sorted(os.listdir(cells)) if os.path.isdir(cells) else []:
        path = os.path.join(tdir, name)
        if not name.endswith(".json") or not os.path.isfile(path):
            continue
        png = path[:-len(".json")] + ".png"
        if os.path.isfile(png) and os.path.getmtime(png) >= os.path.getmtime(path):
            continue
        try:
            cell = json.loads(_read_text(os.path.join(cells, name)))
            label, scenario, protocol = cell["label"], cell["scenario_name"], cell["protocol"]
        except (KeyError, TypeError, ValueError) as e:
            raise PlotError(f"{cells}/{name}: {e}")
        what = ": the team fine-tuning ended with, run frozen" if protocol == "finetune" else ""
        plot_trajectory(load_trajectory(path), png, f"{label} on {scenario} ({protocol}{what})",
                        dpi)
        drawn += 1
    return drawn


def _ordered(rows, key):
    seen = []
    for r in rows:
        if r[key] not in seen:
            seen.append(r[key])
    return seen


def plot_compare_success(rows, algorithms, out, dpi=150):
    """Grouped bars: success (%) per scenario, one bar per method with its Wilson interval;
    under the finetune protocol the paper's Table 5 figures as markers."""
    methods, scenarios = _ordered(rows, "method"), _ordered(rows, "scenario")
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(scenarios) + 2), 4.5))
    finetune = rows[0]["protocol"] == "finetune"
    marked = False
    for k, m in enumerate(methods):
        xs, ys, lo, hi = [], [], [], []
        for j, sc in enumerate(scenarios):
            r = next((r for r in rows if r["method"] == m and r["scenario"] == sc), None)
            if r is None:
                continue
            v = 100 * float(r["success"])
            xs.append(j - 0.4 + (k + 0.5) * width)
            ys.append(v)
            lo.append(v - 100 * float(r["low"]))
            hi.append(100 * float(r["high"]) - v)
            paper = PAPER_TABLE5.get((algorithms.get(m), sc))
            if finetune and paper is not None:
                ax.plot(xs[-1], paper, "k*", ms=9, label=None if marked else "the paper's Table 5")
                marked = True
        ax.bar(xs, ys, width * 0.9, yerr=[lo, hi], capsize=3,
               color=RUN_COLOURS[k % len(RUN_COLOURS)], label=m)
    ax.set_xticks(range(len(scenarios)))
    ax.set_xticklabels(scenarios)
    ax.set_ylabel(f"success, {rows[0]['protocol']} (%)")
    ax.set_ylim(0, 105)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3)
    ax.set_title("success with 95 % Wilson intervals")
    fig.tight_layout()
    _save(fig, out, dpi)


def plot_compare_steps(rows, steps, out, dpi=150):
    """Box plots of the capturing episodes' hunting steps, per scenario and method."""
    methods, scenarios = _ordered(rows, "method"), _ordered(rows, "scenario")
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(scenarios) + 2), 4.5))
    for k, m in enumerate(methods):
        colour = RUN_COLOURS[k % len(RUN_COLOURS)]
        data, xs = [], []
        for j, sc in enumerate(scenarios):
            values = steps.get((m, sc), [])
            if values:
                data.append(values)
                xs.append(j - 0.4 + (k + 0.5) * width)
        if data:
            ax.boxplot(data, positions=xs, widths=width * 0.8, patch_artist=True,
                       boxprops={"facecolor": colour, "alpha": 0.6}, medianprops={"color": "k"},
                       flierprops={"markersize": 2})
        ax.plot([], [], "s", color=colour, label=m)
    ax.set_xticks(range(len(scenarios)))
    ax.set_xticklabels(scenarios)
    ax.set_xlim(-0.6, len(scenarios) - 0.4)
    ax.set_ylabel("hunting steps of the captures")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3)
    ax.set_title("hunting steps (captures only)")
    fig.tight_layout()
    _save(fig, out, dpi)


def _add_output_args(command, labels_default=None, title_help="figure title"):
    """--out, --title, --dpi (and --labels, one per input file, when labels_default is given)."""
    command.add_argument("--out", required=True, metavar="OUT",
                         help="output image; the extension picks the format (.png, .svg, .pdf)")
    if labels_default:
        command.add_argument("--labels", nargs="+", metavar="LABEL",
                             help=f"one name per file (default: {labels_default})")
    command.add_argument("--title", metavar="T", help=title_help)
    command.add_argument("--dpi", type=int, default=150, help="raster resolution (default 150)")


def build_parser():
    parser = argparse.ArgumentParser(
        prog="auvhunt_plot.py",
        description="Plot auvhunt trajectories (top view + 3D view, paper Fig. 10) and training "
                    "curves (paper Fig. 9). Frame: x east, y north, z depth down.",
        epilog="Exit status: 0 ok, 1 bad input (message on stderr), 2 bad usage.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    t = sub.add_parser(
        "trajectory", help="top view and 3D view of one episode",
        description="Draw one episode from an auvhunt.trajectory.v1 JSON file: top view (XOY) "
                    "with obstacles, hunters A-F, evader, goal direction and capture/end point; "
                    "3D view with translucent obstacle prisms and depth drawn downwards.")
    t.add_argument("file", metavar="FILE", help="trajectory JSON (format auvhunt.trajectory.v1)")
    _add_output_args(t, title_help="heading above the scenario/seed/outcome line")
    g = sub.add_parser(
        "training", help="training curves (reward per step, steps per episode)",
        description="Draw training curves: (a) mean reward per step per episode and (b) steps "
                    "per episode, each raw (semi-transparent) with a moving average (solid); "
                    "captured episodes (outcome == \"capture\") are ticked along the x axis. "
                    "Input: CSV with a header or JSONL, keys episode, reward_per_step, steps and "
                    "optionally outcome; other keys are ignored. Several files are overlaid.")
    g.add_argument("files", nargs="+", metavar="FILE", help="training log(s), .csv or .jsonl")
    g.add_argument("--window", type=int, default=100,
                   help="moving-average window in episodes (default 100)")
    g.add_argument("--separate", action="store_true",
                   help="one row of panels per file (paper Fig. 9 a-d) instead of overlaying")
    _add_output_args(g, labels_default="the file names")
    w = sub.add_parser(
        "sweep", help="success against delay, per predictor slot",
        description="Draw a delay sweep: frozen success (%%) against the latency L, one dot per "
                    "training run and a line through each slot's means. Input: CSV with the "
                    "columns slot, delay, seed, success (percent).")
    w.add_argument("file", metavar="FILE", help="sweep CSV")
    _add_output_args(w)
    m = sub.add_parser(
        "milestones", help="frozen success of the milestone evaluations, per run",
        description="Draw the milestone evaluations of training runs: frozen success (%%) "
                    "against training episodes, one line per run's eval.csv (columns episode, "
                    "success as a share), with dashed reference lines.")
    m.add_argument("files", nargs="+", metavar="FILE", help="eval.csv of each run")
    m.add_argument("--reference", action="append", default=[], metavar="NAME=PERCENT",
                   help="a horizontal line, e.g. 'scripted=94.7' (repeatable)")
    _add_output_args(m, labels_default="the folder names")
    r = sub.add_parser(
        "reach", help="success per layout against its reach ratio, per method",
        description="Draw success per layout (one dot per layout) against the layout's reach "
                    "ratio, with each method's mean over ratio bins of 0.05. Input: the "
                    "output of `auvhunt run --json` on a set of layouts (one JSON object per "
                    "episode with layout, reach_ratio and outcome), one file per method.")
    r.add_argument("files", nargs="+", metavar="FILE", help="`auvhunt run --json` output")
    _add_output_args(r, labels_default="the file names")
    c = sub.add_parser(
        "compare", help="success and hunting steps of an `auvhunt compare` folder",
        description="Draw FOLDER/success.png (grouped bars with Wilson intervals; the paper's "
                    "Table 5 as markers under the finetune protocol) and FOLDER/steps.png "
                    "(box plots of the captures' hunting steps) from an `auvhunt compare` "
                    "folder's table.csv and cells/, and FOLDER/trajectories/NAME.png for each "
                    "recorded trajectories/NAME.json (Fig. 10-15 style).")
    c.add_argument("folder", metavar="FOLDER", help="the folder `auvhunt compare --out` wrote")
    c.add_argument("--dpi", type=int, default=150, help="raster resolution (default 150)")
    return parser


def _labels(args, default):
    """--labels, or `default(file)` for each file; one per file."""
    labels = args.labels or [default(f) for f in args.files]
    if len(labels) != len(args.files):
        raise PlotError(f"--labels: {len(labels)} labels for {len(args.files)} files")
    return labels


def _file_stem(path):
    return os.path.splitext(os.path.basename(path))[0]


def _run_label(path):
    """A training log's label: its run folder's name for a run's own
    metrics.csv / metrics.jsonl, else the file's name."""
    if _file_stem(path) == "metrics":
        return os.path.basename(os.path.dirname(os.path.abspath(path))) or "metrics"
    return _file_stem(path)


def describe_run(path):
    """What a run folder's newest checkpoint says it trained, for a title:
    "ALGORITHM on SCENARIO, predictor P[, curriculum C]", or None when the
    log is not in a run folder with a readable state.json."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        with open(os.path.join(folder, "latest"), encoding="utf-8") as f:
            latest = f.read().strip()
        checkpoint = latest if os.path.isabs(latest) else os.path.join(folder, "checkpoints",
                                                                       os.path.basename(latest))
        with open(os.path.join(checkpoint, "state.json"), encoding="utf-8") as f:
            state = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(state, dict) or "algorithm" not in state:
        return None
    text = "%s on %s, predictor %s" % (state.get("algorithm"), state.get("scenario", "?"),
                                       state.get("predictor", "hold"))
    curriculum = state.get("curriculum")
    if isinstance(curriculum, dict) and curriculum.get("name"):
        text += ", curriculum %s" % curriculum["name"]
    return text


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        if args.dpi <= 0:
            raise PlotError("--dpi must be > 0")
        if args.command == "compare":
            rows, steps, algorithms = load_compare(args.folder)
            plot_compare_success(rows, algorithms, os.path.join(args.folder, "success.png"),
                                 args.dpi)
            plot_compare_steps(rows, steps, os.path.join(args.folder, "steps.png"), args.dpi)
            plot_compare_trajectories(args.folder, args.dpi)
            return 0
        _output_format(args.out)
        if args.command == "trajectory":
            plot_trajectory(load_trajectory(args.file), args.out, args.title, args.dpi)
        elif args.command == "sweep":
            plot_sweep(load_sweep(args.file), args.out, args.title, args.dpi)
        elif args.command == "reach":
            labels = _labels(args, _file_stem)
            plot_reach([load_reach(f) for f in args.files], labels, args.out, args.title,
                       args.dpi)
        elif args.command == "milestones":
            labels = _labels(args, lambda f: os.path.basename(os.path.dirname(os.path.abspath(f))))
            references = [parse_reference(r) for r in args.reference]
            plot_milestones([load_milestones(f) for f in args.files], labels, references,
                            args.out, args.title, args.dpi)
        else:
            labels = _labels(args, _run_label)
            if args.window < 1:
                raise PlotError("--window must be >= 1")
            runs = [load_training(f) for f in args.files]
            title = args.title
            if title is None and len(args.files) == 1:
                described = describe_run(args.files[0])
                title = "%s: %s" % (labels[0], described) if described else labels[0]
            plot_training(runs, labels, args.out, args.window, args.separate, title, args.dpi)
    except PlotError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
