"""The documentation's examples run: the README's Python block and docs/usage.md's doctest."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_readme_example_runs(capsys):
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    exec(compile(block, "README.md", "exec"), {})
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and all("rad/s" in x for x in lines)


def test_usage_doctest():
    failed, attempted = doctest.testfile(str(ROOT / "docs" / "usage.md"), module_relative=False,
                                         optionflags=doctest.ELLIPSIS)  # fmt: skip
    assert attempted > 5 and failed == 0
