"""Rewrite the generated blocks of docs/regressor.md: ``python tools/update_regressor_docs.py``.

Blocks sit between ``<!-- BEGIN GENERATED: name -->`` and ``<!-- END GENERATED: name -->``;
``tests/test_paper.py`` asserts the committed file equals what this writes.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "regressor.md"


def blocks() -> dict[str, str]:
    """Name → generated Markdown of every block."""
    from scara_pin.study import eq15
    from scara_pin.study import regressor_report as rr

    return {
        "erratum": eq15.erratum_markdown(),
        "reading": eq15.reading_markdown(),
        "measured": rr.measured_markdown(),
    }


def render(text: str, generated: dict[str, str]) -> str:
    """``text`` with the content of each generated block replaced."""
    for name, body in generated.items():
        pattern = re.compile(rf"(<!-- BEGIN GENERATED: {name} -->\n).*?(<!-- END GENERATED: {name} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"{DOC}: no block {name!r}")
        text = pattern.sub(lambda m, body=body: m.group(1) + body + m.group(2), text)
    return text


def main() -> int:
    text = DOC.read_text()
    new = render(text, blocks())
    if "--check" in sys.argv[1:]:
        return 0 if new == text else 1
    DOC.write_text(new)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
