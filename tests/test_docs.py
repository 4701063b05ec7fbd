"""The public examples run: module doctests, and the README's Python API block as written."""

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import rotor_core

ROOT = Path(__file__).resolve().parents[1]
MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(rotor_core.__path__, "rotor_core.")
    if m.name not in ("rotor_core.kernel", "rotor_core.__main__")
)


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests(name):
    module = importlib.import_module(name)
    failures, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failures == 0


def test_readme_python_api_blocks_run():
    """The Python API section's blocks after the first (the notebook's, run in its folder by
    tests/test_api.py): the paper's machine by its parameters."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python API\n") :].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) >= 2
    for block in blocks[1:]:
        exec(compile(block, "README.md", "exec"), {})


def test_docs_link_only_inside_the_repository():
    for path in [ROOT / "README.md", *ROOT.glob("docs/*.md"), ROOT / "CHANGELOG.md"]:
        for target in re.findall(r"\]\(([^)#]+)", path.read_text()):
            if "://" in target:
                continue
            resolved = (path.parent / target).resolve()
            assert resolved.is_relative_to(ROOT) and resolved.exists(), f"{path.name} links to {target}"
