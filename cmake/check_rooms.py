#!/usr/bin/env python3
"""The house's room rules, checked over every #include in the tree.

A room (core, mapping, robots, policy, app, eval) may include its own headers and those of the
rooms it links (the DEPS of its gnm_room() call, followed transitively). CMake passes that graph
as `--room NAME=DEP,DEP` arguments so the link lines stay the one source of truth. Around the
rooms:
  - tests/<room>/ follows <room>: it may include what <room> may, and the test helpers of those
    rooms (tests/<dep>/) and tests/support/;
  - tests/e2e/, cli/, bench/ and fuzz/ sit on top and may include any room.
An #include "x/..." whose x is a folder of the tree but not allowed is a violation, reported as
file:line with the rule it breaks. `--forbid ROOM=PATH` keeps a room out of part of an allowed
one (policy/ never sees the simulator, robots/sim/, where ground truth lives); the exit status is the number of violations (capped at 100).
"""

import argparse
import pathlib
import re
import sys
from typing import Dict, List, Set

INCLUDE = re.compile(r'^\s*#\s*include\s+"([A-Za-z0-9_]+)/([^"]*)"')
SOURCE_SUFFIXES = {".h", ".hpp", ".cpp", ".cc"}
# Folders above every room: they may include any room (and their own folder).
TOP_FOLDERS = ["cli", "bench", "fuzz", "tests/e2e"]
SKIPPED_FOLDERS = {"build", "examples", "docs", "scripts", "cmake", ".git"}


def parse_graph(room_args: List[str]) -> Dict[str, Set[str]]:
    """`NAME=DEP,DEP` strings to each room's direct dependencies."""
    graph: Dict[str, Set[str]] = {}
    for arg in room_args:
        name, _, deps = arg.partition("=")
        if not name:
            raise ValueError(f"--room {arg!r}: expected NAME=DEP,DEP")
        graph[name] = {dep for dep in deps.split(",") if dep}
    for name, deps in graph.items():
        unknown = deps - graph.keys()
        if unknown:
            raise ValueError(f"room {name} depends on unknown rooms {sorted(unknown)}")
    return graph


def reachable(graph: Dict[str, Set[str]], room: str) -> Set[str]:
    """The room and every room it links, directly or through another."""
    seen = {room}
    stack = [room]
    while stack:
        for dep in graph[stack.pop()]:
            if dep not in seen:
                seen.add(dep)
                stack.append(dep)
    return seen


def allowed_prefixes(graph: Dict[str, Set[str]]) -> Dict[str, Set[str]]:
    """Each checked folder (relative to the root) to the include prefixes it may use."""
    rooms = set(graph)
    rules: Dict[str, Set[str]] = {}
    for room in graph:
        allowed = reachable(graph, room)
        rules[room] = set(allowed)
        rules[f"tests/{room}"] = allowed | {f"tests/{dep}" for dep in allowed} | {"tests/support"}
    everything = rooms | {f"tests/{room}" for room in rooms} | {"tests/support"}
    for folder in TOP_FOLDERS:
        rules[folder] = everything | {folder}
    rules["tests/support"] = everything
    return rules


def include_prefix(first: str, rest: str) -> str:
    """The folder an include names: `tests/mapping/x.h` is tests/mapping, `core/x.h` is core."""
    if first == "tests":
        return "tests/" + rest.split("/", 1)[0]
    return first


def owning_folder(relative: pathlib.PurePosixPath, rules: Dict[str, Set[str]]) -> str:
    """The longest rule folder that holds the file, or '' for files outside every rule."""
    parts = relative.parts
    for depth in (2, 1):
        folder = "/".join(parts[:depth])
        if len(parts) > depth and folder in rules:
            return folder
    return ""


def parse_forbidden(forbid_args: List[str]) -> Dict[str, List[str]]:
    """`ROOM=PATH` strings to each room's forbidden include paths."""
    forbidden: Dict[str, List[str]] = {}
    for arg in forbid_args:
        room, _, path = arg.partition("=")
        if not room or not path:
            raise ValueError(f"--forbid {arg!r}: expected ROOM=PATH")
        forbidden.setdefault(room, []).append(path.rstrip("/") + "/")
    return forbidden


def check(root: pathlib.Path, graph: Dict[str, Set[str]],
          forbidden: Dict[str, List[str]] = None) -> List[str]:
    """Every include in the tree that breaks the rules, as 'file:line: message'."""
    rules = allowed_prefixes(graph)
    forbidden = forbidden or {}
    tree_folders = {path.name for path in root.iterdir() if path.is_dir()}
    violations = []
    for path in sorted(root.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        relative = pathlib.PurePosixPath(path.relative_to(root).as_posix())
        if relative.parts[0] in SKIPPED_FOLDERS or relative.parts[0].startswith("build"):
            continue
        folder = owning_folder(relative, rules)
        if not folder:
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
            match = INCLUDE.match(line)
            if not match or match.group(1) not in tree_folders:
                continue
            path_included = f"{match.group(1)}/{match.group(2)}"
            barred = [p for p in forbidden.get(folder, []) if path_included.startswith(p)]
            if barred:
                violations.append(f"{relative}:{number}: {folder}/ may not include {barred[0]} "
                                  f"(kept out by the room rules): {line.strip()}")
                continue
            prefix = include_prefix(match.group(1), match.group(2))
            if prefix in rules[folder] or prefix == folder:
                continue
            violations.append(
                f"{relative}:{number}: {folder}/ may not include {prefix}/ "
                f"(it may use: {', '.join(sorted(rules[folder]))}): {line.strip()}")
    return violations


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=pathlib.Path, required=True, help="the repository root")
    parser.add_argument("--room", action="append", default=[], metavar="NAME=DEP,DEP",
                        help="a room and the rooms it links (repeat for each room)")
    parser.add_argument("--forbid", action="append", default=[], metavar="ROOM=PATH",
                        help="a folder a room may not include although it may use its room")
    args = parser.parse_args(argv)
    try:
        graph = parse_graph(args.room)
        forbidden = parse_forbidden(args.forbid)
    except ValueError as error:
        print(f"check_rooms: {error}", file=sys.stderr)
        return 2
    violations = check(args.root, graph, forbidden)
    for violation in violations:
        print(violation)
    if violations:
        print(f"check_rooms: {len(violations)} include(s) break the room rules", file=sys.stderr)
    else:
        print(f"check_rooms: every include keeps to the rooms ({', '.join(sorted(graph))})")
    return min(len(violations), 100)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
