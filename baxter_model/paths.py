"""Where the package's shipped files (config/) are found: checkout, ament share dir, or prefix."""

from __future__ import annotations

import os
import sys
from pathlib import Path

PACKAGE = "baxter_dac"
_REPO_ROOT = Path(__file__).resolve().parents[1]


def config_dir() -> Path:
    """Directory holding the shipped ``*.yaml`` parameter files.

    Looked up in this order: the source checkout (``<repo>/config``, used by
    ``pip install -e`` and the tests), the ament share directory of an
    installed package (``colcon build``), ``<sys.prefix>/share/baxter_dac/config``.
    """
    candidates = [_REPO_ROOT / "config"]
    try:
        from ament_index_python.packages import get_package_share_directory

        candidates.append(Path(get_package_share_directory(PACKAGE)) / "config")
    except Exception:  # noqa: BLE001 - not installed through ament, or index empty
        pass
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) + [sys.prefix]:
        if prefix:
            candidates.append(Path(prefix) / "share" / PACKAGE / "config")
    for c in candidates:
        if (c / "dac_table2.yaml").is_file():
            return c
    return candidates[0]


def find_config(name: str | Path, relative_to: Path | None = None) -> Path:
    """Resolve a config file name: as given, relative to ``relative_to``, then in :func:`config_dir`."""
    p = Path(name).expanduser()
    if p.is_absolute():
        return p
    names = [p] if p.suffix else [p, p.with_suffix(".yaml")]
    for base in ([relative_to] if relative_to else []) + [Path.cwd(), config_dir()]:
        for n in names:
            if (base / n).is_file():
                return base / n
    return p
