#!/usr/bin/python3
"""The docs-commands test: every `mocapforge ...` command line of the code blocks of README.md
and docs/*.md runs, and none is a usage error.

A command line is a line of a fenced (```) or indented code block whose first word is
`mocapforge`, `build/mocapforge` or `$ mocapforge` (a trailing `\\` joins the next line). Each
runs with the binary under test, in a temporary directory holding a copy of samples/ and the
dataset of one demo build (`mocapforge build samples/demo.toml`, made first), so verify, stats,
render and report have something to read. The test fails when a command exits 2 (usage or
config error: an unknown command or option, a missing argument) or is killed by a signal;
other exit codes are the command's business (a missing file is 3).

Inline code spans of the prose that start with `mocapforge ` run too (a span may cross a line
break); they are mentions, often fragments (`mocapforge label`), so they fail only on an
argument the program does not expect (`mocapforge terrain fit CONFIG`: "fit" is no command),
or a signal, and one whose placeholder has no mapping is reported skipped.

Synopsis lines run with every optional part: `[--json]` becomes `--json`, `a|b|c` in the
command words runs each of a, b and c, `train|val|all` as an option value takes `train`.
Placeholders (CONFIG.toml, FILE.bvh, DATASET_DIR, `-j N`, ...) are mapped to sample
equivalents (PLACEHOLDERS, OPTION_VALUES below); an upper-case word that is not mapped is a
failure, so a new placeholder is mapped here or its line is marked.

Marking a line that needs other input (printed as "skipped: LINE (REASON)", never silent):
  - a trailing comment `# docs-test: skip (REASON)` on the line;
  - a line `<!-- docs-test: skip REASON -->` right before the code block (the whole block).

Usage: check_docs_commands.py BINARY REPO_ROOT [DOC.md ...]   (default: README.md, docs/*.md)
       check_docs_commands.py --self-test BINARY REPO_ROOT
"""

import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

PROGRAM_WORDS = ("mocapforge", "build/mocapforge")
SKIP_COMMENT = re.compile(r"#\s*docs-test:\s*skip\b\s*\(?(.*?)\)?\s*$")
SKIP_BLOCK = re.compile(r"^\s*<!--\s*docs-test:\s*skip\b\s*(.*?)\s*-->\s*$")
SHELL_OPERATORS = {"|", "||", "&&", ";", "&", ">", ">>", "<", "2>", "2>&1", "&>"}
TIMEOUT_S = 600

# Placeholders of the docs and what they stand for in the temporary directory (after the
# demo build; the demo's clip ids are cmu-01_01_excerpt and cmu-01_01_excerpt~mirror).
PLACEHOLDERS = {
    "FILE.bvh": "samples/cmu/01_01_excerpt.bvh",
    "CONFIG.toml": "samples/demo.toml",
    "CONFIG": "samples/demo.toml",
    "OUT.h5": "fk.h5",
    "DATASET_DIR": "out/demo",
    "DATASET": "out/demo",
    "OUT_DIR": "out/demo",
    "OUT": "out/demo",
    "OTHER_DIR": "out/demo",
    "PART_DIR...": "out/demo/part-0-of-1",
    "ID": "cmu-01_01_excerpt",
    "FILE.svg": "clip.svg",
    "MOTION.bvh...": "samples/cmu/01_01_excerpt.bvh",
    "WORK": "work/demo",
    "COMMAND": "inspect",
    "OUT/part-I-of-N": "out/demo/part-0-of-1",
    "OUT/part-*": "out/demo/part-0-of-1",
    "OUT/part-*-of-N": "out/demo/part-0-of-1",
    "DIR/ID.svg": "renders/cmu-01_01_excerpt.svg",
    "WORK/config.toml": "work/demo/config.toml",
}
# Placeholders after an option: (option, placeholder) -> value.
OPTION_VALUES = {
    ("-j", "N"): "2",
    ("--threads", "N"): "2",
    ("--partition", "I/N"): "0/1",
    ("--profile", "P"): "auto",
    ("--velocity", "V"): "0.3",
    ("--height", "H"): "0.05",
    ("--min-duration", "S"): "0.05",
    ("--split", "S"): "train",
    ("--max-renders", "N"): "2",
    ("--variant", "K"): "0",
    ("--partitions", "N"): "3",
    ("--sbatch-option", "OPT"): "--time=01:00:00",
    ("--renders", "DIR"): "renders",
    ("--report-json", "FILE"): "out/demo/report.json",
    ("-o", "DIR"): "generated",
    ("--out", "DIR"): "generated",
    ("--seed", "S"): "7",
    ("--count", "N"): "2",
    ("--cells", "C"): "16",
    ("--cell-size", "M"): "0.1",
}
# The usage errors that fail an inline mention: a command, option or argument the program does
# not know (CLI11's messages).
INLINE_USAGE = re.compile(r"was not expected|A subcommand is required")
PLACEHOLDER_WORD = re.compile(r"^[A-Z][A-Z0-9_]*(\.[a-z0-9]+)?(\.\.\.)?$|^[A-Z]/[A-Z]$")


