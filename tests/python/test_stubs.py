"""The type stubs (navspace/_navspace.pyi) name exactly what the extension has: every public
function and class, and every class's public attributes."""
import ast
import pathlib

import navspace
from navspace import _navspace


def stub_names():
    path = pathlib.Path(_navspace.__file__).with_name("_navspace.pyi")
    tree = ast.parse(path.read_text())
    functions, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions.add(node.name)
        elif isinstance(node, ast.ClassDef):
            members = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign):
                    members.add(item.target.id)
            classes[node.name] = members
    return functions, classes


def public(names):
    return {n for n in names if not n.startswith("__") and n != "_pybind11_conduit_v1_"}


def test_stubs_match_the_module():
    functions, classes = stub_names()
    runtime = {n for n in dir(_navspace) if not n.startswith("__")}
    assert runtime == functions | set(classes), runtime ^ (functions | set(classes))
    for name, members in classes.items():
        cls = getattr(_navspace, name)
        own = {n for n in public(vars(cls)) if n not in ("_fields",)} | (
            {"_fields"} if "_fields" in vars(cls) else set())
        if issubclass(cls, BaseException):
            own = {n for n in members}  # attributes set on instances (file, line, reason, ...)
        stubbed = {m for m in members if not m.startswith("__")}
        assert stubbed == {n for n in own if not n.startswith("__")}, (name, stubbed ^ own)


def test_package_exports():
    for name in navspace.__all__:
        assert hasattr(navspace, name), name
    assert issubclass(navspace.IncrementalBuilder, _navspace.IncrementalBuilder)
