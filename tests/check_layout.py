"""Checks the shape of the source tree (docs/ARCHITECTURE.md); exits 1 naming each violation.

1. The dependency rule. Every `#include "..."` in kernels/ and host/ is written from the
   repository root and points one way (an include into a module not listed for the includer
   is a violation):
       kernels/core <- kernels/contact, kernels/neighbor <- kernels/loops
       host/common <- host/engine <- host/io <- host/scene, host/analysis <- host/run <- host/cli
   host/engine may use every kernels module, host/common and the modules above it kernels/core;
   host/cli uses no kernels at all. tests/ and perf/ may include anything.
2. No source file over 600 lines (kernels/, host/, tests/, perf/: C++, Python, shell).
3. No function over 80 lines (C++ and Python in kernels/, host/, tests/, perf/) unless the
   comment right above it (or, in Python, its docstring) says why, with the words "Long:".
Usage: /usr/bin/python3 tests/check_layout.py [ROOT]
"""
import ast
import os
import re
import sys

KERNELS = {"kernels/core", "kernels/contact", "kernels/neighbor", "kernels/loops"}
ALLOWED = {
    "kernels/core": {"kernels/core"},
    "kernels/contact": {"kernels/core", "kernels/contact"},
    "kernels/neighbor": {"kernels/core", "kernels/neighbor"},
    "kernels/loops": KERNELS,
    "host/common": {"host/common", "kernels/core"},
    "host/engine": {"host/engine", "host/common"} | KERNELS,
    "host/io": {"host/io", "host/engine", "host/common", "kernels/core"},
    "host/scene": {"host/scene", "host/io", "host/engine", "host/common", "kernels/core"},
    "host/analysis": {"host/analysis", "host/engine", "host/common", "kernels/core"},
    "host/run": {"host/run", "host/scene", "host/analysis", "host/io", "host/engine",
                 "host/common", "kernels/core"},
    "host/cli": {"host/cli", "host/run", "host/scene", "host/analysis", "host/io", "host/engine",
                 "host/common"},
}
SOURCE_DIRS = ("kernels", "host", "tests", "perf")
MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 80
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def sources(root, suffixes):
    for top in SOURCE_DIRS:
        for folder, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [d for d in dirs if d not in ("data", "results", "__pycache__")]
            for name in sorted(files):
                if name.endswith(suffixes):
                    path = os.path.join(folder, name)
                    yield os.path.relpath(path, root), path


def module_of(rel):
    parts = rel.split("/")
    return "/".join(parts[:2]) if len(parts) > 2 else None


def check_includes(root, problems):
    for rel, path in sources(root, (".h", ".cpp")):
        own = module_of(rel)
        for number, line in enumerate(open(path, encoding="utf-8"), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            where = f"{rel}:{number}: #include \"{target}\""
            if target.startswith(("kernels/", "host/")):
                if not os.path.isfile(os.path.join(root, target)):
                    problems.append(f"{where}: no such file")
                    continue
                if own in ALLOWED and module_of(target) not in ALLOWED[own]:
                    problems.append(f"{where}: {own} may not include {module_of(target)} "
                                    f"(allowed: {', '.join(sorted(ALLOWED[own]))})")
            elif own in ALLOWED:
                if not os.path.isfile(os.path.join(os.path.dirname(path), target)):
                    problems.append(f"{where}: not found beside the file")
                else:
                    problems.append(f"{where}: write it from the repository root "
                                    f"(\"{module_of(rel)}/{target}\")")


def check_file_lengths(root, problems):
    for rel, path in sources(root, (".h", ".cpp", ".py", ".sh")):
        n = sum(1 for _ in open(path, encoding="utf-8"))
        if n > MAX_FILE_LINES:
            problems.append(f"{rel}: {n} lines (at most {MAX_FILE_LINES}): split it")


def strip_code(line):
    line = re.sub(r'"([^"\\]|\\.)*"', '""', line)
    line = re.sub(r"'([^'\\]|\\.)*'", "''", line)
    return re.sub(r"//.*", "", line)


CONTROL = re.compile(r"^\s*(\}\s*)?(if|for|while|switch|else|do|try|catch)\b")
FUNCTION_HEAD = re.compile(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->\s*[\w:<>,\s*&]+)?\s*$")


def cpp_functions(path):
    """(first line, last line, name line) of the outermost function bodies, found by braces: a
    `{` closes a function head when the code before it ends in `)` (or a constructor's
    initialiser list) and is not a control statement, a lambda or an aggregate."""
    lines = open(path, encoding="utf-8").read().split("\n")
    code = [strip_code(l) for l in lines]
    stack, found, in_block_comment = [], [], False
    for n, line in enumerate(code):
        if "/*" in line or in_block_comment:
            in_block_comment = "*/" not in line.split("/*")[-1] if "/*" in line else "*/" not in line
            continue
        for k, ch in enumerate(line):
            if ch == "{":
                before = line[:k]
                head = before.strip() or (code[n - 1].strip() if n else "")
                text = " ".join(c.strip() for c in code[max(0, n - 6):n]) + " " + before
                is_function = (bool(FUNCTION_HEAD.search(head)) or re.search(r"\)\s*:\s*\w+[({]", text)
                               is not None and not head.endswith(("=", ",")))
                is_function = is_function and not CONTROL.match(head) and "](" not in head \
                    and not re.search(r"\]\s*\([^)]*\)\s*(mutable)?\s*(->[^{]*)?$", head)
                stack.append((n, is_function))
            elif ch == "}" and stack:
                start, is_function = stack.pop()
                if is_function and not any(f for _, f in stack):
                    found.append((start, n))
    return lines, found


def has_reason(lines, start):
    k = start
    while k >= 0 and not lines[k].lstrip().startswith(("//", "#")) and k > start - 8:
        if lines[k].strip() == "" or lines[k].rstrip().endswith(";") or lines[k].strip() == "}":
            break
        k -= 1
    while k >= 0 and lines[k].lstrip().startswith("//"):
        if "Long:" in lines[k]:
            return True
        k -= 1
    return False


def check_cpp_functions(root, problems):
    for rel, path in sources(root, (".h", ".cpp")):
        lines, found = cpp_functions(path)
        for start, end in found:
            length = end - start + 1
            if length > MAX_FUNCTION_LINES and not has_reason(lines, start):
                problems.append(f"{rel}:{start + 1}: a function of {length} lines (at most "
                                f"{MAX_FUNCTION_LINES} without a 'Long:' comment saying why)")


def check_python_functions(root, problems):
    for rel, path in sources(root, (".py",)):
        tree = ast.parse(open(path, encoding="utf-8").read(), rel)
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                doc = ast.get_docstring(node) or ""
                if length > MAX_FUNCTION_LINES and "Long:" not in doc:
                    problems.append(f"{rel}:{node.lineno}: function {node.name} has {length} "
                                    f"lines (at most {MAX_FUNCTION_LINES} without 'Long:' in its "
                                    "docstring saying why)")


def main(root):
    problems = []
    check_includes(root, problems)
    check_file_lengths(root, problems)
    check_cpp_functions(root, problems)
    check_python_functions(root, problems)
    for p in problems:
        print(p)
    print(f"check_layout: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else
                  os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
