#!/usr/bin/env python3
"""Checks, or rewrites, the command outputs that README.md and docs/ quote.

A fenced block is checked when every `$ COMMAND` line in it runs `build/exmo …`, `curl …` or
`echo $?`. The lines after a command, up to the next `$ ` line or the block's end, are what it
must print (standard output and error together):
- a line `...` stands for any number of lines;
- a line ending in `...` stands for any line that begins with what precedes the `...`.
A command ending in `\\` goes on on the next line. `build/exmo serve` starts the server for the
rest of its block, on a free port that stands in for the port written. CITATION.cff's version
is checked against `exmo --version` the same way.

  tools/docs_check.py --build build            # check; exit 1 and a diff when a quote is stale
  tools/docs_check.py --build build --write    # rewrite the stale quotes from the binary
"""
import argparse
import difflib
import os
import pathlib
import re
import shlex
import socket
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ["README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").rglob("*.md"))]
LINKED = ["examples", "machines", "docs", "schema"]  # what commands read, by relative paths
TIMEOUT = 120  # s, per command


def runnable(command):
    return command.startswith(("build/exmo ", "curl ")) or command == "echo $?"


def matches(expected, actual):
    """Whether the actual lines are what the expected lines, with their ellipses, describe."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head.strip() == "...":
        return any(matches(rest, actual[k:]) for k in range(len(actual) + 1))
    if not actual:
        return False
    line = actual[0]
    same = line.startswith(head[:-3]) if head.endswith("...") else line == head
    return same and matches(rest, actual[1:])


def rewritten(expected, actual):
    """The expected lines brought up to date, keeping their ellipses where they still fit."""
    stripped = [line.strip() for line in expected]
    if "..." not in stripped:
        if len(expected) != len(actual):
            return actual
        return [e if e.endswith("...") and a.startswith(e[:-3]) else a
                for e, a in zip(expected, actual)]
    first = stripped.index("...")
    last = len(expected) - 1 - stripped[::-1].index("...")
    head, tail = expected[:first], expected[last + 1:]
    new_tail = actual[len(actual) - len(tail):] if tail else []
    return actual[: len(head)] + expected[first: last + 1] + new_tail


class Session:
    """The commands of one block: a shell-less run of each, a server while the block lasts."""

    def __init__(self, workdir):
        self.workdir = workdir
        self.last_code = 0
        self.server = None
        self.port = None
        self.written_port = None

    def port_free(self, text):
        if self.written_port is None:
            return text
        return re.sub(rf"\b{self.written_port}\b", str(self.port), text)

    def port_written(self, text):
        if self.written_port is None:
            return text
        return re.sub(rf"\b{self.port}\b", str(self.written_port), text)

    def run(self, command):
        if command == "echo $?":
            return [str(self.last_code)]
        args = shlex.split(command, comments=True)
        if args[:2] == ["build/exmo", "serve"]:
            return self.serve(args)
        args = shlex.split(self.port_free(command), comments=True)
        done = subprocess.run(args, cwd=self.workdir, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, timeout=TIMEOUT, text=True)
        self.last_code = done.returncode
        return [self.port_written(line) for line in done.stdout.rstrip("\n").split("\n")] \
            if done.stdout else []

    def serve(self, args):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            self.port = probe.getsockname()[1]
        written = args[args.index("--port") + 1] if "--port" in args else "8080"
        self.written_port = int(written)
        if "--port" in args:
            args[args.index("--port") + 1] = str(self.port)
        else:
            args += ["--port", str(self.port)]
        self.server = subprocess.Popen(args, cwd=self.workdir, stdout=subprocess.PIPE,
                                       stderr=subprocess.STDOUT, text=True)
        first = self.server.stdout.readline().rstrip("\n")
        return [self.port_written(first)]

    def close(self):
        if self.server:
            self.server.terminate()
            self.server.wait(timeout=10)


def blocks(lines):
    """(start, end) line indexes of the fenced blocks' contents."""
    start = None
    for k, line in enumerate(lines):
        if line.startswith("```"):
            if start is None:
                start = k + 1
            else:
                yield start, k
                start = None


