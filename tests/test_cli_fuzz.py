"""The command line fuzzed over arguments: an exit status 0, 1 or 2, one line per error, no traceback.

Issue 13, item 9 and the CLI part of deliverable 7. ``main(argv)`` runs in-process on random
argument lists drawn from the subcommands, their options and junk values (empty strings, NUL
bytes, NaN, huge numbers, unwritable and odd paths, random text). Whatever they are, ``main``
returns 0 (done), 1 (a negative answer: ``urdf --check`` differs, ``verify`` finds a problem)
or 2 (an error, exactly one line on stderr), and raises nothing.

The long commands are stubbed so that a valid argument list costs milliseconds: the study's
runs (``run_all`` returns no records) and figures, the robustness study (``run_study``, called
only once every option has been checked), the regressor cross-validation, and ``view``
(whose own checks are tested with the viewer; here only its arguments are parsed). ``urdf``
without ``--out`` writes into the temporary directory, not the package. Paths drawn are the
prepared ones or random relative names without ``/`` or ``..``, so that every write stays in
the temporary working directory.
"""

from __future__ import annotations

import contextlib
import io

import pytest
from fuzzing import examples
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numerics import readme_blocks

from scara_pin import cli
from scara_pin.model import scara_urdf
from scara_pin.study import regressor_report, reproduction, robustness
from scara_pin.viz import paper_figures

OPTIONS = {
    "summary": ["--json"],
    "reproduce": ["--out", "--quiet", "--update-readme", "--scenarios", "--workers"],
    "check-regressor": ["--json"],
    "urdf": ["--out", "--check"],
    "verify": [],
    "view": ["--q", "--html", "--seconds", "--duration"],
    "robustness": ["--runs", "--spread", "--payload", "--noise", "--controllers", "--out", "--workers", "--seed"],
}
GLOBAL = ["-v", "--verbose", "-h", "--help"]
PATHS = ["afile", "adir", "nomarkers.md", "readme.md", "out", ".", "/proc/x", "/sys/x", "/dev/null", "afile/sub"]
JUNK = [
    "",
    " ",
    "-",
    "--",
    "\x00",
    "a\x00b",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e300",
    "1e-300",
    "0x10",
    "é",
    "x" * 300,
    "circle/*",
    "*",
    "[",
    "disturbance/main/CTC",
    "--out=",
    "--bogus",
    "-x",
]
SAFE_TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=12).filter(
    lambda s: "/" not in s and ".." not in s
)
ALL_OPTIONS = sorted({o for opts in OPTIONS.values() for o in opts} | set(GLOBAL))
TOKEN = st.one_of(
    st.sampled_from(ALL_OPTIONS),
    st.sampled_from(PATHS + JUNK),
    SAFE_TEXT,
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).map(str),
)


#: How many values an option takes (flags none); others take one.
ARITY = {
    "--json": (0, 0),
    "--quiet": (0, 0),
    "--check": (0, 0),
    "--q": (1, 5),
    "--scenarios": (1, 2),
    "--noise": (2, 2),
}
VALUE = st.one_of(st.sampled_from(PATHS + JUNK), TOKEN)


def _option(option: str) -> st.SearchStrategy[list[str]]:
    low, high = ARITY.get(option, (1, 1))
    return st.lists(VALUE, min_size=low, max_size=high).map(lambda values: [option, *values])


@st.composite
def argv(draw: st.DrawFn) -> list[str]:
    """[global option] [subcommand] then options of it with their values, and stray tokens.

    Mostly well-formed (an option of the subcommand with as many values as it takes), so that
    most lists reach the command and its own checks rather than argparse's.
    """
    head = draw(st.lists(st.sampled_from(["-v", "--verbose"]), max_size=1))
    command = draw(st.sampled_from([*OPTIONS, *OPTIONS, "bogus", ""]))
    own = OPTIONS.get(command, [])
    stray = TOKEN.map(lambda t: [t])
    option = st.sampled_from(own).flatmap(_option)
    piece = st.one_of(option, option, option, option, stray)
    rest = [t for part in draw(st.lists(piece if own else stray, max_size=4)) for t in part]
    if command == "verify" and draw(st.integers(0, 3)):
        rest.insert(0, draw(st.sampled_from(PATHS)))
    return head + ([command] if command or draw(st.booleans()) else []) + rest


