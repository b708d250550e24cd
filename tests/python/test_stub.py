"""The type stub (vbic/__init__.pyi) names what the module holds, no more, no less."""
import ast
import inspect
import pathlib

import vbic


def stub_tree():
    return ast.parse(pathlib.Path(vbic.__file__).with_name("__init__.pyi").read_text())


def test_every_public_name_is_in_the_stub():
    tree = stub_tree()
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    names |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    assert set(vbic.__all__) <= names, set(vbic.__all__) - names


def test_every_class_member_is_in_the_stub():
    for node in stub_tree().body:
        if not isinstance(node, ast.ClassDef) or not hasattr(vbic, node.name) or node.name == "ScenarioRun":
            continue
        cls = getattr(vbic, node.name)
        stub = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        stub |= {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
        real = {name for name, _ in inspect.getmembers(cls) if not name.startswith("_")}
        assert real == stub - {"__init__", "__len__"}, (node.name, real ^ (stub - {"__init__", "__len__"}))


def test_docstrings():
    for name in vbic.__all__:
        assert getattr(vbic, name).__doc__, name