def commands(body):
    """(command, first line of its output, end of its output) for each `$ ` line of a block."""
    found = []  # [command, its `$` line, the line after its continuations]
    k = 0
    while k < len(body):
        if body[k].startswith("$ "):
            at = k
            command = body[k][2:]
            while command.endswith("\\") and k + 1 < len(body):
                k += 1
                command = command[:-1] + " " + body[k].strip()
            found.append((command, at, k + 1))
        k += 1
    return [(command, first, found[i + 1][1] if i + 1 < len(found) else len(body))
            for i, (command, _, first) in enumerate(found)]


def check_file(path, workdir, write):
    text = (ROOT / path).read_text()
    lines = text.split("\n")
    stale = []
    for start, end in reversed(list(blocks(lines))):
        body = lines[start:end]
        found = commands(body)
        if not found or not all(runnable(c) for c, _, _ in found):
            continue
        session = Session(workdir)
        new_body = list(body)
        try:
            outputs = []
            for command, first, last in found:
                expected = body[first:last]
                while expected and not expected[-1].strip():
                    expected.pop()
                outputs.append((first, first + len(expected), expected, session.run(command)))
        finally:
            session.close()
        for first, last, expected, actual in reversed(outputs):
            if matches(expected, actual):
                continue
            line = start + first + 1
            stale.append(f"{path}:{line}: the quoted output differs from the binary's:\n" +
                         "\n".join(difflib.unified_diff(expected, actual, "quoted", "actual",
                                                        lineterm="")))
            new_body[first:last] = rewritten(expected, actual)
        lines[start:end] = new_body
    if write and stale:
        (ROOT / path).write_text("\n".join(lines))
    return stale


def check_citation(build, write):
    """CITATION.cff's version is the binary's."""
    version = subprocess.run([str(build / "exmo"), "--version"], stdout=subprocess.PIPE,
                             text=True, check=True).stdout.split()[-1]
    path = ROOT / "CITATION.cff"
    text = path.read_text()
    quoted = re.search(r"^version: (.*)$", text, re.M)
    if quoted and quoted.group(1) == version:
        return []
    if write:
        path.write_text(re.sub(r"^version: .*$", f"version: {version}", text, flags=re.M))
    return [f"CITATION.cff: version {quoted.group(1) if quoted else '(none)'} is not the "
            f"binary's {version}"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", required=True, help="the build folder holding exmo")
    parser.add_argument("--write", action="store_true", help="rewrite the stale quotes")
    parser.add_argument("files", nargs="*", default=DOCS, help="markdown files, from the root")
    options = parser.parse_args()
    build = pathlib.Path(options.build).resolve()
    if not (build / "exmo").exists():
        sys.exit(f"docs_check: {build / 'exmo'} does not exist: build exmo first")
    stale = []
    with tempfile.TemporaryDirectory(prefix="exmo-docs-") as workdir:
        os.symlink(build, pathlib.Path(workdir) / "build")
        for name in LINKED:
            os.symlink(ROOT / name, pathlib.Path(workdir) / name)
        for path in options.files:
            stale += check_file(path, workdir, options.write)
    stale += check_citation(build, options.write)
    for report in stale:
        print(report)
    if stale and not options.write:
        count = f"1 quoted output is" if len(stale) == 1 else f"{len(stale)} quoted outputs are"
        print(f"docs_check: {count} stale; `make docs` rewrites them")
        return 1
    if stale:
        print(f"docs_check: rewrote {len(stale)} quoted output{'s' if len(stale) != 1 else ''}")
    else:
        print("docs_check: every quoted output matches the binary")
    return 0


if __name__ == "__main__":
    sys.exit(main())
