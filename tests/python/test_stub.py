"""python/reasonnavi.pyi covers the module: every public name, and every public method and
property of every class, is declared in the stub (and the stub declares nothing that is not
there)."""

import ast
import inspect
import pathlib

import reasonnavi as rn
from conftest import SOURCE

STUB = SOURCE / "python" / "reasonnavi.pyi"
STUB_ONLY = {"PathLike", "DetectionLike", "Agent"}  # Typing helpers, not in the module.
PYBIND_ENUM_MEMBERS = {"name", "value"}


def stub_names():
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            members[node.name] = {
                n.name if isinstance(n, ast.FunctionDef) else n.target.id
                for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))}
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets)
    return top, members


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_every_module_name_is_in_the_stub():
    top, _ = stub_names()
    module = public(n for n in dir(rn) if not inspect.ismodule(getattr(rn, n)))
    assert module == top - STUB_ONLY


def test_every_class_member_is_in_the_stub():
    _, members = stub_names()
    for name, declared in members.items():
        if name in STUB_ONLY:
            continue
        cls = getattr(rn, name)
        if issubclass(cls, BaseException):
            assert declared <= {"code"}
            continue
        own = public(vars(cls)) - {"code"}
        if hasattr(cls, "__members__"):  # A pybind11 enum.
            own -= set(cls.__members__) | PYBIND_ENUM_MEMBERS
            declared = declared - set(cls.__members__) - PYBIND_ENUM_MEMBERS
        assert own == declared - {"__init__", "__iter__", "__int__"}, name
