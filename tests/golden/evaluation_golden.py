#!/usr/bin/env python3
"""Evaluation, episode by episode, against results recorded in this folder.

`record` runs every case with today's binary and writes
`evaluation_golden.jsonl`: the scripted hunters and the OMPL planner on every
shipped scenario, the same on the v2 ring (scripted-v2, ompl-v2) also on six
generated layouts, and every exported actor under results/ on every shipped
scenario with its number of hunters, a few frozen episodes each. `check`
(the CTest test) runs the same cases again and compares every episode's
outcome, steps, return and first detection exactly. Learned cases run with
no observation or channel flags: the command must adopt them from the actors.

    tests/golden/evaluation_golden.py record [--only scripted,learned,ompl,v2] [--new]
    tests/golden/evaluation_golden.py check
`record --new` records only the cases the file does not hold yet (a newly
committed actor), leaving every recorded episode as it was. `check` runs the
cases on AUVHUNT_GOLDEN_JOBS processes at once (default: the cores).
Environment: AUVHUNT_BIN (default build/bin/auvhunt).
"""
import argparse
import concurrent.futures
import glob
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GOLDEN = os.path.join(HERE, "evaluation_golden.jsonl")
SCENARIOS = ["training", "test-a", "test-b", "test-a-current", "learn-chase"]
EPISODES = {"scripted": 6, "ompl": 4, "learned": 3}
COMMON = ["--protocol", "frozen", "--threads", "1", "-q", "--json"]
V2_SETS = ["gen:5000000:6"]  # the v2 hunters also on generated layouts


def hunters_of(scenario):
    with open(os.path.join(ROOT, "scenarios", scenario + ".json")) as f:
        return len(json.load(f)["hunters"])


def channel_flags(info):
    """The flags a run needed before commands adopted them from the actors."""
    flags = ["--delay", str(info.get("latency", 2)),
             "--update-period", str(info.get("update_period", 1)),
             "--loss", repr(info.get("loss_probability", 0.0)),
             "--extra-latency", str(info.get("extra_latency_max", 0)),
             "--reward", info.get("reward", "paper")]
    if info.get("relative_bearing", False):
        flags.append("--relative-bearing")
    return flags


def cases():
    out = []
    for s in SCENARIOS:
        n = EPISODES["scripted"]
        base = ["run", "--scenario", s, "--policy", "scripted", "--episodes", str(n), "--envs", str(n)]
        out.append({"case": f"scripted/{s}", "kind": "scripted", "args": base + COMMON})
    for s in SCENARIOS + V2_SETS:
        n = EPISODES["scripted"]
        base = ["run", "--scenario", s, "--policy", "scripted-v2", "--episodes", str(n), "--envs", str(n)]
        out.append({"case": f"scripted-v2/{s}", "kind": "v2", "args": base + COMMON})
    for s in ["training", "test-a"] + V2_SETS:
        n = EPISODES["ompl"]
        base = ["run", "--scenario", s, "--policy", "ompl-v2", "--episodes", str(n), "--envs", str(n)]
        out.append({"case": f"ompl-v2/{s}", "kind": "v2", "args": base + COMMON})
    for s in SCENARIOS:
        n = EPISODES["ompl"]
        base = ["run", "--scenario", s, "--policy", "ompl", "--episodes", str(n), "--envs", str(n)]
        out.append({"case": f"ompl/{s}", "kind": "ompl", "args": base + COMMON})
    for path in sorted(glob.glob(os.path.join(ROOT, "results", "**", "actors.json"), recursive=True)):
        with open(path) as f:
            info = json.load(f)
        run_dir = os.path.relpath(os.path.dirname(path), ROOT)
        for s in SCENARIOS:
            if hunters_of(s) != info["num_hunters"]:
                continue
            n = EPISODES["learned"]
            base = ["run", "--scenario", s, "--policy", "learned", "--checkpoint", run_dir,
                    "--episodes", str(n), "--envs", str(n)]
            out.append({"case": f"learned/{run_dir}/{s}", "kind": "learned", "args": base + COMMON,
                        "recorded_with": channel_flags(info)})
    return out


def run(binary, args):
    proc = subprocess.run([binary] + args, cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"auvhunt {' '.join(args)} exited {proc.returncode}: {proc.stderr}")
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return sorted(rows, key=lambda r: r["episode"])


def binary():
    return os.environ.get("AUVHUNT_BIN", os.path.join(ROOT, "build", "bin", "auvhunt"))


def record(only, new_only=False):
    kept = {}
    if os.path.exists(GOLDEN):
        with open(GOLDEN) as f:
            for line in f:
                c = json.loads(line)
                kept[c["case"]] = c
    for c in cases():
        if c["kind"] not in only or (new_only and c["case"] in kept):
            continue
        args = c["args"] + c.get("recorded_with", [])
        c["episodes"] = run(binary(), args)
        kept[c["case"]] = c
        print(f"recorded {c['case']}: {[e['outcome'] for e in c['episodes']]}", file=sys.stderr)
    with open(GOLDEN, "w") as f:
        for c in cases():
            if c["case"] in kept:
                f.write(json.dumps(kept[c["case"]], sort_keys=True) + "\n")


def check():
    with open(GOLDEN) as f:
        golden = [json.loads(line) for line in f]
    expected = {c["case"] for c in cases()}
    missing = expected - {c["case"] for c in golden}
    failures = [f"{m}: no recorded result" for m in sorted(missing)]
    fields = ["episode", "seed", "outcome", "steps", "return", "reward_per_step",
              "first_detection_step"]

    def compare(c):
        try:
            got = run(binary(), c["args"])
        except RuntimeError as e:
            return f"{c['case']}: {e}"
        want = c["episodes"]
        if len(got) != len(want):
            return f"{c['case']}: {len(got)} episodes, recorded {len(want)}"
        for g, w in zip(got, want):
            for k in fields:
                if g.get(k) != w.get(k):
                    return f"{c['case']}: episode {w['episode']} {k}: {g.get(k)!r}, recorded {w.get(k)!r}"
        return None

    jobs = int(os.environ.get("AUVHUNT_GOLDEN_JOBS", os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        results = list(pool.map(compare, golden))
    passed = sum(r is None for r in results)
    failures += [r for r in results if r is not None]
    for line in failures:
        print("FAIL " + line)
    print(f"{passed} passed, {len(failures)} failed")
    return 0 if not failures else 1


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record", help="run every case and write the recorded results")
    r.add_argument("--only", default="scripted,learned,ompl,v2", help="kinds to record")
    r.add_argument("--new", action="store_true", help="only the cases not recorded yet")
    sub.add_parser("check", help="compare every case with the recorded results")
    a = p.parse_args()
    if a.cmd == "record":
        record(set(a.only.split(",")), a.new)
        return 0
    return check()


if __name__ == "__main__":
    sys.exit(main())
