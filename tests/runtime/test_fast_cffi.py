"""The start-up fast path builds exactly the C types cffi's own parser builds."""

import os
import subprocess
import sys

import pytest

from wgpu_skybox.runtime import fast_cffi


def _wgpu_parser():
    from wgpu.backends.wgpu_native._ffi import ffi

    return ffi, ffi._parser


def _ctype(ffi, tp):
    """The cffi ctype a model type becomes, as ffi.typeof builds it."""
    with ffi._lock:
        return ffi._get_cached_btype(tp.as_function_pointer() if tp.is_raw_function else tp)


def test_every_type_string_a_frame_uses_gives_cffis_own_type(device, offscreen):
    offscreen.render(0.0, (32, 24))  # the strings of adapter, device, pipelines and a frame
    ffi, parser = _wgpu_parser()
    original = getattr(parser, "_wgpu_skybox_original", parser.parse_type_and_quals)
    strings = [k for k in ffi._parsed_types if isinstance(k, str) and not k.startswith("__")]
    assert len(strings) > 60
    fast = 0
    for cdecl in strings:
        ours = fast_cffi.fast_type_and_quals(parser, cdecl)
        if ours is None:
            continue  # handed to cffi's parser
        fast += 1
        theirs = original(cdecl)
        assert ours == theirs, cdecl
        assert _ctype(ffi, ours[0]) is _ctype(ffi, theirs[0]), cdecl
    assert fast == len(strings)  # every string of a frame takes the fast path


@pytest.mark.parametrize(
    "cdecl",
    [
        "int(*)(int)",  # function pointers
        "unsigned int",  # several words
        "struct WGPUChainedStruct *",  # tagged names
        "WGPUStringView * const",  # a const pointer
        "void(int, ...)",  # variadic
        "WGPUNoSuchType *",  # unknown: cffi reports it
    ],
)
def test_other_forms_are_left_to_cffi(device, cdecl):
    _, parser = _wgpu_parser()
    assert fast_cffi.fast_type_and_quals(parser, cdecl) is None


def test_const_and_arrays_match_cffi(device):
    _, parser = _wgpu_parser()
    original = getattr(parser, "_wgpu_skybox_original", parser.parse_type_and_quals)
    for cdecl in ("const char *", "WGPUDevice const *", "uint32_t [4]", "uint8_t[]", "void *"):
        assert fast_cffi.fast_type_and_quals(parser, cdecl) == original(cdecl), cdecl


def test_it_can_be_turned_off_and_the_image_stays_the_same(device, tmp_path):
    script = (
        "from wgpu_skybox.gpu.device import get_device; get_device();"
        "from wgpu.backends.wgpu_native._ffi import ffi;"
        "print(getattr(ffi._parser, '_wgpu_skybox_fast', False))"
    )
    for value, expected in (("0", "False"), (" OFF ", "False"), ("1", "True")):
        result = subprocess.run(
            [sys.executable, "-c", script],
            capture_output=True,
            text=True,
            env={**os.environ, fast_cffi.ENV: value},
            timeout=120,
        )
        assert result.stdout.strip() == expected, result.stderr
    images = []
    for value in ("0", "1"):
        out = tmp_path / f"fast-{value}.png"
        subprocess.run(
            [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out), "--size", "64x48"],
            check=True,
            env={**os.environ, fast_cffi.ENV: value},
            timeout=120,
        )
        images.append(out.read_bytes())
    assert images[0] == images[1]


def test_other_cffi_versions_are_left_alone(monkeypatch):
    import cffi

    monkeypatch.setattr(cffi, "__version__", "0.0.1")
    assert fast_cffi.install() is False
