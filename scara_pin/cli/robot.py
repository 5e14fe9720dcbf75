"""``scara-pin summary`` and ``scara-pin urdf``: the robot printed, and its URDF written from the parameters."""

from __future__ import annotations

import argparse
import errno
import json
import sys
from pathlib import Path
from typing import TextIO

from ..model.scara import scara_summary
from ._common import path_argument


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


def _cmd_urdf(args: argparse.Namespace) -> int:
    from .._outputs import write_file
    from ..model.scara_urdf import packaged_urdf_path, scara_urdf_xml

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


def add_summary(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin summary`` to the subcommands ``sub``."""
    p = sub.add_parser("summary", help="print the model: joints, base parameters, M(0), G(0)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_summary)


def add_urdf(sub: argparse._SubParsersAction) -> None:
    """Add ``scara-pin urdf`` to the subcommands ``sub``."""
    p = sub.add_parser("urdf", help="write the SCARA's URDF from scara_pin/model/parameters.py (or --check it)")
    p.add_argument("--out", metavar="FILE", type=path_argument, help="file to write [the packaged urdf/scara.urdf]")
    p.add_argument("--check", action="store_true", help="only compare; exit 1 if the file differs")
    p.set_defaults(func=_cmd_urdf)
