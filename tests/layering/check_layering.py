#!/usr/bin/python3
"""The layering test (ARCHITECTURE.md, STYLE.md habits 1 and 12).

Reads every #include of the product code (formats/ features/ terrain/ pipeline/ inspect/
cli/) and every target_link_libraries of their CMakeLists.txt (and the top-level one), and
fails, naming the file, the line and the rule, on:
  - an include against the layer order cli -> inspect -> pipeline -> terrain -> features ->
    formats (a folder may include itself and the folders below it);
  - a quoted include that is not rooted at the repository root in a product folder, or names
    no file;
  - a third-party header outside its one home: Embree only in terrain/raycaster.cc, HDF5 and
    toml++ only in formats/, OpenMP only in pipeline/, inspect/ and
    terrain/terrain_fitter.cc (the fitter's loop over placements);
  - an include cycle between folders;
  - a target_link_libraries item not preceded by PUBLIC, PRIVATE or INTERFACE.

Usage: check_layering.py REPO_ROOT     exit 0 when clean, 1 with one line per violation
       check_layering.py --self-test   runs the checker on a scratch tree with one defect of
                                       each kind and checks every message (exit 0 when right)
"""

import os
import re
import sys
import tempfile

# Bottom to top: a folder may include itself and the folders before it.
LAYERS = ["formats", "features", "terrain", "pipeline", "inspect", "cli"]
RANK = {name: k for k, name in enumerate(LAYERS)}
SOURCE_SUFFIXES = (".h", ".hpp", ".cc", ".cpp", ".inc")

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def third_party_home(header):
    """(library, rule text, predicate on the including file's path) for a wrapped C/C++
    library's header, or None for any other header."""
    if header.startswith("embree3/"):
        return ("Embree", "only terrain/raycaster.cc",
                lambda path: path == "terrain/raycaster.cc")
    if header in ("H5Cpp.h", "hdf5.h") or re.fullmatch(r"H5[A-Za-z0-9_]*\.h", header):
        return ("HDF5", "only formats/", lambda path: path.startswith("formats/"))
    if header.startswith("toml++/"):
        return ("toml++", "only formats/", lambda path: path.startswith("formats/"))
    if header == "omp.h":
        return ("OpenMP", "only pipeline/, inspect/ and terrain/terrain_fitter.cc",
                lambda path: path.startswith(("pipeline/", "inspect/"))
                or path == "terrain/terrain_fitter.cc")
    return None


def product_sources(root):
    """Paths (relative to root, '/'-separated, sorted) of the product source files."""
    paths = []
    for layer in LAYERS:
        for directory, subdirs, files in os.walk(os.path.join(root, layer)):
            subdirs.sort()
            for name in files:
                if name.endswith(SOURCE_SUFFIXES):
                    full = os.path.join(directory, name)
                    paths.append(os.path.relpath(full, root).replace(os.sep, "/"))
    return sorted(paths)


def check_includes(root):
    """Violations of the include rules, and the folder graph {from: {to: (path, line)}}."""
    problems = []
    edges = {}
    for path in product_sources(root):
        folder = path.split("/", 1)[0]
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
        for number, text in enumerate(lines, start=1):
            m = INCLUDE.match(text)
            if not m:
                continue
            quote, header = m.group(1), m.group(2).strip()
            closing = ">" if quote == "<" else '"'
            where = f"{path}:{number}: #include {quote}{header}{closing}"
            target = header.split("/", 1)[0] if "/" in header else None
            if target in RANK:
                if not os.path.isfile(os.path.join(root, header)):
                    problems.append(f"{where}: no such file {header} (rule: includes name "
                                    "files rooted at the repository root)")
                if target != folder:
                    edges.setdefault(folder, {}).setdefault(target, (path, number))
                    if RANK[target] > RANK[folder]:
                        problems.append(
                            f"{where}: {folder}/ may not include {target}/ (rule: layer order "
                            f"{' -> '.join(reversed(LAYERS))}; a folder includes itself and "
                            "folders below it)")
                continue
            if quote == '"':
                problems.append(f"{where}: not rooted at the repository root in a product "
                                "folder (rule: quoted includes are formats/... through cli/...)")
                continue
            home = third_party_home(header)
            if home is not None and not home[2](path):
                problems.append(f"{where}: {home[0]} header outside its home (rule: {home[0]} "
                                f"headers in {home[1]})")
    return problems, edges


