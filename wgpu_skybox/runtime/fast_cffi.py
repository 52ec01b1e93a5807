"""A fast path for the C type strings wgpu-py hands to cffi, to cut start-up time.

wgpu-py asks cffi for types such as ``"WGPUTextureDescriptor *"``; cffi parses each new
string with pycparser together with every typedef it knows (about 440 declarations
here), 30 to 75 ms a string, and a snapshot meets about 70 of them: most of the
program's start-up. This module builds the simple forms (a known name, pointers to
it, arrays of it, and functions of such arguments) from the declarations cffi has
already parsed, exactly as cffi's own parser would build them, and hands anything
else to cffi's parser unchanged.

It serves only wgpu's parser, only for the cffi versions it was tested with, and
``WGPU_SKYBOX_FAST_CFFI=0`` turns it off. ``tests/runtime/test_fast_cffi.py``
compares its types with cffi's for every string a frame uses.
"""

from __future__ import annotations

import os
import re

TESTED_CFFI_VERSIONS = ("2.1.1",)
ENV = "WGPU_SKYBOX_FAST_CFFI"

_NAME = r"[A-Za-z_]\w*"
# [const] NAME [const] *... [N]  (no const after a star: those go to cffi)
_SIMPLE = re.compile(rf"^\s*(const\s+)?({_NAME})(\s+const)?\s*((?:\*\s*)*)(?:\[\s*(\d*)\s*\])?\s*$")
_FUNCTION = re.compile(rf"^\s*({_NAME}(?:\s*\*)*)\s*\(([^()]*)\)\s*$")


def _simple_type(parser, text: str):
    """(type, quals) of a simple declaration, or None when it is not one."""
    from cffi import cparser, model

    match = _SIMPLE.match(text)
    if match is None:
        return None
    const_before, name, const_after, stars, length = match.groups()
    quals = model.Q_CONST if (const_before or const_after) else 0
    if name in ("const", "struct", "union", "enum", "signed", "unsigned", "short", "long"):
        return None
    if name == "void":
        tp = model.void_type
    elif "typedef " + name in parser._declarations:
        tp, typedef_quals = parser._declarations["typedef " + name]
        quals |= typedef_quals
    else:
        tp, common_quals = cparser.resolve_common_type(parser, name)
        quals |= common_quals
    for _ in range(stars.count("*")):
        tp, quals = parser._get_type_pointer(tp, quals), 0
    if length is not None:
        tp = model.ArrayType(tp, int(length) if length else None)
    return tp, quals


def _function_type(parser, text: str):
    """(RawFunctionType, 0) of ``result(arg, ...)`` with simple parts, or None."""
    from cffi import model

    match = _FUNCTION.match(text)
    if match is None or "..." in match[2]:
        return None
    result = _simple_type(parser, match[1])
    parts = [p for p in (a.strip() for a in match[2].split(",")) if p]
    args = [_simple_type(parser, part) for part in parts]
    if result is None or any(a is None for a in args):
        return None
    args = [parser._as_func_arg(tp, quals) for tp, quals in args]
    if args == [model.void_type]:
        args = []
    return model.RawFunctionType(tuple(args), result[0], False, None), 0


def fast_type_and_quals(parser, cdecl: str):
    """What ``parser.parse_type_and_quals(cdecl)`` returns, or None to ask cffi."""
    if not isinstance(cdecl, str) or "__" in cdecl:
        return None
    try:
        return _simple_type(parser, cdecl) or _function_type(parser, cdecl)
    except Exception:  # noqa: BLE001 - anything unexpected: cffi's parser decides
        return None


def install() -> bool:
    """Give wgpu's cffi parser the fast path; True when it is (now or already) active.

    Installed on cffi's parser class before wgpu is imported, so that the type strings
    wgpu's modules ask for while they load take it too; it serves only a parser that
    holds wgpu's declarations (``WGPUInstance``), any other is cffi's own as before.
    """
    if os.environ.get(ENV, "").strip().lower() in ("0", "false", "no", "off"):
        return False
    import cffi

    if cffi.__version__ not in TESTED_CFFI_VERSIONS:
        return False
    try:
        from cffi.cparser import Parser

        original = Parser.parse_type_and_quals
    except (ImportError, AttributeError):  # another cffi layout: leave cffi alone
        return False
    if getattr(Parser, "_wgpu_skybox_fast", False):
        return True

    def parse_type_and_quals(self, cdecl):
        if "typedef WGPUInstance" in self._declarations:  # wgpu's parser
            fast = fast_type_and_quals(self, cdecl)
            if fast is not None:
                return fast
        return original(self, cdecl)

    Parser.parse_type_and_quals = parse_type_and_quals
    Parser._wgpu_skybox_original = original
    Parser._wgpu_skybox_fast = True
    return True
