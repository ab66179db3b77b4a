"""The type stubs name exactly what the extension has: every public name, and every public
method and attribute of each class."""

import ast
import pathlib

import railvib
import railvib._railvib as ext

STUB = pathlib.Path(railvib.__file__).with_name("_railvib.pyi")
ALIASES = {"ArrayLike", "F64", "C128", "PathLike"}


def _names(body):
    out = set()
    for n in body:
        if isinstance(n, (ast.ClassDef, ast.FunctionDef)):
            out.add(n.name)
        elif isinstance(n, ast.AnnAssign):
            out.add(n.target.id)
    return out


def test_stub_module_names():
    tree = ast.parse(STUB.read_text())
    public = {k for k in dir(ext) if not k.startswith("_")} | {"__version__"}
    assert _names(tree.body) - ALIASES == public
    assert (pathlib.Path(railvib.__file__).with_name("py.typed")).exists()


def test_stub_class_members():
    tree = ast.parse(STUB.read_text())
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        have = {k for k in dir(getattr(ext, cls.name)) if not k.startswith("_")}
        stub = _names(cls.body) - {"__init__", "__getitem__", "__len__"}
        assert stub == have, cls.name


def test_package_exports_the_extension_and_the_exceptions():
    public = {k for k in dir(ext) if not k.startswith("_")} | {"__version__"}
    assert set(railvib.__all__) == public | {"RailvibError", "ParameterError", "NumericalError", "FileError"}
