#!/usr/bin/env python3
"""Lists the repository's C++ functions longer than a limit (default 120 lines).

A function here is a definition that starts at column 0 (free functions,
out-of-class methods, TEST bodies) and runs to its closing brace at depth 0;
its length counts the lines from the first line of its signature to the
closing brace. Exit status 1 when any is over the limit.

    scripts/function_lengths.py [--limit 120] [--top 10]
"""
import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FOLDERS = ["bench", "clients", "common", "geometry", "learner", "planning", "proto", "remote",
           "server", "sim", "tests"]
NOT_FUNCTION = re.compile(r"^(namespace|struct|class|enum|union|extern|template\s*<[^>]*>\s*(struct|class))\b")


def strip(line):
    """The line without string/char literals and // comments."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//", 1)[0]


def functions(path):
    """Yields (first line, last line, signature) of every function definition
    at namespace level."""
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = f.readlines()
    stack = []  # kinds of the open braces: ns, cls, fn, other
    statement, statement_line = "", None
    fn_start = None
    in_block_comment = False
    for n, raw in enumerate(lines, 1):
        line = raw.rstrip("\n")
        if in_block_comment:
            if "*/" not in line:
                continue
            line = line.split("*/", 1)[1]
            in_block_comment = False
        while "/*" in line:
            head, tail = line.split("/*", 1)
            if "*/" in tail:
                line = head + tail.split("*/", 1)[1]
            else:
                line = head
                in_block_comment = True
        code = strip(line)
        if code.lstrip().startswith("#"):
            continue
        at_top = all(k == "ns" for k in stack)
        for ch in code:
            if ch == "{":
                if at_top:
                    text = statement.strip()
                    if re.match(r"^(namespace\b|extern\b)", text):
                        kind = "ns"
                    elif NOT_FUNCTION.match(text) or re.match(r"^(typedef|using)\b", text):
                        kind = "cls"
                    elif "(" in text and "=" not in text.split("(", 1)[0]:
                        kind = "fn"
                        fn_start = (statement_line or n, text)
                    else:
                        kind = "other"
                else:
                    kind = "other"
                stack.append(kind)
                at_top = False
                statement, statement_line = "", None
            elif ch == "}":
                kind = stack.pop() if stack else "other"
                if kind == "fn" and fn_start is not None:
                    yield fn_start[0], n, fn_start[1]
                    fn_start = None
                at_top = all(k == "ns" for k in stack)
                statement, statement_line = "", None
            elif ch == ";":
                statement, statement_line = "", None
            else:
                if at_top and not ch.isspace() and statement_line is None:
                    statement_line = n
                statement += ch
        statement += " "


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--limit", type=int, default=120)
    p.add_argument("--top", type=int, default=0, help="also list the N longest")
    a = p.parse_args()
    found = []
    for folder in FOLDERS:
        for dirpath, _, files in os.walk(os.path.join(ROOT, folder)):
            for name in files:
                if name.endswith((".cc", ".h")):
                    path = os.path.join(dirpath, name)
                    for s, e, sig in functions(path):
                        found.append((e - s + 1, os.path.relpath(path, ROOT), s, sig))
    found.sort(reverse=True)
    for length, path, line, sig in found[: a.top]:
        print(f"{length:5d}  {path}:{line}  {sig[:80]}")
    over = [f for f in found if f[0] > a.limit]
    for length, path, line, sig in over:
        print(f"over {a.limit}: {path}:{line} ({length} lines) {sig[:80]}")
    print(f"{len(found) - len(over)} passed, {len(over)} failed")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
