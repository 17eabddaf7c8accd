#!/usr/bin/env python3
"""Checks the repository's references to its own documentation.

Every `docs/<page>.md` cited in a tracked text file (code, help texts, README,
docs, results tables) must exist, and every `docs/<page>.md#<anchor>` must name a
heading of that page (GitHub's anchors: lower case, punctuation dropped,
spaces as hyphens). References to a specification outside the repository
(the section sign after SPEC) are refused: the repository cites its own docs.

Usage: scripts/doc_links.py [--root DIR]; prints each broken reference as
FILE:LINE and exits 1 when there is one.
"""
import argparse
import pathlib
import re
import subprocess
import sys

CITATION = re.compile(r"docs/([A-Za-z0-9_]+)\.md(?:#([A-Za-z0-9_-]+))?")
# A markdown link from one page of docs/ to another, or within the page.
RELATIVE = re.compile(r"\]\(([A-Za-z0-9_]+\.md)?(?:#([A-Za-z0-9_-]+))?\)")
# Spelled in two parts so that this file does not cite it.
OUTSIDE_SPEC = re.compile("SPEC" + r"\s*\u00a7")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
TEXT_SUFFIXES = {".cc", ".h", ".py", ".md", ".proto", ".txt", ".sh", ".cmake", ".json", ".mjs",
                 ".js", ".html", ".csv", ".toml", ".cfg", ""}


def anchor_of(title):
    """GitHub's anchor for a heading's text."""
    title = re.sub(r"`([^`]*)`", r"\1", title)
    title = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", title)
    slug = title.strip().lower()
    slug = re.sub(r"[^\w\- ]", "", slug)
    return slug.replace(" ", "-")


def anchors_in(page):
    """Every anchor of a markdown page, duplicates numbered as GitHub does."""
    seen = {}
    anchors = set()
    in_code = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            in_code = not in_code
            continue
        match = HEADING.match(line)
        if in_code or not match:
            continue
        slug = anchor_of(match.group(2))
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        anchors.add(slug if count == 0 else f"{slug}-{count}")
    return anchors


def tracked_files(root):
    out = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], check=True,
                         capture_output=True).stdout
    for name in out.decode().split("\0"):
        if name and pathlib.PurePath(name).suffix in TEXT_SUFFIXES:
            yield name


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default=pathlib.Path(__file__).resolve().parent.parent,
                        type=pathlib.Path, help="the repository (default: this script's)")
    args = parser.parse_args()
    root = args.root
    pages = {}
    broken = []
    checked = 0
    for name in tracked_files(root):
        path = root / name
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if OUTSIDE_SPEC.search(line):
                broken.append(f"{name}:{number}: cites a specification outside the repository; "
                              "cite a section of docs/ instead")
            cited = [(m.group(1), m.group(2)) for m in CITATION.finditer(line)]
            if name.startswith("docs/"):
                for m in RELATIVE.finditer(line):
                    if m.group(1) is None and m.group(2) is None:
                        continue
                    target = m.group(1)[:-3] if m.group(1) else pathlib.PurePath(name).stem
                    cited.append((target, m.group(2)))
            for page_name, anchor in cited:
                checked += 1
                page = root / "docs" / f"{page_name}.md"
                if not page.is_file():
                    broken.append(f"{name}:{number}: docs/{page_name}.md does not exist")
                    continue
                if anchor is None:
                    continue
                if page not in pages:
                    pages[page] = anchors_in(page)
                if anchor not in pages[page]:
                    broken.append(f"{name}:{number}: docs/{page_name}.md has no section #{anchor}")
    for line in broken:
        print(line)
    print(f"doc_links: {checked} references to docs/ checked, {len(broken)} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
