#!/usr/bin/env python3
"""check_rooms.py on small planted trees: it passes a tree that keeps the rules and names the
file, line and rule of each include that breaks them."""

import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import check_rooms  # noqa: E402

GRAPH = ["core=", "mapping=core", "robots=core", "policy=mapping,robots"]


def plant(root: pathlib.Path, files: dict) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


class CheckRoomsTest(unittest.TestCase):
    def run_check(self, files: dict):
        with tempfile.TemporaryDirectory() as folder:
            root = pathlib.Path(folder)
            plant(root, files)
            return check_rooms.check(root, check_rooms.parse_graph(GRAPH))

    def test_a_tree_that_keeps_the_rules_passes(self):
        violations = self.run_check({
            "core/pose.h": "#pragma once\n",
            "mapping/map.h": '#include "core/pose.h"\n',
            "policy/nav.cpp": '#include "mapping/map.h"\n#include "core/pose.h"\n#include <vector>\n',
            "tests/policy/nav_test.cpp": '#include "tests/mapping/fake.h"\n#include "policy/nav.h"\n',
            "tests/mapping/fake.h": '#include "mapping/map.h"\n',
            "cli/main.cpp": '#include "policy/nav.h"\n#include "cli/context.h"\n',
        })
        self.assertEqual(violations, [])

    def test_a_room_that_includes_a_room_above_it_is_named_with_its_line(self):
        violations = self.run_check({
            "core/pose.h": "#pragma once\n",
            "policy/nav.h": "#pragma once\n",
            "core/bad.cpp": '#include "core/pose.h"\n\n#include "policy/nav.h"\n',
        })
        self.assertEqual(len(violations), 1)
        self.assertTrue(violations[0].startswith("core/bad.cpp:3: core/ may not include policy/"),
                        violations[0])

    def test_sibling_rooms_and_their_tests_stay_apart(self):
        violations = self.run_check({
            "mapping/map.h": "#pragma once\n",
            "robots/robot.cpp": '#include "mapping/map.h"\n',
            "tests/mapping/map_test.cpp": '#include "tests/robots/fake_robot.h"\n',
            "tests/robots/fake_robot.h": "#pragma once\n",
        })
        self.assertEqual(sorted(v.split(":")[0] for v in violations),
                         ["robots/robot.cpp", "tests/mapping/map_test.cpp"])

    def test_a_forbidden_folder_of_an_allowed_room_is_named(self):
        with tempfile.TemporaryDirectory() as folder:
            root = pathlib.Path(folder)
            plant(root, {"robots/robot.h": "", "robots/sim/world.h": "",
                         "policy/nav.cpp": '#include "robots/robot.h"\n#include "robots/sim/world.h"\n'})
            violations = check_rooms.check(root, check_rooms.parse_graph(GRAPH),
                                           check_rooms.parse_forbidden(["policy=robots/sim"]))
        self.assertEqual(len(violations), 1)
        self.assertTrue(violations[0].startswith("policy/nav.cpp:2: policy/ may not include robots/sim/"),
                        violations[0])

    def test_an_unknown_dependency_is_refused(self):
        with self.assertRaises(ValueError):
            check_rooms.parse_graph(["policy=mapping"])

    def test_the_command_exits_non_zero_on_a_violation(self):
        with tempfile.TemporaryDirectory() as folder:
            root = pathlib.Path(folder)
            plant(root, {"core/a.cpp": '#include "policy/b.h"\n', "policy/b.h": ""})
            status = check_rooms.main(["--root", str(root)] + [f"--room={r}" for r in GRAPH])
            self.assertEqual(status, 1)


if __name__ == "__main__":
    unittest.main()
