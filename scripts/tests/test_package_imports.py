#!/usr/bin/python3
"""The gnm_tools package and its entry points: how they import each other.

    /usr/bin/python3 scripts/tests/test_package_imports.py [-v]

Every module of gnm_tools imports; the import graph inside the package (every import statement,
at module level or in a function, read with ast) has no cycle; no module imports an entry point
of scripts/; training and evaluation load without torch (their main sets the OpenMP wait
policy, which must happen before torch is imported); each entry point is only its docstring,
imports and a call of main(). A few seconds; run from anywhere (ctest calls it).
"""

import ast
import importlib
import os
import subprocess
import sys
import unittest
from typing import Dict, List, Optional, Set

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.dirname(HERE)
PACKAGE = "gnm_tools"
PACKAGE_DIR = os.path.join(SCRIPTS, PACKAGE)
sys.path.insert(0, SCRIPTS)


def package_modules() -> List[str]:
    """Dotted names of the package and of every module in it."""
    names = [PACKAGE]
    for entry in sorted(os.listdir(PACKAGE_DIR)):
        if entry.endswith(".py") and entry != "__init__.py":
            names.append(f"{PACKAGE}.{entry[:-3]}")
    return names


def entry_points() -> List[str]:
    """The programs in scripts/ (every .py file beside the package)."""
    return sorted(e[:-3] for e in os.listdir(SCRIPTS) if e.endswith(".py"))


def module_path(name: str) -> str:
    if name == PACKAGE:
        return os.path.join(PACKAGE_DIR, "__init__.py")
    return os.path.join(PACKAGE_DIR, name.split(".", 1)[1] + ".py")


def imported_names(path: str, module: str) -> Set[str]:
    """Every dotted name an import statement of the file names, relative imports resolved;
    for ``from X import a``, both X and X.a (a may be a module or an attribute of X)."""
    with open(path, "r", encoding="utf-8") as f:
        tree = ast.parse(f.read(), path)
    package = module if module == PACKAGE else module.rsplit(".", 1)[0]
    names: Set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            names.add(source)
            names.update(f"{source}.{alias.name}" for alias in node.names)
    return names


def import_graph() -> Dict[str, Set[str]]:
    """module -> the package modules it imports (the package itself for its own attributes)."""
    modules = set(package_modules())
    graph = {}
    for m in sorted(modules):
        targets = set()
        for name in imported_names(module_path(m), m):
            if name in modules:
                targets.add(name)
            elif name.startswith(PACKAGE + ".") and name.rsplit(".", 1)[0] in modules:
                targets.add(name.rsplit(".", 1)[0])    # an attribute of that module
        targets.discard(m)
        graph[m] = targets
    return graph


def find_cycle(graph: Dict[str, Set[str]]) -> Optional[List[str]]:
    """A cycle [a, b, ..., a] of the directed graph, or None (depth-first search)."""
    state: Dict[str, int] = {}                 # 1: on the current path, 2: done
    path: List[str] = []

    def visit(node: str) -> Optional[List[str]]:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


class PackageImports(unittest.TestCase):
    def test_every_module_imports(self):
        for name in package_modules():
            with self.subTest(module=name):
                importlib.import_module(name)

    def test_the_import_graph_has_no_cycle(self):
        cycle = find_cycle(import_graph())
        self.assertIsNone(cycle, "import cycle in gnm_tools: " + " -> ".join(cycle or []))

    def test_the_cycle_finder_names_a_cycle(self):
        graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
        self.assertEqual(find_cycle(graph), ["a", "b", "c", "a"])
        self.assertIsNone(find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}))

    def test_no_module_imports_an_entry_point(self):
        programs = set(entry_points())
        for name in package_modules():
            tops = {n.split(".")[0] for n in imported_names(module_path(name), name)}
            with self.subTest(module=name):
                self.assertEqual(tops & programs, set(),
                                 f"{name} imports scripts/ programs; their logic belongs in "
                                 f"{PACKAGE}")

    def test_training_and_evaluation_load_without_torch(self):
        code = ("import sys; import gnm_tools.training, gnm_tools.evaluation; "
                "print('torch' in sys.modules)")
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              cwd=SCRIPTS, timeout=120)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stdout.strip(), "False",
                         "torch imported at load time: --omp-wait would come too late")

    def test_entry_points_are_thin(self):
        """Docstring, imports and `if __name__ == "__main__":` -- the logic is in gnm_tools."""
        for program in entry_points():
            path = os.path.join(SCRIPTS, program + ".py")
            with open(path, "r", encoding="utf-8") as f:
                body = ast.parse(f.read(), path).body
            with self.subTest(program=program):
                self.assertTrue(body and isinstance(body[0], ast.Expr) and
                                isinstance(body[0].value, ast.Constant), "no docstring")
                for node in body[1:]:
                    main_guard = (isinstance(node, ast.If) and
                                  ast.unparse(node.test) == "__name__ == '__main__'")
                    self.assertTrue(isinstance(node, (ast.Import, ast.ImportFrom)) or
                                    main_guard, f"line {node.lineno}: {ast.unparse(node)[:60]}")
                froms = [n.module for n in body if isinstance(n, ast.ImportFrom)]
                self.assertTrue(froms and all(m.startswith(PACKAGE + ".") for m in froms),
                                f"imports {froms}; expected main from {PACKAGE}")


if __name__ == "__main__":
    unittest.main()
