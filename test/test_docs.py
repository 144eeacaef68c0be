"""The docs cannot drift: links resolve, the README stays short, generated pages equal their generator."""

from __future__ import annotations

import re
from pathlib import Path

from baxter_dac.param_docs import markdown

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
PATH_IN_TEXT = re.compile(r"\bdocs/[\w.-]+\.(?:md|png)\b")


def test_every_relative_link_and_named_docs_file_exists() -> None:
    """Markdown links and docs/… names in the text point to files that exist."""
    missing = []
    for page in PAGES:
        text = page.read_text()
        for target in LINK.findall(text):
            if "://" in target:
                continue
            if not (page.parent / target).exists():
                missing.append(f"{page.name}: {target}")
        for name in PATH_IN_TEXT.findall(text):
            if not (ROOT / name).exists():
                missing.append(f"{page.name}: {name}")
    assert not missing, missing


def test_readme_is_short_and_indexes_every_page() -> None:
    """README ≤ 250 lines, and it links every docs/ page."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert f"docs/{page.name}" in text, page.name


def test_every_docs_page_opens_with_what_the_reader_gets() -> None:
    """Each page: a title, then a sentence before its first section."""
    for page in sorted((ROOT / "docs").glob("*.md")):
        lines = [ln for ln in page.read_text().splitlines() if ln.strip()]
        assert lines[0].startswith("# ") and not lines[1].startswith("#"), page.name


def test_the_parameters_page_is_generated_from_the_declarations() -> None:
    """docs/parameters.md equals python -m baxter_dac.param_docs (regenerate it when a parameter changes)."""
    assert (ROOT / "docs" / "parameters.md").read_text() == markdown()
