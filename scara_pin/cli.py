"""The ``scara-pin`` command line: a parser builder and ``main(argv=None)``, testable in-process.

Subcommands:
    summary     the model: joints, limits, base parameters, M(0), G(0)
    reproduce   the paper's study; writes its results to --out
    check-regressor  the regressor cross-validation as a PASS/FAIL table (--json)
    urdf        regenerate (or --check) urdf/scara.urdf from the parameters
    robustness  a Monte Carlo study of many plants on Dask, Parquet results, resumable
    verify      check an output directory against its manifest (exit 1 if not complete and intact)
    view        the robot in meshcat: a live viewer (prints its URL), or --html FILE

Errors are one line on stderr, never a traceback: an argument error (argparse's, without its
usage block), a :class:`~scara_pin.exceptions.ScaraPinError` or an :class:`OSError` (naming the
path) exit with status 2; Ctrl-C exits with 130 and ``scara-pin: interrupted``. Exit status 1
is a negative answer (``urdf --check`` differs, ``verify`` finds a problem).
"""

from __future__ import annotations

import argparse
import errno
import functools
import json
import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, TextIO

import numpy as np

from .model.scara import scara_summary

if TYPE_CHECKING:
    from types import FrameType

    from .model.robot import Robot
    from .sim.results import SimulationResult


def _print_summary(summary: dict, out: TextIO | None = None) -> None:
    w = (out or sys.stdout).write
    w(f"robot {summary['robot']} ({summary['source']}), tool frame {summary['tool_frame']!r}\n\n")
    w(f"{'joint':8} {'type':14} {'lower':>8} {'upper':>8} {'vel':>6} {'effort':>7} {'armature':>9}\n")
    for j in summary["joints"]:
        w(
            f"{j['name']:8} {j['type']:14} {j['lower']:8.3f} {j['upper']:8.3f} {j['velocity']:6.2f} "
            f"{j['effort']:7.1f} {j['armature']:9.4f}\n"
        )
    w("\nbase parameters (from the loaded model)   Table 1\n")
    for k, v in summary["base_parameters"].items():
        t = summary["table1"].get(k)
        w(f"  {k:5} {v:12.6g}   {'' if t is None else format(t, '12.6g')}\n")
    w("\nM(q = 0) [kg·m², kg·m, kg]\n")
    for row in summary["M(q=0)"]:
        w("  " + " ".join(f"{x:9.5f}" for x in row) + "\n")
    w("G(q = 0) [N·m, N]: " + " ".join(f"{x:.4f}" for x in summary["G(q=0)"]) + "\n")


