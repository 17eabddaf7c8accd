#!/usr/bin/env python3
"""Milestones of training runs as one Markdown table: env-steps and minutes to each curriculum
level (the ladder's level first reached), to the first full-task capture in training, and to the
first milestone evaluation (eval.csv, frozen full-task episodes) at >= 50 % and >= 90 %.

    scripts/curriculum_table.py results/mappo-curriculum-training-s1 [RUN ...]
"""
import csv
import json
import os
import sys


def milestones(run):
    with open(os.path.join(run, "metrics.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    reached = {}  # level -> (env-steps, minutes)
    first_capture = None
    top = -1
    for r in rows:
        steps, minutes = int(r["env_steps"]), float(r["wall_s"]) / 60
        level = int(r["level"]) if r.get("level") not in (None, "") else None
        if level is not None and level > top:
            top = level
            reached[level] = (steps, minutes)
        if first_capture is None and r["outcome"] == "capture":
            first_capture = (steps, minutes)
    evals = {}
    path = os.path.join(run, "eval.csv")
    if os.path.exists(path):
        by_episode = {int(r["episode"]): (steps_, mins_) for r in rows
                      for steps_, mins_ in [(int(r["env_steps"]), float(r["wall_s"]) / 60)]}
        with open(path, newline="") as f:
            for e in csv.DictReader(f):
                success = float(e["success"])
                at = by_episode.get(int(e["episode"]) - 1)
                for goal in (0.5, 0.9):
                    if success >= goal and goal not in evals and at is not None:
                        evals[goal] = at
    return reached, top, first_capture, evals, (int(rows[-1]["env_steps"]), float(rows[-1]["wall_s"]) / 60)


def cell(value):
    return "—" if value is None else f"{value[0] / 1e6:.2f} M, {value[1]:.0f} min"


def ladder_length(run):
    """The number of levels of the run's ladder (its newest checkpoint's
    state.json), or 6, the default ladder's, when it cannot be read."""
    try:
        with open(os.path.join(run, "latest"), encoding="utf-8") as f:
            latest = os.path.basename(f.read().strip())
        with open(os.path.join(run, "checkpoints", latest, "state.json"), encoding="utf-8") as f:
            return len(json.load(f)["curriculum"]["levels"])
    except (OSError, ValueError, KeyError, TypeError):
        return 6


def main(runs):
    levels = max(ladder_length(run) for run in runs)
    print("| run | " + " | ".join(f"level {k}" for k in range(1, levels)) +
          " | first full-task capture | milestone ≥ 50 % | milestone ≥ 90 % | run ended |")
    print("|---" * (levels + 4) + "|")
    for run in runs:
        reached, top, capture, evals, end = milestones(run)
        cells = [cell(reached.get(k)) for k in range(1, levels)]
        where = f"level {top}" if top >= 0 else "no curriculum"
        print(f"| `{run}` | " + " | ".join(cells) + f" | {cell(capture)} | {cell(evals.get(0.5))} | "
              f"{cell(evals.get(0.9))} | {cell(end)}, {where} |")


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0 if len(sys.argv) >= 2 else 2)
    main(sys.argv[1:])
