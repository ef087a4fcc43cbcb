"""The hand-kept stub (python/laxray/__init__.pyi) against the module, so that it cannot drift:
the same public names, the same members of each class (methods, read-only properties,
read-write attributes, each of its kind), and the same parameters (names, order, which have a
default) as the compiled core's signatures (pybind11's docstrings) or the Python functions'
(inspect)."""
import ast
import inspect
import os
import re

import pytest

import laxray

STUB = os.path.join(os.path.dirname(laxray.__file__), "__init__.pyi")
TREE = ast.parse(open(STUB).read())
CLASSES = [n for n in TREE.body if isinstance(n, ast.ClassDef) and n.name != "Error"]
FUNCTIONS = [n for n in TREE.body if isinstance(n, ast.FunctionDef)]


# --- the parameters of a stub function and of the runtime object

def stub_parameters(node):
    # [(name, kind, has_default)] without self; kind "" / "*" / "**"
    a = node.args
    plain = a.posonlyargs + a.args
    first_default = len(plain) - len(a.defaults)
    out = [(p.arg, "", i >= first_default) for i, p in enumerate(plain)]
    if a.vararg:
        out.append((a.vararg.arg, "*", False))
    out += [(p.arg, "", d is not None) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        out.append((a.kwarg.arg, "**", False))
    return [p for p in out if p[0] != "self"]


def split_top_level(text):
    # "a: List[int, str] = 1, b" -> ["a: List[int, str] = 1", "b"]
    parts, depth, current = [], 0, ""
    for ch in text:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += ch
    return [p.strip() for p in parts + [current] if p.strip()]


def doc_signatures(obj, name):
    # every signature line pybind11 writes: "name(self: T, a: object = 1, **kwargs) -> R"
    lines = re.findall(rf"^(?:\d+\. )?{re.escape(name)}\((.*)\) -> ", obj.__doc__ or "", re.M)
    out = []
    for line in lines:
        params = []
        for p in split_top_level(line):
            stars = "**" if p.startswith("**") else "*" if p.startswith("*") else ""
            pname = re.split(r"[:=]", p.lstrip("*"))[0].strip()
            params.append((pname, stars, "=" in p))
        out.append([p for p in params if p[0] != "self"])
    return out


def runtime_signatures(obj, name):
    # the runtime's parameters: pybind11's docstring lines (one per overload, the generic
    # "(*args, **kwargs)" header of an overloaded one left out), else inspect's
    sigs = [s for s in doc_signatures(obj, name) if s != [("args", "*", False),
                                                          ("kwargs", "**", False)]]
    if sigs:
        return sigs
    kinds = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}
    sig = inspect.signature(obj)
    return [[(p.name, kinds.get(p.kind, ""), p.default is not inspect.Parameter.empty)
             for p in sig.parameters.values() if p.name != "self"]]


def same_parameters(stub, runtime, overloaded):
    # names in order (pybind11's unnamed "argN" match any name), the same kinds; defaults only
    # where one signature stands for the function (the stub merges overloads)
    if len(stub) != len(runtime):
        return False
    for (sn, sk, sd), (rn, rk, rd) in zip(stub, runtime):
        if sk != rk or (not overloaded and sd != rd):
            return False
        if sk != "**" and not re.fullmatch(r"arg\d+", rn) and sn != rn:
            return False
    return True


def check_parameters(node, obj, name, where):
    runtime = runtime_signatures(obj, name)
    stub = stub_parameters(node)
    if len(runtime) > 1:  # an overloaded function: the stub is its longest form
        runtime = [max(runtime, key=len)]
    assert same_parameters(stub, runtime[0], len(runtime_signatures(obj, name)) > 1), (
        f"{where}: the stub has {stub}, the module {runtime[0]}")


# --- the tests

def test_stub_names_are_the_public_names():
    defined = {n.name for n in TREE.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    defined |= {t.id for n in TREE.body if isinstance(n, ast.Assign) for t in n.targets
                if isinstance(t, ast.Name)}
    defined |= {n.target.id for n in TREE.body if isinstance(n, ast.AnnAssign)}
    defined |= {a.asname or a.name for n in TREE.body if isinstance(n, ast.ImportFrom)
                and n.level == 1 for a in n.names}
    public = set(laxray.__all__)
    assert public - defined == set(), "names without a stub"
    assert {d for d in defined if not d.startswith("_")} - public == set(), "stubs of no name"
    # every public name of the compiled core is re-exported
    assert {n for n in dir(laxray._core) if not n.startswith("_")} <= public


def stub_members(node):
    # {name: "method" | "property" | "attribute"} of a stub class
    out = {}
    for item in node.body:
        if isinstance(item, ast.FunctionDef):
            decorators = {d.id for d in item.decorator_list if isinstance(d, ast.Name)}
            out[item.name] = "property" if "property" in decorators else "method"
        elif isinstance(item, ast.AnnAssign):
            out[item.target.id] = "attribute"
    return out


def runtime_kind(member):
    if isinstance(member, property):
        return "property" if member.fset is None else "attribute"
    return "method"


@pytest.mark.parametrize("node", CLASSES, ids=[c.name for c in CLASSES])
def test_stub_classes_are_the_module_classes(node):
    cls = getattr(laxray, node.name)
    stub = stub_members(node)
    runtime = {n: runtime_kind(m) for n, m in vars(cls).items() if not n.startswith("_")}
    assert {n for n in stub if not n.startswith("_")} == set(runtime), node.name
    for name, kind in stub.items():
        assert hasattr(cls, name), (node.name, name)
        if not name.startswith("_"):
            assert kind == runtime[name], (node.name, name, kind, runtime[name])
    for item in node.body:
        if isinstance(item, ast.FunctionDef) and stub[item.name] == "method":
            check_parameters(item, getattr(cls, item.name), item.name,
                             f"{node.name}.{item.name}")


@pytest.mark.parametrize("node", FUNCTIONS, ids=[f.name for f in FUNCTIONS])
def test_stub_functions_are_the_module_functions(node):
    check_parameters(node, getattr(laxray, node.name), node.name, node.name)


def test_the_check_finds_a_mismatch():
    # the comparison itself: a renamed, a missing and a reordered parameter are caught
    env_reset = runtime_signatures(laxray.Env.reset, "reset")[0]
    for stub in ("def reset(self, seed, count, scenario=''): ...",
                 "def reset(self, seed, occluders): ...",
                 "def reset(self, occluders, seed, scenario=''): ...",
                 "def reset(self, seed, occluders, scenario): ..."):
        node = ast.parse(stub).body[0]
        assert not same_parameters(stub_parameters(node), env_reset, False), stub
    node = ast.parse("def reset(self, seed, occluders, scenario=''): ...").body[0]
    assert same_parameters(stub_parameters(node), env_reset, False)


def test_the_stub_is_importable():
    # its names resolve when executed as a module
    exec(compile(TREE, STUB, "exec"), {"__name__": "laxray._stub", "__package__": "laxray"})
