"""The README is part of the product: its Python API example runs as written, and its Architecture
section names every room of the package."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_the_api_tour_runs_as_written():
    code = re.search(r"## Python API\n\n```python\n(.*?)```", README, re.S).group(1)
    scope: dict = {}
    exec(compile(code, "README.md: Python API", "exec"), scope)
    assert scope["q2"].shape == (6,) and len(scope["branches"]) == 8
    # the tool is a value: the robot of the tour is unchanged by with_tool
    assert abs(scope["T"][2, 3] - scope["T_tip"][2, 3] - 0.15) < 1e-9


def test_the_architecture_section_names_every_module_and_package():
    section = README[README.index("## Architecture") : README.index("## Development")]
    package = ROOT / "pendant"
    rooms = {p.name for p in package.iterdir() if not p.name.startswith("__")}
    rooms = {r for r in rooms if r.endswith(".py") or (package / r / "__init__.py").exists()}
    missing = sorted(r for r in rooms if (r if r.endswith(".py") else f"{r}/") not in section)
    assert not missing, f"README's Architecture section does not name {missing}"
