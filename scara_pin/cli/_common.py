"""What every ``scara-pin`` command shares: the parser that reports errors in one line, path arguments."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import NoReturn


class Parser(argparse.ArgumentParser):
    """argparse, with its errors as one line: ``scara-pin reproduce: error: … (see --help)``.

    argparse prints the usage block before the error; here the error alone goes to stderr, and
    ``--help`` still shows the usage. The subcommands' parsers are of this class too (argparse
    makes them of the parent's class).
    """

    def error(self, message: str) -> NoReturn:
        """Print ``message`` as one line on stderr and exit with status 2.

        Args:
            message: argparse's error message.
        """
        self.exit(2, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def path_argument(text: str) -> str:
    """A path on the command line: not empty, no NUL byte (which no file system accepts)."""
    if not text or "\0" in text:
        raise argparse.ArgumentTypeError(f"expected a path, got {text!r}")
    return text


def integer_at_least(low: int, what: str = "") -> Callable[[str], int]:
    """An argparse ``type``: an integer ≥ ``low`` (``what`` says what it counts, in the message)."""
    detail = f" ({what})" if what else ""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer ≥ {low}{detail}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"expected an integer ≥ {low}{detail}, got {text!r}")
        return value

    return parse


def one_line(text: str) -> str:
    """``text`` on one line: its lines joined, runs of white space as one space."""
    return " ".join(str(text).split())


def os_error(exc: OSError) -> str:
    """``<path>: <reason>`` (both paths of a rename), or the reason alone."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    paths = [str(p) for p in (exc.filename, exc.filename2) if p is not None]
    return one_line(f"{' -> '.join(paths)}: {reason}" if paths else reason)
