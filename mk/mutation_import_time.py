"""Check the mutants mutmut 3 cannot activate: the ledger's part schemas, built once.

mutmut swaps a mutant in when a function is called, but ``gam.ledger`` builds
``PART_TEXT_SCHEMA = _text_schema()`` and ``PART_SCHEMA = _typed_schema()`` once per process
(on first use, :func:`gam.ledger.part_schemas`) and keeps them: a builder's mutant is active
only if it already was when the process read its first part, which mutmut does not arrange (they
"survived" as long as the schemas were built at import). This script, run after
``make mutants`` (it needs mutmut's ``mutants/`` copy), activates each of them in turn,
rebuilds both schemas with it, rebinds the module's constants and runs ``tests/test_ledger.py``
in this one process. It prints one line per mutant (``killed``, ``survived`` or
``import-error``: the package would not import with it) after a control run with no mutant,
which must pass, and the totals (book/notes/mutation.md).

    python mk/mutation_import_time.py [mutants]
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
from pathlib import Path

BUILDERS = ("_text_schema", "_typed_schema")


def _run_tests() -> int:
    import pytest

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        return int(pytest.main(["-x", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
                                "tests/test_ledger.py"]))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0] if argv else "mutants").resolve()
    source = (root / "gam" / "ledger.py").read_text()
    names = [f"gam.ledger.{m}" for b in BUILDERS
             for m in re.findall(rf"^def (x_{b}__mutmut_\d+)\(", source, flags=re.M)]
    os.chdir(root)
    sys.path.insert(0, str(root))
    from gam import ledger

    original = (ledger.PART_TEXT_SCHEMA, ledger.PART_SCHEMA)
    if _run_tests() != 0:
        print("the ledger tests fail without a mutant; nothing to compare", file=sys.stderr)
        return 1
    counts = {"killed": 0, "survived": 0, "import-error": 0}
    for name in names:
        os.environ["MUTANT_UNDER_TEST"] = name
        try:
            ledger.PART_TEXT_SCHEMA, ledger.PART_SCHEMA = ledger._text_schema(), ledger._typed_schema()
        except Exception:            # noqa: BLE001 - any failure here would stop the import
            verdict = "import-error"
        else:
            verdict = "survived" if _run_tests() == 0 else "killed"
        finally:
            os.environ.pop("MUTANT_UNDER_TEST", None)
            ledger.PART_TEXT_SCHEMA, ledger.PART_SCHEMA = original
        counts[verdict] += 1
        print(name, verdict, flush=True)
    print(", ".join(f"{v} {n}" for v, n in counts.items()), f"of {len(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
