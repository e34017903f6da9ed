"""DESIGN.md's layer rule, checked on the source: core < grammar < kb; controller sees core only."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: layer -> the symbolink layers it may import
ALLOWED = {
    "core": set(),
    "grammar": {"core"},
    "kb": {"core", "grammar"},
    "controller": {"core"},
}


def imported_layers(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    layers = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        for name in names:
            parts = name.split(".")
            if parts[0] == "symbolink" and len(parts) > 1:
                layers.add(parts[1])
            elif parts[0] in {"grammar", "kb", "controller", "service", "cli", "core"}:
                layers.add("bare:" + parts[0])
    return layers


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_what_it_may(layer):
    files = sorted((ROOT / layer).rglob("*.py"))
    assert files, f"layer {layer} has no modules"
    for path in files:
        used = imported_layers(path) - {layer}
        bare = {u for u in used if u.startswith("bare:")}
        assert not bare, f"{path.relative_to(ROOT)} imports a layer by its bare name: {bare}"
        forbidden = used - ALLOWED[layer]
        assert not forbidden, f"{path.relative_to(ROOT)} imports {forbidden}"


def test_the_checker_sees_a_forbidden_import(tmp_path):
    bad = tmp_path / "m.py"
    bad.write_text("from symbolink.kb import load_knowledge\nimport symbolink.grammar.parser\n")
    assert imported_layers(bad) == {"kb", "grammar"}
