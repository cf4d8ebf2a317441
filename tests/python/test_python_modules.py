"""The uuvtmv package's modules import one another without a cycle (issue #16): the
graph of their module-level `from .x import` / `from . import x` edges is acyclic. The
imports inside functions (optional dependencies such as matplotlib, libcosimpy, Dask)
are left out."""

import ast
import os

from conftest import ROOT

PKG = os.path.join(ROOT, "python", "uuvtmv")


def module_level_edges():
    edges = {}
    for name in sorted(os.listdir(PKG)):
        if not name.endswith(".py"):
            continue
        mod = name[:-3]
        tree = ast.parse(open(os.path.join(PKG, name)).read())
        deps = set()
        for node in tree.body:  # module level only
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                if node.module:
                    deps.add(node.module.split(".")[0])
                else:
                    deps.update(a.name for a in node.names)
        edges[mod] = deps
    return edges


def test_the_package_has_no_import_cycle():
    edges = module_level_edges()
    assert {"cosim", "closed_loop", "identification", "lqr", "bench", "bench_spec"} <= set(edges)
    state = {}

    def visit(m, path):
        state[m] = "open"
        for d in sorted(edges.get(m, ())):
            assert state.get(d) != "open", "import cycle: " + " -> ".join(path + [m, d])
            if d not in state:
                visit(d, path + [m])
        state[m] = "done"

    for m in edges:
        if m not in state:
            visit(m, [])


def test_the_cycle_check_finds_a_cycle(monkeypatch):
    import test_python_modules as me

    monkeypatch.setattr(
        me,
        "module_level_edges",
        lambda: {
            "cosim": {"a"},
            "closed_loop": set(),
            "identification": set(),
            "lqr": set(),
            "bench": set(),
            "bench_spec": set(),
            "a": {"b"},
            "b": {"cosim"},
        },
    )
    try:
        me.test_the_package_has_no_import_cycle()
    except AssertionError as e:
        assert "import cycle: cosim -> a -> b -> cosim" in str(e)
    else:
        raise AssertionError("the cycle was not found")
