from quanta.compile import compile_module

SRC = "from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + {k}\n"


def test_generated_module_is_keyed_by_its_source(tmp_path, monkeypatch):
    monkeypatch.setenv("QUANTA_CACHE_DIR", str(tmp_path))
    a = compile_module(SRC.format(k=1), prefix="t")
    b = compile_module(SRC.format(k=2), prefix="t")
    again = compile_module(SRC.format(k=1), prefix="t")
    assert a is again and a is not b
    assert a.f(1) == 2 and b.f(1) == 3
    assert len(list(tmp_path.glob("t_*.py"))) == 2


def test_dependency_change_changes_the_key(tmp_path, monkeypatch):
    monkeypatch.setenv("QUANTA_CACHE_DIR", str(tmp_path))
    dep = tmp_path / "dep_mod.py"
    dep.write_text("X = 1\n")
    import importlib.util

    spec = importlib.util.spec_from_file_location("dep_mod", dep)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    a = compile_module(SRC.format(k=5), depends_on=[mod], prefix="d")
    dep.write_text("X = 2\n")
    b = compile_module(SRC.format(k=5), depends_on=[mod], prefix="d")
    assert a is not b and a.__name__ != b.__name__
