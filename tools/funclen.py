#!/usr/bin/env python3
"""funclen.py -- lines per function in C files, longest first.

    python3 tools/funclen.py [-n N] [--over L] FILE.c...

A function is a definition at file scope: a line at column 0 that opens a
brace block, whose header (the lines since the previous top-level
statement) has a parenthesis.  Its length runs from the first header line
to the closing brace at column 0, both included.  Prints "lines file:line
name"; with --over L, prints only functions longer than L and exits 1 when
there are any.
"""
import re
import sys


def functions(path):
    """Yield (name, first line, length) of each function defined in path."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    start = None          # first line of the current top-level header
    in_comment = False
    i = 0
    while i < len(lines):
        s = lines[i]
        code = s
        if in_comment:
            if "*/" not in s:
                i += 1
                continue
            code = s.split("*/", 1)[1]
            in_comment = False
        code = re.sub(r"/\*.*?\*/", "", code)
        if "/*" in code:
            code = code.split("/*", 1)[0]
            in_comment = True
        code = code.split("//", 1)[0]
        if start is None and code and not code[0].isspace() and not code.startswith("#") \
                and code.strip() and code.strip() != "}":
            start = i
        if start is not None and code.startswith("{"):
            header = " ".join(lines[start:i])
            names = [x for x in re.findall(r"(\w+)\s*\(", header) if not x.startswith("__")]
            end = i + 1
            while end < len(lines) and not lines[end].startswith("}"):
                end += 1
            if names and "=" not in header.split("(", 1)[0]:
                yield names[0], start + 1, end - start + 1
            start = None
            i = end + 1
            continue
        if start is not None and (code.rstrip().endswith(";") or code.startswith("}")):
            start = None
        i += 1


def main(argv):
    n, over, files = 20, None, []
    it = iter(argv)
    for a in it:
        if a == "-n":
            n = int(next(it))
        elif a == "--over":
            over = int(next(it))
        else:
            files.append(a)
    rows = [(ln, f, at, name) for f in files for name, at, ln in functions(f)]
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    if over is not None:
        rows = [r for r in rows if r[0] > over]
    else:
        rows = rows[:n]
    for ln, f, at, name in rows:
        print("%4d %s:%d %s" % (ln, f, at, name))
    return 1 if over is not None and rows else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
