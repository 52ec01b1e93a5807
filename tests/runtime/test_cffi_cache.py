"""wgpu-py's C declarations served from the cache: the same declarations as a fresh
parse, a damaged file parsed and written again, and both switches turning it off."""

from __future__ import annotations

import os
import subprocess
import sys

from helpers import REPO

_PROBE = r"""
import sys
from wgpu_skybox.runtime import cffi_cache
print("installed" if cffi_cache.install() else "off")
from wgpu.backends.wgpu_native._ffi import ffi
# Every declaration, as cffi models it: its name and its type's own C text.
import hashlib
decls = ffi._parser._declarations
def c_text(tp):  # a type's C text; an int constant's value as it is
    return tp._get_c_name() if hasattr(tp, "_get_c_name") else repr(tp)
text = "\n".join(f"{name}: {c_text(tp)} {quals}" for name, (tp, quals) in sorted(decls.items()))
print(len(decls), hashlib.sha256(text.encode()).hexdigest())
for name in ("WGPUTextureDescriptor", "WGPURenderPassColorAttachment", "WGPUBufferDescriptor"):
    print(name, ffi.sizeof(name), ffi.typeof(name + " *").cname)
from wgpu_skybox.gpu.device import get_device
print(get_device().adapter.info["device"] != "")
"""


def _probe(cache_home, script=_PROBE, **env):
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
        env={**os.environ, "XDG_CACHE_HOME": str(cache_home), **env},
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.splitlines()


def _files(cache_home):
    folder = cache_home / "wgpu-skybox"
    return sorted(folder.glob("cffi-*.pickle")) if folder.is_dir() else []


def test_the_cached_declarations_are_a_fresh_parses(device, tmp_path):
    fresh = _probe(tmp_path, WGPU_SKYBOX_FAST_CFFI="0")
    assert fresh[0] == "off" and _files(tmp_path) == []  # off: nothing written
    first = _probe(tmp_path)  # parses, then keeps the declarations
    (cache,) = _files(tmp_path)
    second = _probe(tmp_path)  # restores them
    assert first[0] == second[0] == "installed"
    assert first[1:] == second[1:] == fresh[1:]
    assert cache.stat().st_size > 10_000


def test_a_damaged_cache_is_parsed_and_written_again(device, tmp_path):
    fresh = _probe(tmp_path, WGPU_SKYBOX_FAST_CFFI="0")
    _probe(tmp_path)
    (cache,) = _files(tmp_path)
    data = bytearray(cache.read_bytes())
    data[len(data) // 2] ^= 0xFF  # one bit of the payload: the digest no longer matches
    cache.write_bytes(bytes(data))
    assert _probe(tmp_path)[1:] == fresh[1:]
    assert cache.read_bytes() != bytes(data)  # written again, whole
    cache.write_bytes(b"not a cache at all")
    assert _probe(tmp_path)[1:] == fresh[1:]
    assert _probe(tmp_path, WGPU_SKYBOX_CACHE="off")[0] == "off"


def test_other_cffi_versions_parse_as_usual(monkeypatch):
    import cffi

    from wgpu_skybox.runtime import cffi_cache

    monkeypatch.setattr(cffi, "__version__", "0.0.1")
    monkeypatch.setattr(cffi_cache, "_original_parse", None)
    assert cffi_cache.install() is False


_RENDER_AND_SAY_WHAT_LOADED = (
    "import sys; from wgpu_skybox import render; image = render(size=(32, 24));"
    "print(int(image.sum()), 'pycparser.c_parser' in sys.modules)"
)


def test_with_the_declarations_cached_pycparser_is_never_loaded(device, tmp_path):
    """Importing pycparser took 35-60 ms a start: it loads only for a parse (a miss)."""

    first, second = (_probe(tmp_path, _RENDER_AND_SAY_WHAT_LOADED)[0].split() for _ in range(2))
    assert first[1] == "True"  # an empty cache: wgpu's header parsed, through pycparser
    assert second[1] == "False"  # restored: pycparser stood in for, never loaded
    assert first[0] == second[0]  # the same frame
