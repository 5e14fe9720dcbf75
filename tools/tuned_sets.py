"""Print ``control.gains.TUNED`` from the fair tuning's records: ``python tools/tuned_sets.py DIR``.

DIR is what ``scara-pin tune --all --out DIR`` wrote (docs/tuning.md). For each record: the
winner's overrides; the super-twisting's ``perturbation_rate`` set to the largest |δ̇| bound its
tuned k₁, k₂ cover by Levant's conditions (:func:`scara_pin.control.laws.sta.levant_rate`, less
1e-9 relative), since the search ran with that check off; whether it was feasible; its training
p99 error; the seed, budget and command; and the objectives of the first three trials, which
``tests/test_fair_tuning.py`` reruns. Paste the output over ``TUNED`` in
``scara_pin/control/gains.py``.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from scara_pin.control.laws.sta import levant_rate

FIRST = 3


def _number(x: float) -> str:
    """A float as Python source: ``math.inf`` for an infinite objective (a point the law refused)."""
    x = float(x)
    return repr(x) if math.isfinite(x) else ("math.inf" if x > 0 else "-math.inf")


def _value(v: object) -> str:
    if isinstance(v, list):
        return "(" + ", ".join(repr(float(x)) for x in v) + ")"
    return repr(v)


def main() -> None:
    directory = Path(sys.argv[1])
    print("TUNED: Mapping[str, Mapping[str, object]] = MappingProxyType(")
    print("    {")
    for path in sorted(directory.glob("*.json")):
        r = json.loads(path.read_text())
        overrides = dict(r["overrides"])
        if "k1" in overrides and "perturbation_rate" in overrides:
            rate = levant_rate(overrides["k1"], overrides["k2"])  # one value a gain: the same on every joint
            overrides["perturbation_rate"] = rate * (1 - 1e-9)
        best = min(r["trials"], key=lambda t: (t["penalty"], t["objective"]))
        first = ", ".join(_number(t["objective"]) for t in r["trials"][:FIRST])
        body = ", ".join(f"{k!r}: {_value(v)}" for k, v in overrides.items())
        print(f"        {r['name']!r}: MappingProxyType(")
        print("            {")
        print(f"                'overrides': MappingProxyType({{{body}}}),")
        print(f"                'feasible': {bool(r['feasible'])!r},")
        print(f"                'error': {float(best.get('error', float('nan')))!r},")
        print(f"                'seed': {int(r['seed'])!r}, 'trials': {int(r['budget']['trials'])!r}, "
              f"'plants': {int(r['budget']['plants'])!r},")  # fmt: skip
        print(f"                'command': {r['command']!r},")
        print(f"                'first': ({first},),")
        print("            }")
        print("        ),")
    print("    }")
    print(")")


if __name__ == "__main__":
    main()
