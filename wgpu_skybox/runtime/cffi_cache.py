"""wgpu-py's C declarations, parsed once and kept in the cache: no header parse at start.

wgpu-py's backend hands the whole of ``wgpu.h`` to ``cffi.FFI.cdef`` on every start, and
cffi parses it with pycparser (160 to 330 ms here, the largest part of a snapshot's
start-up). The parse's result is a graph of plain cffi model objects, so it is kept,
pickled, in the user's cache (cache_folder.py), keyed by the header's own bytes and
the versions of cffi and Python; the next start restores it in a few milliseconds.

Only that one header is served from the cache (a declaration set naming
``wgpuCreateInstance``); any other ``cdef`` parses as usual. A file that is damaged (its
checksum does not match), of another format, or unreadable is ignored and written again;
``WGPU_SKYBOX_FAST_CFFI=0`` (the switch of the other start-up fast path, fast_cffi.py) or
``WGPU_SKYBOX_CACHE=0`` turns it off, and only the cffi versions it was tested with are
served. ``tests/runtime/test_cffi_cache.py`` holds the restored declarations to a fresh parse.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import pickle
import sys
import types

from .fast_cffi import ENV as FAST_CFFI_ENV
from .fast_cffi import TESTED_CFFI_VERSIONS

_MAGIC = b"wgpu-skybox cffi declarations 1\n"
_OFF = ("0", "false", "no", "off")
# The parser's state after a parse; _structnode2type only dedupes AST nodes during one.
_STATE = (
    "_declarations",
    "_included_declarations",
    "_anonymous_counter",
    "_options",
    "_int_constants",
    "_recomplete",
    "_uses_new_feature",
    "_inside_extern_python",
    "_partial_length",
)
_original_parse = None


def enabled() -> bool:
    """False when either switch turns the cache off."""
    for name in (FAST_CFFI_ENV, "WGPU_SKYBOX_CACHE"):
        if os.environ.get(name, "").strip().lower() in _OFF:
            return False
    return True


def cache_file(csource: str):
    """Where the declarations of ``csource`` are kept (None without a cache folder)."""
    import cffi

    from .cache_folder import cache_folder

    folder = cache_folder()
    if folder is None:
        return None
    key = hashlib.sha256()
    for part in (csource, cffi.__version__, sys.version, repr(_STATE)):
        key.update(part.encode("utf-8", "surrogatepass") + b"\0")
    return folder / f"cffi-{key.hexdigest()[:24]}.pickle"


def _load(path):
    try:
        data = path.read_bytes()
    except OSError:
        return None
    head, _, rest = data.partition(b"\n")
    digest, _, payload = rest.partition(b"\n")
    if head + b"\n" != _MAGIC or hashlib.sha256(payload).hexdigest().encode() != digest:
        return None  # damaged or of another format: parsed and written again
    try:
        state = pickle.loads(payload)
    except Exception:  # noqa: BLE001 - any damage the digest missed means "parse again"
        return None
    return state if isinstance(state, dict) and set(state) == set(_STATE) else None


def _store(path, parser) -> None:
    from .atomic_file import write_atomically

    try:
        payload = pickle.dumps({name: getattr(parser, name) for name in _STATE}, protocol=5)
    except Exception:  # noqa: BLE001 - a model object cffi may add some day: no cache
        return
    data = _MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, lambda file: file.write(data))
    except OSError:
        pass  # a read-only or full cache: the next start parses again


class _DeferredModule(types.ModuleType):
    """Stands for a module until one of its names is used, then imports it and hands
    every name on (an ``import`` of it meanwhile finds this, with the real spec)."""

    def __getattr__(self, name):
        real = self.__dict__.get("_real")
        if real is None:
            del sys.modules[self.__name__]
            real = importlib.import_module(self.__name__)
            self.__dict__["_real"] = real
        return getattr(real, name)


def _defer_pycparser() -> None:
    """Load pycparser on its first use, not with cffi's parser module.

    With the declarations restored from the cache and the type strings built by
    fast_cffi.py, nothing asks pycparser to parse, and importing it (its lexer's
    expressions compiled) took 35 to 60 ms of each start here. A parse that does
    happen (a miss, another header) loads it then, as it is.
    """
    if "pycparser" in sys.modules:
        return
    spec = importlib.util.find_spec("pycparser")
    if spec is None:
        return
    stand_in = _DeferredModule("pycparser")
    stand_in.__spec__ = spec
    sys.modules["pycparser"] = stand_in


def install() -> bool:
    """Serve wgpu's header from the cache from now on; True when it will."""
    global _original_parse
    if not enabled():
        return False
    try:
        import cffi
    except ImportError:
        return False
    if cffi.__version__ not in TESTED_CFFI_VERSIONS:  # its parser's state may differ
        return False
    _defer_pycparser()
    from cffi import cparser

    if _original_parse is not None:
        return True
    _original_parse = original = cparser.Parser.parse

    def parse(self, csource, override=False, packed=False, pack=None, dllexport=False):
        fresh = not self._declarations and not override and not (packed or pack or dllexport)
        if not fresh or "wgpuCreateInstance" not in csource or not enabled():
            return original(self, csource, override, packed, pack, dllexport)
        path = cache_file(csource)
        state = _load(path) if path is not None else None
        if state is not None:
            for name, value in state.items():
                setattr(self, name, value)
            return None
        result = original(self, csource, override, packed, pack, dllexport)
        if path is not None:
            _store(path, self)
        return result

    cparser.Parser.parse = parse
    return True