class Command:
    def __init__(self, doc, line, text, skip=None, inline=False):
        self.doc, self.line, self.text, self.skip, self.inline = doc, line, text, skip, inline

    def where(self):
        return f"{self.doc}:{self.line}"


def code_lines(path):
    """(line number, text, block skip reason or None) of every line of a fenced or indented
    code block."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    out = []
    fence = None          # the open fence's characters
    in_indented = False   # inside an indented code block
    block_skip = None     # the skip reason of the current block
    pending_skip = None   # a skip marker waiting for the next block
    previous_blank = True
    for number, text in enumerate(lines, start=1):
        stripped = text.strip()
        if fence is not None:
            if stripped.startswith(fence):
                fence = None
            else:
                out.append((number, text, block_skip))
            continue
        marker = SKIP_BLOCK.match(text)
        if marker:
            pending_skip = marker.group(1) or "marked in the doc"
            in_indented, previous_blank = False, False
            continue
        if stripped.startswith(("```", "~~~")):
            fence, block_skip, pending_skip, in_indented = stripped[:3], pending_skip, None, False
            continue
        indented = text.startswith(("    ", "\t"))
        if indented and stripped and (previous_blank or in_indented):
            if not in_indented:
                block_skip, pending_skip, in_indented = pending_skip, None, True
            out.append((number, text, block_skip))
            previous_blank = False
            continue
        if stripped:  # prose ends a block and drops a marker not followed by one
            in_indented, pending_skip = False, None
        previous_blank = not stripped
    return out


def extract(path, relative):
    """The command lines of one markdown file."""
    commands, pending = [], None
    for number, text, block_skip in code_lines(path):
        line = text.strip()
        if pending is not None:
            start, joined, skip = pending
            joined += " " + line.rstrip("\\").strip()
            if line.endswith("\\"):
                pending = (start, joined, skip)
            else:
                commands.append(Command(relative, start, joined, skip))
                pending = None
            continue
        if line.startswith("$ "):
            line = line[2:].lstrip()
        first = line.split(" ", 1)[0]
        if first not in PROGRAM_WORDS:
            continue
        if line.endswith("\\"):
            pending = (number, line.rstrip("\\").strip(), block_skip)
        else:
            commands.append(Command(relative, number, line, block_skip))
    return commands


def extract_inline(path, relative):
    """The `mocapforge ...` inline code spans of the prose (code blocks blanked out): mentions,
    often fragments (`mocapforge label`, `mocapforge inspect --profile`), so only an argument
    the program does not expect fails them (INLINE_USAGE), not a missing one."""
    in_code = {number for number, _, _ in code_lines(path)}
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    prose = "\n".join("" if k in in_code or SKIP_BLOCK.match(t) or t.strip().startswith(("```", "~~~"))
                      else t for k, t in enumerate(lines, start=1))
    commands = []
    for m in re.finditer(r"`([^`]+)`", prose):
        text = " ".join(m.group(1).split())
        if text.split(" ", 1)[0] in PROGRAM_WORDS and " " in text:
            commands.append(Command(relative, prose.count("\n", 0, m.start()) + 1, text,
                                    inline=True))
    return commands


def strip_comment(text):
    """(command text, trailing shell comment or '')."""
    quote = None
    for k, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (k == 0 or text[k - 1].isspace()):
            return text[:k].rstrip(), text[k:]
    return text, ""


def expand(words):
    """Synopsis words -> argument lists: optional groups included, command alternatives each,
    option-value alternatives the first."""
    flat = []
    for w in words:
        w = w.strip("[]")
        if w:
            flat.append(w)
    # `[the options of build]`: a reference to a table, not arguments.
    text = " ".join(flat)
    text = text.replace("the options of build", "")
    flat = text.split()
    variants = [[]]
    for k, w in enumerate(flat):
        if "|" in w and not w.startswith("-") and (k == 0 or not flat[k - 1].startswith("-")):
            variants = [v + [alt] for v in variants for alt in w.split("|")]
        elif "|" in w:
            variants = [v + [w.split("|")[0]] for v in variants]
        else:
            variants = [v + [w] for v in variants]
    return variants


def map_placeholders(args):
    """(arguments with placeholders replaced, unmapped placeholders)."""
    out, unmapped = [], []
    for k, a in enumerate(args):
        option = args[k - 1] if k > 0 else None
        if (option, a) in OPTION_VALUES:
            out.append(OPTION_VALUES[(option, a)])
        elif a in PLACEHOLDERS:
            out.append(PLACEHOLDERS[a])
        elif PLACEHOLDER_WORD.match(a) or re.search(r"\b[A-Z]{2,}\b", a.split("=")[-1]):
            unmapped.append(a)
            out.append(a)
        else:
            out.append(a)
    return out, unmapped


def prepare(repo_root, binary, tmp):
    """A copy of samples/ and one demo build in `tmp`; None, or why it failed."""
    shutil.copytree(os.path.join(repo_root, "samples"), os.path.join(tmp, "samples"))
    os.makedirs(os.path.join(tmp, "renders"))
    r = subprocess.run([binary, "build", "samples/demo.toml", "-q"], cwd=tmp, capture_output=True,
                       text=True, stdin=subprocess.DEVNULL, timeout=TIMEOUT_S)
    if r.returncode != 0:
        return f"demo build exited {r.returncode}: {r.stderr.strip()}"
    r = subprocess.run([binary, "render", "samples/demo.toml", "--clip", "cmu-01_01_excerpt", "-o",
                        "renders/cmu-01_01_excerpt.svg"], cwd=tmp, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL, timeout=TIMEOUT_S)
    if r.returncode != 0:
        return f"demo render exited {r.returncode}: {r.stderr.strip()}"
    return None


def run_commands(commands, binary, tmp):
    """Runs every command; prints one line each; returns (run, skipped, failures)."""
    run, skipped, failures = 0, 0, []
    for c in commands:
        text, comment = strip_comment(c.text)
        m = SKIP_COMMENT.search(comment)
        if m:
            c.skip = m.group(1).strip() or "marked in the doc"
        if c.skip is not None:
            print(f"skipped: {text} ({c.skip}) [{c.where()}]")
            skipped += 1
            continue
        try:
            words = shlex.split(text)
        except ValueError as e:
            failures.append(f"{c.where()}: {c.text}: cannot split the line: {e}")
            continue
        for k, w in enumerate(words):
            if w in SHELL_OPERATORS:
                words = words[:k]  # the mocapforge part of a pipeline or a redirect
                break
        for args in expand(words[1:]):
            args, unmapped = map_placeholders(args)
            shown = "mocapforge " + " ".join(shlex.quote(a) for a in args)
            if unmapped and c.inline:
                print(f"skipped: {c.text} (inline mention with placeholder {', '.join(unmapped)}) "
                      f"[{c.where()}]")
                skipped += 1
                continue
            if unmapped:
                failures.append(f"{c.where()}: {c.text}: placeholder {', '.join(unmapped)} has no "
                                "sample equivalent: map it in tests/docs/check_docs_commands.py "
                                "or mark the line (# docs-test: skip (reason))")
                continue
            try:
                r = subprocess.run([binary] + args, cwd=tmp, capture_output=True, text=True,
                                   stdin=subprocess.DEVNULL, timeout=TIMEOUT_S)
                code, err = r.returncode, r.stderr.strip()
            except subprocess.TimeoutExpired:
                code, err = None, f"no exit within {TIMEOUT_S} s"
            run += 1
            first_error = err.splitlines()[0] if err else ""
            if code == 2 and c.inline and not INLINE_USAGE.search(err):
                print(f"ok (exit 2, an inline fragment: {first_error}): {shown} [{c.where()}]")
            elif code == 2:
                failures.append(f"{c.where()}: {c.text}\n  ran: {shown}\n  exit 2 (usage error): "
                                f"{first_error}")
            elif code is None or code < 0:
                why = err if code is None else f"killed by signal {-code}"
                failures.append(f"{c.where()}: {c.text}\n  ran: {shown}\n  {why}")
            else:
                print(f"ok (exit {code}): {shown} [{c.where()}]")
    return run, skipped, failures


def check(binary, repo_root, docs, doc_root=None):
    """Runs the command lines of `docs` (shown relative to doc_root, default repo_root)."""
    commands = []
    for doc in docs:
        relative = os.path.relpath(doc, doc_root or repo_root)
        commands += extract(doc, relative) + extract_inline(doc, relative)
    with tempfile.TemporaryDirectory(prefix="mocapforge-docs-") as tmp:
        problem = prepare(repo_root, binary, tmp)
        if problem:
            return 0, 0, [problem]
        return run_commands(commands, binary, tmp)


def report(run, skipped, failures):
    for f in failures:
        print("FAILED: " + f)
    print(f"docs-commands: {run} run, {skipped} skipped, {len(failures)} failed")
    return 1 if failures else 0


def self_test(binary, repo_root):
    """A scratch doc with good lines, a renamed command, an unknown option, a marked line, a
    marked block, an unmapped placeholder, an inline fragment and an inline renamed command
    (across a line break): exactly the bad ones must fail."""
    with tempfile.TemporaryDirectory(prefix="mocapforge-docs-self-") as d:
        doc = os.path.join(d, "scratch.md")
        with open(doc, "w", encoding="utf-8") as f:
            f.write("# Scratch\n\n```\n"
                    "mocapforge inspect FILE.bvh [--json]\n"
                    "mocapforge inspekt FILE.bvh\n"
                    "build/mocapforge verify DATASET_DIR --no-such-option\n"
                    "mocapforge ingest YOUR_CAPTURES.toml  # docs-test: skip (needs your captures)\n"
                    "mocapforge stats NEW_PLACEHOLDER\n"
                    "```\n\n<!-- docs-test: skip needs a cluster -->\n```sh\n"
                    "mocapforge nonsense\n```\n\n    $ mocapforge inspect \\\n"
                    "        FILE.bvh --json\n\nProse: `mocapforge label` labels, not `mocapforge "
                    "terrain\nfit CONFIG`.\n")
        run, skipped, failures = check(binary, repo_root, [doc], doc_root=d)
    expected = [
        "scratch.md:5: mocapforge inspekt FILE.bvh\n  ran: mocapforge inspekt "
        "samples/cmu/01_01_excerpt.bvh\n  exit 2 (usage error): A subcommand is required",
        "scratch.md:6: build/mocapforge verify DATASET_DIR --no-such-option\n  ran: mocapforge "
        "verify out/demo --no-such-option\n  exit 2 (usage error): The following argument was not "
        "expected: --no-such-option",
        "scratch.md:8: mocapforge stats NEW_PLACEHOLDER: placeholder NEW_PLACEHOLDER has no sample "
        "equivalent: map it in tests/docs/check_docs_commands.py or mark the line (# docs-test: "
        "skip (reason))",
        "scratch.md:19: mocapforge terrain fit CONFIG\n  ran: mocapforge terrain fit "
        "samples/demo.toml\n  exit 2 (usage error): The following argument was not expected: "
        "samples/demo.toml",
    ]
    problems = []
    if failures != expected:
        problems.append("failures:\n" + "\n".join(failures) + "\nexpected:\n" + "\n".join(expected))
    if (run, skipped) != (6, 2):
        problems.append(f"{run} run and {skipped} skipped, expected 6 and 2")
    for p in problems:
        print("self-test FAILED: " + p)
    print(f"self-test: {'FAILED' if problems else 'ok'}")
    return 1 if problems else 0


def main(argv):
    if len(argv) == 4 and argv[1] == "--self-test":
        return self_test(os.path.abspath(argv[2]), argv[3])
    if len(argv) < 3:
        print("usage: check_docs_commands.py BINARY REPO_ROOT [DOC.md ...] | --self-test BINARY "
              "REPO_ROOT", file=sys.stderr)
        return 2
    binary, repo_root = os.path.abspath(argv[1]), os.path.abspath(argv[2])
    docs = [os.path.abspath(p) for p in argv[3:]] or (
        [os.path.join(repo_root, "README.md")] + sorted(glob.glob(os.path.join(repo_root, "docs", "*.md"))))
    return report(*check(binary, repo_root, docs))


if __name__ == "__main__":
    sys.exit(main(sys.argv))