@pytest.fixture
def sandbox(tmp_path):
    """The working directory and the stubs (see the module docstring)."""
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    (tmp_path / "nomarkers.md").write_text("# README without the markers\n")
    (tmp_path / "readme.md").write_text(f"a\n{readme_blocks()}b\n")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(tmp_path)
        mp.setattr(reproduction, "run_all", lambda *args, **kwargs: [])
        mp.setattr(paper_figures, "write_figures", lambda records, out, *, written=None: [])
        mp.setattr(cli.reproduce, "full_studies", lambda: [])
        mp.setattr(regressor_report, "main_check_regressor", lambda json_output=False: 0)
        mp.setattr(scara_urdf, "packaged_urdf_path", lambda: tmp_path / "packaged" / "scara.urdf")
        mp.setattr(cli.view, "_cmd_view", lambda args: 0)
        mp.setattr(robustness, "run_study", _stub_study)
        yield tmp_path


def _stub_study(out, **settings):
    """``run_study`` without runs: every option was checked before it is called."""
    return robustness.StudyResult(out, None, 0, 0, 0)


def _run(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(args)
    return code, out.getvalue(), err.getvalue()


def _check(args: list[str]) -> None:
    code, _, err = _run(args)
    assert code in (0, 1, 2), (args, code, err)
    assert "Traceback" not in err, (args, err)
    if code == 2:
        assert err.count("\n") == 1 and err.endswith("\n"), (args, err)
        assert err.startswith("scara-pin") and ": error: " in err, (args, err)


@pytest.mark.slow
def test_random_arguments_exit_0_1_or_2_with_one_line_errors(sandbox):
    @settings(
        max_examples=examples(150),  # more under `make fuzz` (tests/fuzzing.py)
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(args=argv())
    def run(args: list[str]) -> None:
        _check(args)

    run()


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["bogus"],
        ["reproduce", "--out"],
        ["reproduce", "--out", ""],
        ["reproduce", "--out", "a\x00b"],
        ["reproduce", "--out", "afile", "--quiet"],
        ["reproduce", "--out", "/proc/x", "--quiet"],
        ["reproduce", "--quiet", "--update-readme", "nomarkers.md"],
        ["reproduce", "--quiet", "--update-readme", "adir"],
        ["reproduce", "--quiet", "--scenarios", "["],
        ["reproduce", "--quiet", "--scenarios"],
        ["reproduce", "--quiet", "--workers", "-1"],
        ["reproduce", "--quiet", "--workers", "65"],
        ["reproduce", "--quiet", "--workers", "two"],
        ["urdf", "--out", "adir"],
        ["urdf", "--out", "/sys/x"],
        ["verify"],
        ["verify", "a", "b"],
        ["view", "--q", "nan", "x"],
        ["view", "--seconds", "soon"],
        ["summary", "--json", "extra"],
    ],
)
def test_known_bad_arguments_exit_2_with_one_line(sandbox, args):
    code, out, err = _run(args)
    assert code == 2 and out == "", (args, out)
    _check(args)


def test_help_exits_0_and_valid_stubbed_runs_succeed(sandbox):
    code, out, err = _run(["--help"])
    assert (code, err) == (0, "") and out.startswith("usage: scara-pin")
    assert _run(["reproduce", "--out", "out", "--quiet", "--update-readme", "readme.md"])[0] == 0
    assert _run(["verify", "out"])[0] == 0
    assert _run(["verify", "adir"])[0] == 1
    assert _run(["urdf"])[0] == 0 and (sandbox / "packaged" / "scara.urdf").is_file()
    assert _run(["urdf", "--check", "--out", "afile"])[0] == 1
    assert _run(["robustness", "--runs", "10", "--out", "study", "--quiet", "--payload", "0:0.5"])[0] == 0
