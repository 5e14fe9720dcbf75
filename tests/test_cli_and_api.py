"""The command line in-process, the README quickstart as written, and the public API."""

from __future__ import annotations

import json
import re

from numerics import readme_blocks

import scara_pin
from scara_pin.cli import main
from scara_pin.study.tables import README_VARIANTS, render_controllers_table


def test_summary_prints_the_model(capsys):
    assert main(["summary"]) == 0
    out = capsys.readouterr().out
    assert "joint4" in out and "JointModelPZ" in out and "MX2R" in out


def test_summary_json(capsys):
    assert main(["summary", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["base_parameters"]["ZZ1R"] == data["table1"]["ZZ1R"] == 3.38
    assert len(data["joints"]) == 4


def test_readme_quickstart_runs_as_written(repo, tmp_path, monkeypatch):
    text = (repo / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python block"
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {"__name__": "__readme__"})


def test_all_is_sorted_and_complete():
    assert scara_pin.__all__ == sorted(scara_pin.__all__)
    for name in scara_pin.__all__:
        assert hasattr(scara_pin, name), name
    public = {n for n in dir(scara_pin) if not n.startswith("_")}
    packages = {"batch", "cli", "control", "exceptions", "model", "sim", "study", "urdf", "viz"}
    assert public - set(scara_pin.__all__) - packages == set()
    assert 25 <= len(scara_pin.__all__) <= 35, "the top-level API is a curated set of about 25-35 names"


def test_reproduce_command_writes_its_outputs(tmp_path, monkeypatch, capsys):
    """`scara-pin reproduce` in-process, on the disturbance's main setup to keep it short (the full run is
    tests/test_reproduction.py's)."""
    from scara_pin._outputs import verify
    from scara_pin.cli import reproduce as reproduce_command
    from scara_pin.study import reproduction, scenarios
    from scara_pin.study.parallel import Plan

    few = [s for s in scenarios.paper_scenarios() if s.experiment == "disturbance" and s.variant == "main"]
    monkeypatch.setattr(reproduction, "paper_scenarios", lambda: few)
    swept = []  # the sweep over T and the real plant have their own tests; here, that they are run and written

    def study(phase):  # its plan (no runs) from the scenarios' records, then its files
        plan = lambda records: Plan(phase, (), lambda _: len(records))  # noqa: E731
        return reproduction.Study(plan=plan, write=lambda n, out, *, written: swept.append((n, out)) or [])

    studies = [study("period sweep"), study("real plant")]
    monkeypatch.setattr(reproduce_command, "full_studies", lambda: studies)
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{readme_blocks()}rest\n")
    argv = ["reproduce", "--out", str(tmp_path / "out"), "--quiet", "--workers", "0", "--update-readme", str(readme)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "| disturbance | main | peak-to-peak joint error [rad]" in out
    names = ["manifest.json", "results.md", "results.json", "model.json", "fig14_ctc_disturbance.png"]
    for name in [*names, "between_ticks_disturbance_main.png"]:
        assert (tmp_path / "out" / name).is_file(), name
    assert swept == [(len(few), tmp_path / "out")] * 2  # the full study (no --scenarios): the sweep, the real plant
    files = len(list((tmp_path / "out").iterdir()))  # 4 + the 12 paper figures + the between-ticks one
    assert files == 17 and out.splitlines()[-1] == (
        f"wrote {files} files to {tmp_path / 'out'}/ (manifest.json, model.json, results.md, results.json, figures)"
    )
    assert verify(tmp_path / "out").ok
    text = readme.read_text()
    assert "old" not in text and text.startswith("intro\n") and text.endswith("rest\n")
    records = reproduction.run_all(few)
    assert reproduction.readme_table(text) == reproduction.render_table(records)
    assert reproduction.readme_table(text, "controllers_table") == render_controllers_table(records, README_VARIANTS)


def test_argument_errors_are_one_line_without_the_usage_block(capsys):
    assert main(["reproduce", "--out"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == (
        "scara-pin reproduce: error: argument --out: expected one argument (see scara-pin reproduce --help)\n"
    )
    assert main(["--help"]) == 0 and capsys.readouterr().out.startswith("usage: scara-pin")


def test_errors_of_the_commands_are_one_line(capsys, tmp_path):
    """ScaraPinError and OSError become `scara-pin: error: …`, on one line, exit 2."""
    assert main(["reproduce", "--quiet", "--scenarios", "nope", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("scara-pin: error: --scenarios: expected a scenario name") and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
