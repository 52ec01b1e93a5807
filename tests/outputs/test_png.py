"""The PNG encoder: every path (RGB or RGBA, ISA-L or zlib) decodes to the same pixels."""

import io
import platform
import zlib

import numpy as np
import pytest
from PIL import Image

from wgpu_skybox.outputs import png
from wgpu_skybox.outputs.png import SEQUENCE_LEVEL, SNAPSHOT_LEVEL, encode_png

from helpers import IN_CI

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


def decode(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as image:
        image.load()
        return np.asarray(image)


def random_image(height, width, channels, opaque=True, seed=0):
    image = np.random.default_rng(seed).integers(0, 256, (height, width, channels), np.uint8)
    if channels == 4 and opaque:
        image[..., 3] = 255
    return image


# The machines pyproject.toml asks for isal on (it has wheels for them).
ISAL_MACHINES = ("x86_64", "AMD64", "aarch64", "arm64")
SHAPES = [(480, 640), (3, 5), (7, 3), (1, 1), (2, 2), (1, 4097)]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("level", [SEQUENCE_LEVEL, SNAPSHOT_LEVEL])
@pytest.mark.parametrize("fast", [True, False], ids=["isal", "zlib"])
def test_every_path_decodes_to_the_pixels(monkeypatch, shape, level, fast):
    if fast and png._fast_zlib is None:
        if IN_CI and platform.machine() in ISAL_MACHINES:
            pytest.fail("CI=true and isal is missing: pip install -e . installs it here")
        # Elsewhere (no isal wheel for this machine) the zlib variant below still runs.
        pytest.skip("isal has no wheel for this platform; the zlib path is tested")
    if not fast:
        monkeypatch.setattr(png, "_fast_zlib", None)
    opaque = random_image(*shape, 4, seed=1)
    out = decode(encode_png(opaque, level))
    assert out.shape == (*shape, 3)  # opaque RGBA is written as RGB
    np.testing.assert_array_equal(out, opaque[..., :3])
    translucent = opaque.copy()
    translucent[-1, -1, 3] = 7
    np.testing.assert_array_equal(decode(encode_png(translucent, level)), translucent)
    rgb = random_image(*shape, 3, seed=2)
    np.testing.assert_array_equal(decode(encode_png(rgb, level)), rgb)
    kept = decode(encode_png(opaque, level, opaque_as_rgb=False))  # as sequences write
    assert kept.shape == (*shape, 4)
    np.testing.assert_array_equal(kept, opaque)


def test_a_strided_view_is_encoded_as_its_pixels():
    image = random_image(10, 12, 4)
    view = image[::2, 1::3]  # neither C-contiguous nor a whole texel row
    np.testing.assert_array_equal(decode(encode_png(view)), view[..., :3])


def test_the_stream_is_plain_zlib_with_unfiltered_rows():
    image = random_image(5, 8, 4)
    data = encode_png(image, SEQUENCE_LEVEL)
    start = data.index(b"IDAT") + 4
    length = int.from_bytes(data[start - 8 : start - 4], "big")
    rows = np.frombuffer(zlib.decompress(data[start : start + length]), np.uint8)
    rows = rows.reshape(5, 1 + 8 * 3)
    assert np.all(rows[:, 0] == 0)  # filter type "none" on every row
    np.testing.assert_array_equal(rows[:, 1:].reshape(5, 8, 3), image[..., :3])


@pytest.mark.parametrize(
    "bad", [np.zeros((4, 4), np.uint8), np.zeros((4, 4, 2), np.uint8), np.zeros((4, 4, 4))]
)
def test_other_arrays_are_refused(bad):
    with pytest.raises(ValueError, match="HxWx3 or HxWx4 uint8"):
        encode_png(bad)
