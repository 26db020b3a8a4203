"""The robot's work cell: the objects around the arm (a table, a fixture, a part), the tool's
shape, and the clearance between them and the arm (issue #12). Headless: no viser here.

``spec``: the cell as values in SI units (what a cell file says, converted once).
"""

from .spec import CellObject, CellSpec, Shape, ToolShape

__all__ = ["CellObject", "CellSpec", "Shape", "ToolShape"]
