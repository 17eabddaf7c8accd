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
    tests/golden/evaluation_golden.py rekey results/RUN=results/archive/RUN [...]
`record --new` records only the cases the file does not hold yet (a newly
committed actor), leaving every recorded episode as it was. `rekey OLD=NEW`
follows actors moved from folder OLD to NEW (git mv first): it renames their
cases and checkpoint paths, runs each renamed case and writes the file only
when every episode equals the recorded one (a move re-keys, never
re-records). `check` runs the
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


FIELDS = ["episode", "seed", "outcome", "steps", "return", "reward_per_step",
          "first_detection_step"]


def compare(c):
    """None when case `c` runs to its recorded episodes, else what differs."""
    try:
        got = run(binary(), c["args"])
    except RuntimeError as e:
        return f"{c['case']}: {e}"
    want = c["episodes"]
    if len(got) != len(want):
        return f"{c['case']}: {len(got)} episodes, recorded {len(want)}"
    for g, w in zip(got, want):
        for k in FIELDS:
            if g.get(k) != w.get(k):
                return f"{c['case']}: episode {w['episode']} {k}: {g.get(k)!r}, recorded {w.get(k)!r}"
    return None


def compare_all(golden):
    jobs = int(os.environ.get("AUVHUNT_GOLDEN_JOBS", os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return list(pool.map(compare, golden))


def read_golden():
    with open(GOLDEN) as f:
        return [json.loads(line) for line in f]


def moved(path, moves):
    """`path` after the folder moves [(old, new)], or None when none covers it."""
    for old, new in moves:
        if path == old or path.startswith(old + "/"):
            return new + path[len(old):]
    return None


def rekey(pairs):
    moves = []
    for pair in pairs:
        old, sep, new = pair.partition("=")
        if not sep or not old or not new:
            raise SystemExit(f"rekey: {pair!r}: write OLD=NEW (folders under the repository)")
        moves.append((os.path.normpath(old), os.path.normpath(new)))
    golden = read_golden()
    renamed = []
    for c in golden:
        if c["kind"] != "learned":
            continue
        k = c["args"].index("--checkpoint") + 1
        new_dir = moved(c["args"][k], moves)
        if new_dir is None:
            continue
        old_dir = c["args"][k]
        c["args"][k] = new_dir
        c["case"] = c["case"].replace(f"learned/{old_dir}/", f"learned/{new_dir}/", 1)
        renamed.append(c)
    if not renamed:
        raise SystemExit("rekey: no recorded case reads a moved folder")
    results = compare_all(renamed)
    failures = [r for r in results if r is not None]
    for line in failures:
        print("FAIL " + line)
    if failures:
        print(f"{len(failures)} of {len(renamed)} moved cases differ: the file is unchanged")
        return 1
    order = {c["case"]: i for i, c in enumerate(cases())}  # record's order
    with open(GOLDEN, "w") as f:
        for c in sorted(golden, key=lambda c: order.get(c["case"], len(order))):
            f.write(json.dumps(c, sort_keys=True) + "\n")
    print(f"{len(renamed)} moved cases re-keyed, every episode as recorded")
    return 0


def check():
    golden = read_golden()
    expected = {c["case"] for c in cases()}
    missing = expected - {c["case"] for c in golden}
    failures = [f"{m}: no recorded result" for m in sorted(missing)]
    results = compare_all(golden)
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
    k = sub.add_parser("rekey", help="follow moved actors' folders, checking their episodes")
    k.add_argument("moves", nargs="+", metavar="OLD=NEW", help="a folder moved from OLD to NEW")
    a = p.parse_args()
    if a.cmd == "record":
        record(set(a.only.split(",")), a.new)
        return 0
    if a.cmd == "rekey":
        return rekey(a.moves)
    return check()


if __name__ == "__main__":
    sys.exit(main())
