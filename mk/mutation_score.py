"""Print the mutation score per module from mutmut's results (mutants/**/*.py.meta).

Score = detected / checked: detected = killed + timeout (a mutant that makes the tests hang is
caught too, as mutmut's own badge counts it); checked = every mutant with a result, except the
ones skipped by a pragma. Survivors and mutants no selected test reaches ("no tests") count
against the score. Modules with no results yet (not run) are left out.

    python mk/mutation_score.py [mutants]
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

try:
    # mutmut's own table from exit code to status, so the two never disagree
    from mutmut.stats import status_by_exit_code
except ImportError:                      # reading results without mutmut installed
    _STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests",
               34: "skipped", 36: "timeout", 37: "caught by type check", 24: "timeout",
               -24: "timeout", 152: "timeout", 255: "timeout", -11: "segfault", -9: "segfault",
               2: "check was interrupted by user", None: "not checked"}

    def _status(code):
        return _STATUS.get(code, "suspicious")
else:
    def _status(code):
        return status_by_exit_code[code]


def module_counts(meta: Path) -> Counter:
    codes = json.loads(meta.read_text())["exit_code_by_key"]
    return Counter(_status(c) for c in codes.values())


def score_line(name: str, c: Counter) -> str:
    checked = sum(c.values()) - c["not checked"] - c["skipped"]
    detected = c["killed"] + c["timeout"]
    pct = f"{100 * detected / checked:5.1f} %" if checked else "    – "
    return (f"{name:34s} {detected:5d} / {checked:<5d} {pct}   survived {c['survived']:4d}  "
            f"no tests {c['no tests']:3d}  timeout {c['timeout']:3d}  other "
            f"{c['suspicious'] + c['segfault'] + c['caught by type check']:3d}  "
            f"not checked {c['not checked']}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0] if argv else "mutants")
    metas = sorted(root.rglob("*.py.meta"))
    if not metas:
        print(f"no mutmut results under {root}/ (run `make mutants` first)", file=sys.stderr)
        return 1
    total = Counter()
    print(f"{'module':34s} detected / checked  score")
    for meta in metas:
        c = module_counts(meta)
        if sum(c.values()) == c["not checked"]:
            continue
        total += c
        name = meta.relative_to(root).as_posix().removesuffix(".py.meta").replace("/", ".")
        print(score_line(name, c))
    print(score_line("total", total))
    return 0


if __name__ == "__main__":
    sys.exit(main())
