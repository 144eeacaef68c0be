"""The command line's file writing: a full disk leaves no partial file and names the path."""

from __future__ import annotations

import errno
import os

import pytest

from baxter_dac import cli


def test_a_full_disk_leaves_no_metrics_file_and_names_the_path(tmp_path, monkeypatch) -> None:  # noqa: ANN001
    """ENOSPC while writing: OSError naming metrics.json, and neither it nor its .part file is left behind."""
    def full(_fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    target = tmp_path / "metrics.json"
    with pytest.raises(OSError) as info:
        cli._write_whole(target, '{"a": 1}')
    assert info.value.filename == str(target) and info.value.errno == errno.ENOSPC
    assert list(tmp_path.iterdir()) == []


def test_a_whole_write_replaces_the_file() -> None:
    """Without a fault the file holds the text and no .part file is left."""
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        target = Path(d) / "metrics.json"
        cli._write_whole(target, "x")
        assert target.read_text() == "x" and sorted(p.name for p in Path(d).iterdir()) == ["metrics.json"]


def test_an_error_without_a_file_name_names_the_output_directory(capsys, monkeypatch) -> None:  # noqa: ANN001
    """An OSError with no file name ends in 'baxter-dac: error: <--out>: <reason>', not an empty path."""
    def boom(_args: object) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(cli, "cmd_report", boom)
    rc = cli.main(["report", "x.mcap", "--out", "runs/somewhere"])
    assert rc == 2 and "baxter-dac: error: runs/somewhere: No space left on device" in capsys.readouterr().err
