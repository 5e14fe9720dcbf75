"""Atomic writes: a file appears whole or not at all, and a failed write leaves no debris."""

from __future__ import annotations

import pytest

from scara_pin import _io


def test_write_text_replaces_the_file_whole(tmp_path):
    path = tmp_path / "a.json"
    path.write_text("old")
    _io.write_text(path, "new ✓")
    assert path.read_text(encoding="utf-8") == "new ✓"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_a_failing_writer_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "fig.png"
    path.write_bytes(b"old")

    def writer(handle):
        handle.write(b"half a fig")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        _io.write_with(path, writer)
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]


def test_a_missing_directory_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        _io.write_bytes(tmp_path / "missing" / "x.bin", b"x")
