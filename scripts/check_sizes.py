#!/usr/bin/env python3
"""Size limits of the product code (ARCHITECTURE.md): no file over 900 lines, no function
over 150 lines (from its signature to its closing brace). Prints one line per breach,
`file:line: function Name is N lines (limit 150)`, and exits 1 when there is any.

  scripts/check_sizes.py [REPO_ROOT] [--report]    --report also lists the 15 longest functions

Functions are found by a small scanner, not a compiler: comments, strings and character
literals are blanked, then every `{` outside a function body whose head (the text since the
previous `;`, `{` or `}`) has a parameter list `(...)` and is not a control statement
opens a function. Lambdas and local classes count as part of the function they are in."""
import pathlib
import re
import sys

PRODUCT = ["formats", "features", "terrain", "pipeline", "inspect", "cli"]
MAX_FILE_LINES = 900
MAX_FUNCTION_LINES = 150
SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^()]*$|\bextern\s*\"C\"\s*$")
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|return)\b")


def blank(text):
    """Comments, string and character literals replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return "".join(out)


def functions(text):
    """(name, first line, line count) of every function body in the file."""
    src = blank(text)
    line_of = [0] * (len(src) + 1)
    line = 1
    for k, ch in enumerate(src):
        line_of[k] = line
        if ch == "\n":
            line += 1
    found, stack, head_start = [], [], 0   # stack: "scope", "func", "other"
    for k, ch in enumerate(src):
        if ch in ";":
            head_start = k + 1
        elif ch == "{":
            in_function = "func" in stack
            head = src[head_start:k]
            kind = "other"
            if not in_function:
                flat = " ".join(head.split())
                if SCOPE.search(flat) or flat.startswith("extern"):
                    kind = "scope"
                elif "(" in flat and not CONTROL.match(flat) and not flat.endswith("="):
                    kind = "func"
            if kind == "func":
                m = re.search(r"([~\w:]+)\s*\((?:[^()]|\([^()]*\))*\)[^()]*$", head)
                name = m.group(1) if m else "?"
                first = head_start + len(head) - len(head.lstrip())
                stack.append(("func", name, line_of[first]))
            else:
                stack.append((kind, None, 0))
            head_start = k + 1
        elif ch == "}":
            if stack:
                kind, name, first = stack.pop()
                if kind == "func" and "func" not in [s[0] for s in stack]:
                    found.append((name, first, line_of[k] - first + 1))
            head_start = k + 1
    return found


def main(argv):
    root = pathlib.Path(next((a for a in argv[1:] if not a.startswith("--")), "."))
    breaches, all_functions = [], []
    for folder in PRODUCT:
        for path in sorted((root / folder).rglob("*")):
            if path.suffix not in (".cc", ".h"):
                continue
            rel = path.relative_to(root)
            text = path.read_text(encoding="utf-8", errors="replace")
            lines = text.count("\n")
            if lines > MAX_FILE_LINES:
                breaches.append(f"{rel}:1: file is {lines} lines (limit {MAX_FILE_LINES})")
            for name, first, count in functions(text):
                all_functions.append((count, f"{rel}:{first}", name))
                if count > MAX_FUNCTION_LINES:
                    breaches.append(f"{rel}:{first}: function {name} is {count} lines "
                                    f"(limit {MAX_FUNCTION_LINES})")
    for b in breaches:
        print(b)
    if "--report" in argv:
        for count, where, name in sorted(all_functions, reverse=True)[:15]:
            print(f"  {count:4d} {where} {name}")
    print(f"check_sizes: {len(all_functions)} functions, {len(breaches)} over the limits")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
