"""``scara-pin view``: the robot in meshcat, live (it prints the URL) or as a self-contained HTML file."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from types import FrameType

    from ..model.robot import Robot
    from ..sim.results import SimulationResult


def _configuration_from_cli(robot: Robot, values: Sequence[float]) -> np.ndarray:
    """``--q`` values (degrees for revolute joints, metres for prismatic ones) → q [rad | m]."""
    from ..exceptions import InvalidInputError

    model = robot.model
    if len(values) != robot.nq:
        raise InvalidInputError(
            "--q", list(values), f"{robot.nq} values (degrees for revolute joints, metres for prismatic ones)"
        )
    q = np.array(values, dtype=float)
    for j in range(1, model.njoints):
        if model.nqs[j] == 1 and model.joints[j].shortname().startswith("JointModelR"):
            q[model.idx_qs[j]] = np.deg2rad(q[model.idx_qs[j]])
    return q


def _exit_on_sigterm(signum: int, frame: FrameType | None) -> None:
    raise SystemExit(128 + signum)  # unwinds through `finally`, which stops the meshcat server


def _scenario_run(robot: Robot, name: str) -> SimulationResult:
    """The paper scenario ``name`` (``scara-pin view --scenario``), run with the plant between the ticks."""
    from ..exceptions import InvalidInputError
    from ..study import reproduction
    from ..study.scenarios import run_scenario

    try:
        (scenario,) = reproduction.select_scenarios([name])
    except (InvalidInputError, ValueError):
        names = ", ".join(sc.name for sc in reproduction.paper_scenarios()[:3])
        raise InvalidInputError("--scenario", name, f"one scenario's name (e.g. {names}, …)") from None
    return run_scenario(scenario, robot)


def _cmd_view(args: argparse.Namespace) -> int:
    import signal
    import threading
    import time

    from ..exceptions import InvalidInputError
    from ..model.scara import load_scara
    from ..viz import viewer as vis
    from ..viz.demo import demo_result
    from ..viz.limits import MAX_PLAYBACK
    from ..viz.server import is_loopback, validate_host

    # Every argument is checked before any work: a bad one costs one line, not a traceback.
    if args.seconds is not None and not args.seconds >= 0:
        raise InvalidInputError("--seconds", args.seconds, "a duration ≥ 0 [s]")
    if not 0 < args.duration <= MAX_PLAYBACK:
        raise InvalidInputError(
            "--duration", args.duration, f"a period in (0, {MAX_PLAYBACK:g}] s (the playback bound)"
        )
    if args.html is not None and (not args.html or Path(args.html).is_dir()):
        raise InvalidInputError("--html", args.html, "an HTML file to write", "a directory" if args.html else "empty")
    host = validate_host(args.host, argument="--host")
    if args.scenario is not None and args.q is not None:
        raise InvalidInputError("--scenario", args.scenario, "no --q (one of them is shown)")
    asked = [f for f, on in (("--window", args.window), ("--speed", args.speed != 1.0)) if on]
    asked += [f for f, on in (("--magnify", args.magnify != 1.0), ("--ticks", args.ticks)) if on]
    if args.scenario is None and asked:
        raise InvalidInputError(asked[0], "given", "--scenario NAME too (it chooses how a run is played)")
    playback = {"fine": False if args.ticks else None, "speed": args.speed, "magnify": args.magnify}
    playback["window"] = None if args.window is None else tuple(args.window)
    robot = load_scara()
    q = None if args.q is None else _configuration_from_cli(robot, args.q)
    run = None if args.scenario is None else _scenario_run(robot, args.scenario)
    demo = demo_result(robot, duration=args.duration) if q is None and run is None else None
    if run is not None:
        recorded = vis.show_result(run, robot=robot, html=args.html, **playback) if args.html else None
        if recorded is not None:
            print(f"wrote {args.html} (opens in a browser without a server)")
            return 0
    elif args.html is not None:
        if demo is None:
            path = vis.export_html(args.html, robot, [0.0], q[None, :])
        else:
            path = vis.export_html(args.html, robot, demo.t, demo.q, x_desired=demo.x_desired, x=demo.x)
        print(f"wrote {path} (opens in a browser without a server)")
        return 0
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _exit_on_sigterm) if main_thread else None
    viewer = vis.live_viewer(robot, host=host)
    try:
        if run is not None:
            vis.show_result(run, viewer, loop=True, **playback)
        elif demo is None:
            viewer.display(q)
            viewer.frame(q)
        else:
            vis.show_result(demo, viewer, loop=True)
        print(f"meshcat viewer: {viewer.url}", flush=True)
        if is_loopback(host):
            print(f"listening on {host} only: reachable from this machine alone (--host to change)", flush=True)
        else:
            print(f"scara-pin: warning: listening on {host}: the scene is reachable from the network", file=sys.stderr)
        until = "until Ctrl-C" if args.seconds is None else f"for {args.seconds:g} s"
        print(f"serving {until}", flush=True)
        deadline = None if args.seconds is None else time.monotonic() + args.seconds
        while deadline is None or time.monotonic() < deadline:
            time.sleep(0.2 if deadline is None else min(0.2, max(0.0, deadline - time.monotonic())))
    finally:  # Ctrl-C: the server stops here, then main() says "interrupted" and exits 130
        viewer.close()
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    return 0


def add_view(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin view`` to the subcommands ``sub``."""
    p = sub.add_parser("view", help="show the robot in meshcat: live (prints the URL) or --html FILE")
    p.add_argument(
        "--q",
        nargs="+",
        type=float,
        metavar="Q",
        help="show this configuration (degrees for revolute joints, metres for prismatic ones) "
        "instead of a demo motion",
    )
    p.add_argument("--html", metavar="FILE", help="write a self-contained HTML file instead of serving")
    p.add_argument("--seconds", type=float, metavar="N", help="serve N seconds, then stop [until Ctrl-C]")
    p.add_argument("--duration", type=float, default=4.0, help="period of the demo motion, at most 600 [s] [4]")
    p.add_argument(
        "--scenario",
        metavar="NAME",
        help="run this paper scenario (e.g. circle/main/TSM) and play it, between the ticks",
    )
    p.add_argument("--window", nargs=2, type=float, metavar=("START", "STOP"), help="play this part of the run [s]")
    p.add_argument("--speed", type=float, default=1.0, help="playback speed, 0.005 = 200 times slower [1]")
    p.add_argument(
        "--magnify", type=float, default=1.0, help="show the error about the reference this many times larger [1]"
    )
    p.add_argument("--ticks", action="store_true", help="play the controller's ticks, not the plant between them")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="IPv4 address to serve on [127.0.0.1: this machine only]; another one (0.0.0.0: every "
        "interface) makes the scene reachable from the network",
    )
    p.set_defaults(func=_cmd_view)
