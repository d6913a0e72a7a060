"""The package's structure, measured from its code (scripts/code_structure.py): no import cycle, no import up a
layer (docs/design.md, "Library modules"), no import inside a function but of the optional dependencies."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from code_structure import LAYERS, cycles, function_local, imports, layer_of, modules, upward  # noqa: E402


def test_every_module_has_a_layer():
    assert [m for m in modules(ROOT) if layer_of(m) >= len(LAYERS)] == []


def test_no_import_cycle():
    assert cycles(imports(ROOT)) == []


def test_no_import_points_up_a_layer():
    assert [f"{e.module} -> {e.target}" for e in upward(imports(ROOT))] == []


def test_no_function_local_import_but_of_optional_dependencies():
    assert [f"{e.module}:{e.line} imports {e.target}" for e in function_local(imports(ROOT))] == []
