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


@pytest.mark.parametrize(("rate", "reason"), [
    ("0", "0.0 is below the minimum 1.0 Hz"),
    ("0.999", "0.999 is below the minimum 1.0 Hz"),
    ("5000.001", "5000.001 is above the maximum 5000.0 Hz"),
    ("nan", "expected a finite number, got nan"),
])
def test_a_rate_outside_its_declaration_is_named_as_the_option(tmp_path, capsys, rate, reason) -> None:  # noqa: ANN001
    """`simulate --rate`: rc 2 and '--rate: control_rate_hz: …', not the scenario file's field; nothing written."""
    assert cli.main(["simulate", "--rate", rate, "--out", str(tmp_path / "o"), "--no-figures"]) == 2
    assert capsys.readouterr().err == f"baxter-dac: error: --rate: control_rate_hz: {reason}\n"
    assert not (tmp_path / "o").exists()


def test_a_rate_at_the_edge_of_its_declaration_passes_the_option_check() -> None:
    """1 Hz and 5000 Hz are taken by the option (the scenario's other rules judge them after)."""
    for rate in (1.0, 5000.0):
        ns = cli.build_parser().parse_args(["simulate", "--rate", str(rate)])
        assert cli._overrides(ns)["control_rate_hz"] == rate
