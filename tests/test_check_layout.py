"""The layout checker (tests/check_layout.py) finds each kind of violation on a small tree made
here, and passes the same tree once the violations are gone: a checker that always passed would
make the rule it enforces in CI (docs/ARCHITECTURE.md) mean nothing."""
import os
import subprocess
import sys
import tempfile
import unittest

CHECKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_layout.py")


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def function(name, body_lines, reason=None):
    head = f"// Long: {reason}\n" if reason else "// What it does.\n"
    body = "".join(f"  x += {k};\n" for k in range(body_lines))
    return f"{head}inline int {name}(int x) {{\n{body}  return x;\n}}\n"


def clean_tree(root):
    write(root, "kernels/core/vec3.h", "#pragma once\nstruct Vec3 {};\n")
    write(root, "kernels/contact/law.h", '#pragma once\n#include "kernels/core/vec3.h"\n')
    write(root, "host/engine/engine.h", '#pragma once\n#include "kernels/contact/law.h"\n')
    write(root, "host/cli/main.cpp", '#include "host/engine/engine.h"\nint main() { return 0; }\n')
    write(root, "host/engine/long.h", function("table", 90, reason="a data table, one row a line"))


def run_checker(root):
    r = subprocess.run([sys.executable, CHECKER, root], capture_output=True, text=True)
    return r.returncode, r.stdout


class CheckLayout(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = self.dir.name
        clean_tree(self.root)

    def tearDown(self):
        self.dir.cleanup()

    def assert_finds(self, rel, text, words):
        write(self.root, rel, text)
        code, out = run_checker(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn(words, out)

    def test_a_clean_tree_passes(self):
        code, out = run_checker(self.root)
        self.assertEqual(code, 0, out)
        self.assertIn("0 problem(s)", out)

    def test_an_include_against_the_rule(self):
        self.assert_finds("kernels/core/bad.h", '#include "host/engine/engine.h"\n',
                          "kernels/core may not include host/engine")

    def test_the_command_line_reaching_into_the_kernels(self):
        self.assert_finds("host/cli/other.cpp", '#include "kernels/core/vec3.h"\n',
                          "host/cli may not include kernels/core")

    def test_contact_laws_and_neighbour_search_stay_apart(self):
        write(self.root, "kernels/neighbor/cells.h", "#pragma once\n")
        self.assert_finds("kernels/contact/law2.h", '#include "kernels/neighbor/cells.h"\n',
                          "kernels/contact may not include kernels/neighbor")

    def test_an_include_written_relative_to_the_file(self):
        self.assert_finds("kernels/contact/rel.h", '#include "law.h"\n',
                          "write it from the repository root")

    def test_an_include_of_a_missing_file(self):
        self.assert_finds("host/engine/x.cpp", '#include "host/engine/gone.h"\n', "no such file")

    def test_a_file_over_600_lines(self):
        self.assert_finds("host/engine/big.cpp", "int x;\n" * 601, "601 lines (at most 600)")

    def test_a_long_function_without_a_reason(self):
        self.assert_finds("host/engine/f.h", function("f", 90), "a function of 93 lines")

    def test_a_long_python_function_without_a_reason(self):
        body = "".join(f"    x += {k}\n" for k in range(85))
        self.assert_finds("perf/tool.py", f"def f(x):\n{body}    return x\n",
                          "function f has 87 lines")


if __name__ == "__main__":
    unittest.main()
