"""What users install is the product only: no module under ``pendant/`` is test support or
imports the test kit (``tests/support``) or a package only the tests install."""

from __future__ import annotations

import ast
import fnmatch
from collections.abc import Iterator
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "pendant"
TEST_ONLY = (
    "tests",
    "conftest",
    "pytest",
    "_pytest",
    "hypothesis",
    "playwright",
    "websockets.sync",
)
"""Modules the package must not import (``websockets.sync`` is the client the test kit uses;
viser's server needs only the asyncio side)."""
TEST_FILES = ("test_*.py", "*_test.py", "conftest.py", "testing.py")


def imported_modules(source: str) -> Iterator[tuple[str, int]]:
    """(module, line) of every absolute import in `source`; ``from a import b`` gives both
    ``a`` and ``a.b`` (b may be a module)."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module, node.lineno
            for alias in node.names:
                yield f"{node.module}.{alias.name}", node.lineno


def is_test_only(module: str) -> bool:
    return any(module == root or module.startswith(root + ".") for root in TEST_ONLY)


def package_files() -> list[Path]:
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 10, f"no package found at {PACKAGE}"
    return files


def test_no_module_of_the_package_imports_test_support():
    found = [
        f"{path.relative_to(PACKAGE.parent)}:{line}: import {module}"
        for path in package_files()
        for module, line in imported_modules(path.read_text(encoding="utf-8"))
        if is_test_only(module)
    ]
    assert found == [], "\n".join(found)


def test_no_file_of_the_package_is_test_support():
    found = [
        str(path.relative_to(PACKAGE.parent))
        for path in package_files()
        if any(fnmatch.fnmatch(path.name, pattern) for pattern in TEST_FILES)
    ]
    assert found == [], "test support belongs in tests/support: " + ", ".join(found)


def test_the_import_check_sees_every_form_of_import():
    source = (
        "import pytest\n"
        "import hypothesis.strategies as st\n"
        "from tests.support.wire import RawClient\n"
        "from websockets.sync.client import connect\n"
        "from websockets import sync\n"
        "def lazy():\n"
        "    from playwright.sync_api import sync_playwright\n"
        "import websockets\n"
        "from websockets.exceptions import ConnectionClosed\n"
        "from . import testing_tools\n"
        "import pytesting\n"
    )
    flagged = sorted({line for module, line in imported_modules(source) if is_test_only(module)})
    assert flagged == [1, 2, 3, 4, 5, 7]
