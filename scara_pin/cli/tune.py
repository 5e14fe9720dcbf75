"""``scara-pin tune``: the fair tuning of one law, or of every tunable one (:mod:`scara_pin.study.fair_tuning`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ._common import integer_at_least, path_argument


def _cmd_tune(args: argparse.Namespace) -> int:
    from .._io import write_text
    from ..exceptions import InvalidInputError
    from ..study.fair_tuning import SPACES, training_set, tune

    if args.all == (args.name is not None):
        raise InvalidInputError("name", args.name, f"one tunable law or --all, not both: {sorted(SPACES)}")
    names = sorted(SPACES) if args.all else [args.name]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    training = training_set(plants=args.plants, seed=args.seed)
    for name in names:

        def progress(i: int, trial: dict, name: str = name) -> None:
            if not args.quiet:
                print(f"{name} trial {i + 1}/{args.trials}: objective {trial['objective']:.3f}", file=sys.stderr)

        result = tune(name, trials=args.trials, training=training, seed=args.seed, progress=progress)
        path = write_text(out / f"{result.name}.json", json.dumps(result.as_dict(), indent=1, allow_nan=True) + "\n")
        best = min(result.trials, key=lambda t: (t["penalty"], t["objective"]))
        state = "feasible" if result.feasible else "NO feasible trial (least penalised shown)"
        print(f"{result.name}: {state}; p99 error {best.get('error', float('nan')):.3g} m; "
              f"{json.dumps(result.overrides)}; {result.seconds:.0f} s -> {path}")  # fmt: skip
    return 0


def add_tune(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin tune`` to the subcommands ``sub``."""
    p = sub.add_parser("tune", help="tune a law by CMA-ES on training plants (study/fair_tuning.py)")
    p.add_argument("name", nargs="?", default=None, help="a tunable law (scara-pin laws); or --all")
    p.add_argument("--all", action="store_true", help="every tunable law, one after the other")
    p.add_argument("--trials", type=integer_at_least(1, "a tuning budget"), default=120, help="evaluations a law [120]")
    p.add_argument("--plants", type=integer_at_least(1, "training plants"), default=256, help="training plants [256]")
    p.add_argument("--seed", type=int, default=20261222, help="the training draws' and CMA-ES's seed")
    p.add_argument("--out", type=path_argument, default="tuning", help="directory of the JSON records [tuning]")
    p.add_argument("--quiet", action="store_true", help="no line a trial")
    p.set_defaults(func=_cmd_tune)