def folder_cycles(edges):
    """Include cycles between folders: one simple cycle per strongly connected component of
    more than one folder (Tarjan), as lists of folders [a, b, ..., a]."""
    index, low, stack, on_stack, components = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, {})):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(set(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)

    cycles = []
    for component in components:
        start = min(component, key=lambda name: RANK[name])
        # Depth-first search for a path back to `start` inside the component.
        path, seen = [start], {start}

        def extend(v):
            for w in sorted(edges.get(v, {}), key=lambda name: RANK[name]):
                if w == start:
                    return True
                if w in component and w not in seen:
                    seen.add(w)
                    path.append(w)
                    if extend(w):
                        return True
                    path.pop()
            return False

        if extend(start):
            cycles.append(path + [start])
    return cycles


LINK_KEYWORDS = ("PUBLIC", "PRIVATE", "INTERFACE")


def cmake_calls(text, command):
    """(line, arguments) of every call of `command` in CMake source text (comments dropped)."""
    lines = [re.sub(r"#.*", "", line) for line in text.splitlines()]
    clean = "\n".join(lines)
    for m in re.finditer(r"\b" + command + r"\s*\(", clean):
        depth, end = 1, m.end()
        while end < len(clean) and depth > 0:
            depth += {"(": 1, ")": -1}.get(clean[end], 0)
            end += 1
        yield clean.count("\n", 0, m.start()) + 1, clean[m.end():end - 1].split()


def check_links(root):
    problems = []
    for folder in [""] + LAYERS:
        relative = (folder + "/" if folder else "") + "CMakeLists.txt"
        full = os.path.join(root, relative)
        if not os.path.isfile(full):
            continue
        with open(full, encoding="utf-8") as f:
            text = f.read()
        for line, args in cmake_calls(text, "target_link_libraries"):
            if len(args) < 2:
                continue
            if args[1] not in LINK_KEYWORDS:
                problems.append(f"{relative}:{line}: target_link_libraries({args[0]} "
                                f"{args[1]} ...): {args[1]} is linked without PUBLIC or PRIVATE "
                                "(rule: every link says PUBLIC or PRIVATE)")
    return problems


def check(root):
    problems, edges = check_includes(root)
    for cycle in folder_cycles(edges):
        hops = ", ".join(f"{edges[a][b][0]}:{edges[a][b][1]} includes {b}/"
                         for a, b in zip(cycle, cycle[1:]))
        problems.append(f"{edges[cycle[0]][cycle[1]][0]}:{edges[cycle[0]][cycle[1]][1]}: include "
                        f"cycle between folders {' -> '.join(cycle)} ({hops}) (rule: no include "
                        "cycle between folders)")
    return problems + check_links(root)


def self_test():
    """The checker on a scratch tree: a clean tree gives nothing; then one defect of each kind,
    each with its exact message."""
    failures = []
    with tempfile.TemporaryDirectory(prefix="mocapforge-layering-") as root:
        def write(path, text):
            os.makedirs(os.path.dirname(os.path.join(root, path)), exist_ok=True)
            with open(os.path.join(root, path), "w", encoding="utf-8") as f:
                f.write(text)

        for layer in LAYERS:
            write(f"{layer}/{layer}.h", "#pragma once\n#include <vector>\n")
        write("formats/h5.cc", '#include "formats/formats.h"\n#include <H5Cpp.h>\n')
        write("formats/config.cc", "#include <toml++/toml.h>\n")
        write("terrain/raycaster.cc", '#include "features/features.h"\n#include <embree3/rtcore.h>\n')
        write("pipeline/loop.cc", '#include "terrain/terrain.h"\n#include <omp.h>\n')
        write("inspect/loop.cc", '#include "formats/formats.h"\n#  include <omp.h>\n')
        write("cli/main.cc", '#include "inspect/inspect.h"\n#include "cli/cli.h"\n')
        write("CMakeLists.txt", "add_library(x STATIC x.cc)\n"
              "target_link_libraries(x # a comment\n  PUBLIC y\n  PRIVATE z)\n")
        write("formats/CMakeLists.txt", "target_link_libraries(mocapforge_formats PRIVATE HDF5::HDF5)\n")
        clean = check(root)
        if clean:
            failures.append("clean tree reported: " + "; ".join(clean))

        defects = [
            ("features/up.cc", '#include <string>\n#include "inspect/inspect.h"\n',
             'features/up.cc:2: #include "inspect/inspect.h": features/ may not include '
             "inspect/ (rule: layer order cli -> inspect -> pipeline -> terrain -> features -> "
             "formats; a folder includes itself and folders below it)"),
            ("formats/missing.cc", '#include "formats/nothing.h"\n',
             'formats/missing.cc:1: #include "formats/nothing.h": no such file formats/nothing.h '
             "(rule: includes name files rooted at the repository root)"),
            ("features/relative.cc", '#include "skeleton.h"\n',
             'features/relative.cc:1: #include "skeleton.h": not rooted at the repository root in '
             "a product folder (rule: quoted includes are formats/... through cli/...)"),
            ("terrain/other.cc", "#include <embree3/rtcore.h>\n",
             "terrain/other.cc:1: #include <embree3/rtcore.h>: Embree header outside its home "
             "(rule: Embree headers in only terrain/raycaster.cc)"),
            ("pipeline/h5.cc", "#include <H5Ppublic.h>\n",
             "pipeline/h5.cc:1: #include <H5Ppublic.h>: HDF5 header outside its home (rule: "
             "HDF5 headers in only formats/)"),
            ("features/profile.cc", "#include <toml++/toml.h>\n",
             "features/profile.cc:1: #include <toml++/toml.h>: toml++ header outside its home "
             "(rule: toml++ headers in only formats/)"),
            ("terrain/omp.cc", "#include <omp.h>\n",
             "terrain/omp.cc:1: #include <omp.h>: OpenMP header outside its home (rule: OpenMP "
             "headers in only pipeline/, inspect/ and terrain/terrain_fitter.cc)"),
            ("pipeline/CMakeLists.txt",
             "target_link_libraries(mocapforge_pipeline PUBLIC a)\n"
             "target_link_libraries(mocapforge_pipeline\n  OpenMP::OpenMP_CXX)\n",
             "pipeline/CMakeLists.txt:2: target_link_libraries(mocapforge_pipeline "
             "OpenMP::OpenMP_CXX ...): OpenMP::OpenMP_CXX is linked without PUBLIC or PRIVATE "
             "(rule: every link says PUBLIC or PRIVATE)"),
        ]
        for path, text, expected in defects:
            write(path, text)
            got = check(root)
            if got != [expected]:
                failures.append(f"{path}: expected [{expected}]\n  got {got}")
            os.remove(os.path.join(root, path))

        # A cycle: formats/ including cli/ closes formats <- ... <- cli.
        write("formats/up.cc", '#include "cli/cli.h"\n')
        got = check(root)
        cycle = ("formats/up.cc:1: include cycle between folders formats -> cli -> inspect -> "
                 "formats (formats/up.cc:1 includes cli/, cli/main.cc:1 includes inspect/, "
                 "inspect/loop.cc:1 includes formats/) (rule: no include cycle between folders)")
        upward = ('formats/up.cc:1: #include "cli/cli.h": formats/ may not include cli/ (rule: '
                  "layer order cli -> inspect -> pipeline -> terrain -> features -> formats; a "
                  "folder includes itself and folders below it)")
        if got != [upward, cycle]:
            failures.append(f"cycle: expected [{upward}, {cycle}]\n  got {got}")
    for f in failures:
        print("self-test FAILED: " + f)
    print(f"self-test: {'FAILED' if failures else 'ok'} ({len(defects) + 2} cases)")
    return 1 if failures else 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print("usage: check_layering.py REPO_ROOT | --self-test", file=sys.stderr)
        return 2
    root = argv[1]
    problems = check(root)
    for p in problems:
        print(p)
    sources = len(product_sources(root))
    print(f"layering: {len(problems)} violation(s) in {sources} product source files")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
