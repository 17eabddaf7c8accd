#!/usr/bin/env python3
"""Finds two-way include ties between the rooms of a module.

A room is a file stem inside one module folder (learner/trainer.h and
learner/trainer.cc are the room `trainer`). A tie is two rooms that include
each other's headers, from either file: the pair cannot be understood, built
or replaced one without the other, so one of them should own the shared part
(a config header, a factory of its own).

Usage: scripts/include_ties.py [--root DIR] [MODULE ...] (default: every
module folder with C++ files); prints each tie and exits 1 when there is one.
"""
import argparse
import collections
import pathlib
import re
import sys

MODULES = ["common", "geometry", "sim", "planning", "learner", "remote", "server", "proto",
           "clients/cli", "clients/viewer"]


def ties_in(folder, module):
    include = re.compile(r'#include "' + re.escape(module) + r'/([A-Za-z0-9_]+)\.h"')
    uses = collections.defaultdict(set)
    where = collections.defaultdict(list)
    for path in sorted(folder.iterdir()):
        if path.suffix not in (".h", ".cc"):
            continue
        room = path.stem
        for line in path.read_text(encoding="utf-8").splitlines():
            match = include.match(line)
            if match and match.group(1) != room:
                uses[room].add(match.group(1))
                where[(room, match.group(1))].append(path.name)
    found = []
    for a in sorted(uses):
        for b in sorted(uses[a]):
            if a < b and a in uses.get(b, ()):
                found.append(f"{module}/: {a} and {b} include each other "
                             f"({', '.join(where[(a, b)])} -> {b}.h; "
                             f"{', '.join(where[(b, a)])} -> {a}.h)")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default=pathlib.Path(__file__).resolve().parent.parent,
                        type=pathlib.Path, help="the repository (default: this script's)")
    parser.add_argument("modules", nargs="*", help="module folders (default: all)")
    args = parser.parse_args()
    found = []
    modules = args.modules or MODULES
    for module in modules:
        folder = args.root / module
        if folder.is_dir():
            found += ties_in(folder, module)
    for line in found:
        print(line)
    print(f"include_ties: {len(modules)} modules, {len(found)} two-way ties")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
