"""Every ```python block of the docs/*.md pages runs, in order, one namespace per page
(later blocks use what earlier ones defined), in a temporary working directory."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parent.parent / "docs"
PAGES = sorted(p for p in DOCS.glob("*.md") if re.search(r"```python\n", p.read_text("utf-8")))


def blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(encoding="utf-8"), flags=re.S)


def test_every_capability_has_a_page_with_examples() -> None:
    names = {p.stem for p in PAGES}
    for page in (
        "robots",
        "fk",
        "ik",
        "selection",
        "trajectories",
        "cartesian",
        "scale",
        "cli",
    ):
        assert page in names, f"docs/{page}.md is missing or has no python example"


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_examples_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": f"docs_{page.stem}"}
    for i, code in enumerate(blocks(page)):
        exec(compile(code, f"{page.name} block {i}", "exec"), namespace)  # asserts run here
    assert "np" in namespace and "sixr" in namespace


@pytest.mark.parametrize("module", ["sixr.stream", "sixr.dask"])
def test_module_docstring_examples(module: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), raise_on_error=False)
    assert result.attempted > 0 and result.failed == 0, result
