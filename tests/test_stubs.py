"""The hand-written stub `_core.pyi` names exactly what the native module exports."""

import ast
from pathlib import Path

import pointillist
import pointillist._core as core


def test_stub_matches_module():
    stub = Path(pointillist.__file__).parent / "_core.pyi"
    tree = ast.parse(stub.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    names |= {t.target.id for t in tree.body if isinstance(t, ast.AnnAssign)}
    exported = {k for k in dir(core) if not k.startswith("_")}
    assert exported == names
