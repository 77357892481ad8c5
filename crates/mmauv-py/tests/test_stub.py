"""The stub that ships with the package names what the module has, and nothing it lacks."""

import ast
import pathlib

import mmauv
import mmauv._mmauv as native

STUB = pathlib.Path(mmauv.__file__).with_name("_mmauv.pyi")


def stub_tree():
    assert STUB.is_file(), "the stub ships with the package"
    assert STUB.with_name("py.typed").is_file()
    return ast.parse(STUB.read_text())


def test_every_function_and_class_of_the_stub_exists_with_its_members():
    for node in stub_tree().body:
        if isinstance(node, ast.FunctionDef):
            assert callable(getattr(native, node.name)), node.name
            assert getattr(native, node.name).__doc__, f"{node.name} has a docstring"
        if isinstance(node, ast.ClassDef):
            if any(getattr(b, "id", "") == "TypedDict" for b in node.bases):
                continue
            cls = getattr(native, node.name)
            for item in node.body:
                name = getattr(item, "name", None) or getattr(getattr(item, "target", None), "id", None)
                if name and not name.startswith("__") and node.name not in ("ScenarioError",):
                    assert hasattr(cls, name), f"{node.name}.{name}"


def test_every_public_name_of_the_module_is_in_the_stub():
    names = {
        getattr(n, "name", None) or getattr(getattr(n, "target", None), "id", None)
        for n in stub_tree().body
    }
    for name in dir(native):
        if not name.startswith("_"):
            assert name in names, name
    assert set(mmauv.__all__) <= set(dir(native))
