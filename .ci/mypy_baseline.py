"""Run mypy and compare its errors with a checked-in baseline (``make typecheck``).

Usage: ``python .ci/mypy_baseline.py BASELINE -- MYPY [ARGS...]``.

Each error is keyed by ``path: [code] message`` (no line number, so that edits which
only move code keep their entry). Exit 0 when mypy's errors are exactly the baseline's
(counted with multiplicity); exit 1 and print the difference when mypy found an error
that is not listed (fix it) or a listed one no longer occurs (delete its line, so that
the list only shrinks). Lines of the baseline that are blank or start with ``#`` are
comments.
"""

from __future__ import annotations

import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

_ERROR = re.compile(
    r"^(?P<path>[^:]+):(?P<line>\d+):(?:\d+:)? error: (?P<msg>.*?)\s+\[(?P<code>[a-z-]+)\]$"
)


def _key(m: re.Match[str]) -> str:
    """Return the baseline key of one parsed error line."""
    return f"{m['path']}: [{m['code']}] {m['msg']}"


def main(argv: list[str]) -> int:
    """Run the mypy command line after ``--`` and compare with the baseline file."""
    if len(argv) < 3 or argv[1] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    baseline = Path(argv[0])
    expected = Counter(
        line.strip()
        for line in baseline.read_text(encoding="utf-8").splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    )
    cmd = [*argv[2:], "--no-error-summary", "--no-pretty", "--show-error-codes"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode not in (0, 1):
        print(proc.stdout + proc.stderr, file=sys.stderr)
        print(f"mypy failed to run (exit {proc.returncode})", file=sys.stderr)
        return 1
    found: Counter[str] = Counter()
    where: dict[str, list[str]] = {}
    for line in proc.stdout.splitlines():
        if ": note: " in line or not line.strip():
            continue
        m = _ERROR.match(line)
        if m is None:
            print(f"unparsed mypy output: {line}", file=sys.stderr)
            return 1
        found[_key(m)] += 1
        where.setdefault(_key(m), []).append(f"{m['path']}:{m['line']}")
    new = found - expected
    gone = expected - found
    for key, n in sorted(new.items()):
        print(f"new mypy error ({n}x, at {', '.join(where[key])}): {key}")
    for key, n in sorted(gone.items()):
        print(f"fixed, delete from {baseline} ({n}x): {key}")
    total = sum(found.values())
    if new or gone:
        print(f"mypy: {total} errors; the baseline lists {sum(expected.values())}")
        return 1
    print(f"mypy: {total} errors, all listed in {baseline}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
