"""``python tests/helpers/count_checks.py [FOLDER] [-v]``: the checks a test tree makes.

Counted with ast, never run: ``assert`` statements, ``pytest.raises``/``pytest.warns``,
and calls of functions named ``assert_*``, ``check_*`` or ``expect_*`` (numpy's
``assert_allclose``, ``assert_levels``, ...). A change to the suite that only moves or
speeds up tests keeps these numbers (and ``pytest --collect-only -q``'s count).
"""

from __future__ import annotations

import ast
import sys
from collections import Counter
from pathlib import Path


def _name(func) -> str:
    if isinstance(func, ast.Attribute):
        return func.attr
    return func.id if isinstance(func, ast.Name) else ""


def count(path: Path) -> Counter:
    """The checks in one file."""
    checks = Counter()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Assert):
            checks["assert"] += 1
        elif isinstance(node, ast.Call):
            name = _name(node.func)
            if name in ("raises", "warns"):
                checks["raises"] += 1
            elif name.startswith(("assert_", "check_", "expect_")):
                checks["calls"] += 1
    return checks


def main(argv: list[str]) -> int:
    root = Path(next((a for a in argv if not a.startswith("-")), "tests"))
    total = Counter()
    for path in sorted(root.rglob("*.py")):
        if any(part.startswith(".") for part in path.relative_to(root).parts):
            continue  # tests/.three, tests/.node
        checks = count(path)
        total += checks
        if "-v" in argv:
            print(f"{path.relative_to(root)}: {dict(checks)}")
    print(
        f"assert {total['assert']}, raises {total['raises']}, check calls {total['calls']}, "
        f"all {sum(total.values())}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