def _cmd_summary(args: argparse.Namespace) -> int:
    summary = scara_summary()
    if args.json:
        json.dump(summary, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
    else:
        _print_summary(summary)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from ._optional import require
    from .exceptions import InvalidInputError
    from .study import reproduction
    from .viz.paper_figures import write_figures
    from .viz.period_figure import write_period_study
    from .viz.real_plant_figure import write_real_plant_study

    # Everything that can be checked is checked before the runs, not after them.
    require("matplotlib.figure", "plots", purpose="scara-pin reproduce (the figures)")
    progress = None
    if not args.quiet:
        tqdm = require("tqdm", "progress", purpose="scara-pin reproduce's progress bar (or pass --quiet)").tqdm
        progress = functools.partial(tqdm, desc="scenarios", unit="run")
    scenarios = None
    if args.scenarios:
        if args.update_readme:
            raise InvalidInputError(
                "--update-readme", args.update_readme, "no --scenarios (the README's table is the full study's)"
            )
        try:
            scenarios = reproduction.select_scenarios(args.scenarios)
        except InvalidInputError as exc:
            raise InvalidInputError("--scenarios", exc.value, exc.expected, exc.detail) from None
    if args.update_readme:
        try:
            reproduction.check_readme(args.update_readme)
        except InvalidInputError as exc:
            raise InvalidInputError("--update-readme", exc.value, exc.expected, exc.detail) from None

    def figures(records: Sequence, out: Path, *, written: Callable[[Path], object]) -> list[Path]:
        """The paper's figures, explicit against implicit; for the full study the sweep over T and the real plant."""
        paths = write_figures(records, out, written=written)
        if scenarios is None:
            paths += write_period_study(out, written=written)
            paths += write_real_plant_study(out, written=written)
        return paths

    report = reproduction.reproduce(
        args.out,
        progress=progress,
        scenarios=scenarios,
        figures=figures,
        settings={"cli": {"out": args.out, "scenarios": args.scenarios, "update_readme": args.update_readme}},
    )
    print(report["table"])
    print(report["controllers_table"])
    if args.update_readme:
        changed = reproduction.update_readme(args.update_readme, report["table"], report["controllers_table"])
        print(f"{args.update_readme}: tables {'updated' if changed else 'already up to date'}")
    names = "manifest.json, model.json, results.md, results.json, figures"
    print(f"wrote {len(report['files'])} files to {args.out}/ ({names})")
    return 0


def _cmd_robustness(args: argparse.Namespace) -> int:
    from .viz.robustness_report import main_robustness

    return main_robustness(args)


def _cmd_verify(args: argparse.Namespace) -> int:
    from ._outputs import verify

    report = verify(args.directory)
    for problem in report.problems:
        print(problem)
    if report.ok:
        print(f"{args.directory}: complete, {report.files} files intact")
        return 0
    return 1


def _configuration_from_cli(robot: Robot, values: Sequence[float]) -> np.ndarray:
    """``--q`` values (degrees for revolute joints, metres for prismatic ones) → q [rad | m]."""
    from .exceptions import InvalidInputError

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
    from .exceptions import InvalidInputError
    from .study import reproduction
    from .study.scenarios import run_scenario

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

    from .exceptions import InvalidInputError
    from .model.scara import load_scara
    from .viz import viewer as vis
    from .viz.demo import demo_result
    from .viz.limits import MAX_PLAYBACK
    from .viz.server import is_loopback, validate_host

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


def _cmd_check_regressor(args: argparse.Namespace) -> int:
    from .study.regressor_report import main_check_regressor

    return main_check_regressor(json_output=args.json)


def _cmd_urdf(args: argparse.Namespace) -> int:
    from ._outputs import write_file
    from .model.scara_urdf import packaged_urdf_path, scara_urdf_xml

    out = Path(args.out) if args.out else packaged_urdf_path()
    if out.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a directory (--out names the file to write)", str(out))
    text = scara_urdf_xml()
    if args.check:
        same = out.is_file() and out.read_bytes() == text.encode("utf-8")
        print(f"{out}: {'up to date' if same else 'differs from the generator'}")
        return 0 if same else 1
    if out.parent.exists() and not out.parent.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "is not a directory", str(out.parent))
    out.parent.mkdir(parents=True, exist_ok=True)
    write_file(out, text)
    print(f"wrote {out}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors as one line: ``scara-pin reproduce: error: … (see --help)``.

    argparse prints the usage block before the error; here the error alone goes to stderr, and
    ``--help`` still shows the usage.
    """

    def error(self, message: str) -> NoReturn:
        """Print ``message`` as one line on stderr and exit with status 2.

        Args:
            message: argparse's error message.
        """
        self.exit(2, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


def _path_argument(text: str) -> str:
    """A path on the command line: not empty, no NUL byte (which no file system accepts)."""
    if not text or "\0" in text:
        raise argparse.ArgumentTypeError(f"expected a path, got {text!r}")
    return text


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``scara-pin``."""
    parser = _Parser(prog="scara-pin", description="SCARA terminal sliding control on Pinocchio.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("summary", help="print the model: joints, base parameters, M(0), G(0)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_summary)
    p = sub.add_parser("reproduce", help="run the paper's study and write its results")
    p.add_argument("--out", default="results", type=_path_argument, help="output directory [results]")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--update-readme",
        metavar="README",
        type=_path_argument,
        help="also rewrite the table in this README (checked before the run)",
    )
    p.add_argument(
        "--scenarios",
        nargs="+",
        metavar="NAME",
        help="run only these scenarios: names or shell patterns, e.g. 'circle/*' 'disturbance/main/CTC' [all]",
    )
    p.set_defaults(func=_cmd_reproduce)
    p = sub.add_parser("robustness", help="many plants, payloads, noise and controllers on Dask (resumable)")
    from .study.robustness.options import add_arguments as robustness_arguments

    robustness_arguments(p)
    p.set_defaults(func=_cmd_robustness)
    p = sub.add_parser("verify", help="check an output directory against its manifest (exit 1 if not intact)")
    p.add_argument("directory", type=_path_argument, help="the directory `scara-pin reproduce --out` wrote")
    p.set_defaults(func=_cmd_verify)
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
    p = sub.add_parser("check-regressor", help="cross-validate the regressors (Pinocchio, Eq. 15, closed form)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_check_regressor)
    p = sub.add_parser("urdf", help="write the SCARA's URDF from scara_pin/model/parameters.py (or --check it)")
    p.add_argument("--out", metavar="FILE", type=_path_argument, help="file to write [the packaged urdf/scara.urdf]")
    p.add_argument("--check", action="store_true", help="only compare; exit 1 if the file differs")
    p.set_defaults(func=_cmd_urdf)
    return parser


def _one_line(text: str) -> str:
    """``text`` on one line: its lines joined, runs of white space as one space."""
    return " ".join(str(text).split())


def _os_error(exc: OSError) -> str:
    """``<path>: <reason>`` (both paths of a rename), or the reason alone."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    paths = [str(p) for p in (exc.filename, exc.filename2) if p is not None]
    return _one_line(f"{' -> '.join(paths)}: {reason}" if paths else reason)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``scara-pin``; returns the exit status.

    Args:
        argv: the arguments (default ``sys.argv[1:]``).

    Returns:
        0 on success; 1 for a negative answer (``urdf --check`` differs, ``verify`` finds a
        problem); 2 for an error, reported in one line on stderr (a bad argument, a
        :class:`~scara_pin.exceptions.ScaraPinError`, an :class:`OSError` naming its path);
        130 after Ctrl-C (``scara-pin: interrupted``).
    """
    from .exceptions import ScaraPinError

    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help (0) or an argument error (2), already printed
            return exc.code if isinstance(exc.code, int) else 2
        logging.basicConfig(
            level=logging.DEBUG if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
        )
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("scara-pin: interrupted", file=sys.stderr)
        return 130
    except ScaraPinError as exc:
        print(f"scara-pin: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"scara-pin: error: {_os_error(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
