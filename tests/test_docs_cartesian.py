"""Every ```python block of docs/cartesian.md runs, in order, in one namespace (the
page builds on its earlier examples), and its assertions hold. (main's
tests/test_docs.py runs every docs page the same way; after the merge this file is
redundant.)"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parent.parent / "docs" / "cartesian.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)


def test_cartesian_page_has_examples() -> None:
    assert len(BLOCKS) >= 4


def test_cartesian_page_examples_run(capsys: pytest.CaptureFixture[str]) -> None:
    namespace: dict[str, object] = {"__name__": "docs"}
    for i, code in enumerate(BLOCKS):
        exec(compile(code, f"{DOC}:block{i}", "exec"), namespace)
    assert "res" in namespace and "tp" in namespace  # ran to the end
    assert "branch switch needed" in capsys.readouterr().out
