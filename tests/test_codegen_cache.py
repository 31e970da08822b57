"""The compiled library's cache key (wbj.codegen_runtime.library_path): the C source and the
compiler flags, so a library built with other flags is never loaded silently."""

from __future__ import annotations

from wbj import codegen_runtime


def test_the_cache_key_holds_the_compiler_flags(monkeypatch, tmp_path):
    monkeypatch.setenv("WBJ_CACHE_DIR", str(tmp_path))
    current = codegen_runtime.library_path()
    assert current.parent == tmp_path
    assert current == codegen_runtime.library_path()  # one source and flags: one library
    for other in (("-O2", "-shared", "-fPIC"), ("-O1", "-shared", "-fPIC", "-ffast-math")):
        if other == codegen_runtime.COMPILE_FLAGS:
            continue
        monkeypatch.setattr(codegen_runtime, "COMPILE_FLAGS", other)
        assert codegen_runtime.library_path().parent == tmp_path
        assert codegen_runtime.library_path() != current
