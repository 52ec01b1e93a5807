"""A frame that shows itself (wgpu_skybox/outputs/picture.py): ``render()``'s result is
displayed by IPython's own formatter as the PNG of its pixels, and behaves to numpy code
as the plain array it is: the same bytes, arithmetic and comparisons giving plain
arrays, slices staying pictures of what they cut out."""

import hashlib
import io

import numpy as np
from PIL import Image

import wgpu_skybox as ws
from wgpu_skybox.outputs.picture import Picture, as_picture

SEED_FRAME_MD5 = "8d11331849b24717f98d48173f30031b"  # render(time=1.0), the seed's bytes


def _png_pixels(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)))


def test_a_rendered_frame_is_a_picture_with_the_seed_bytes(device):
    frame = ws.render(time=1.0)
    assert isinstance(frame, Picture) and isinstance(frame, np.ndarray)
    assert frame.dtype == np.uint8 and frame.shape == (480, 640, 4)
    assert hashlib.md5(frame.tobytes()).hexdigest() == SEED_FRAME_MD5
    plain = ws.OffscreenRenderer(device).render(1.0, (640, 480))
    assert type(plain) is np.ndarray and np.array_equal(frame, plain)


def test_ipython_displays_it_as_the_png_of_its_pixels(device):
    from IPython.core.interactiveshell import InteractiveShell

    frame = ws.render(time=1.0, size=(64, 48))
    formats, _ = InteractiveShell.instance().display_formatter.format(frame)
    assert "image/png" in formats and "text/plain" in formats
    shown = _png_pixels(formats["image/png"])
    # Every alpha is 255: the PNG is RGB, its pixels the frame's exactly.
    assert (frame[..., 3] == 255).all()
    assert np.array_equal(shown, np.asarray(frame)[..., :3])
    crop = frame[10:30, 5:45]
    assert isinstance(crop, Picture)
    assert np.array_equal(_png_pixels(crop._repr_png_()), np.asarray(frame)[10:30, 5:45, :3])


def test_what_is_not_an_8_bit_image_shows_as_text(device):
    frame = ws.render(time=1.0, size=(16, 12))
    for value in (frame[..., 0], frame[0], frame.astype(np.float32), frame[:0]):
        assert value._repr_png_() is None  # IPython falls back to the text repr


def test_numpy_code_gets_plain_arrays_and_the_same_numbers(device):
    frame = ws.render(time=1.0, size=(32, 24))
    plain = np.array(frame, copy=True).view(np.ndarray)
    assert type(np.asarray(frame)) is np.ndarray
    assert np.shares_memory(np.asarray(frame), frame)  # a view, no copy
    for result, expected in (
        (frame.astype(np.int32) + 1, plain.astype(np.int32) + 1),
        (frame == 255, plain == 255),
        (np.abs(frame.astype(int) - 128), np.abs(plain.astype(int) - 128)),
        (frame[..., :3] // 2, plain[..., :3] // 2),
    ):
        assert type(result) is np.ndarray and np.array_equal(result, expected)
    assert frame.mean() == plain.mean() and frame.max() == plain.max()
    assert frame[3, 4].tolist() == plain[3, 4].tolist()
    frame[0, 0] = (1, 2, 3, 4)  # writable, like any frame
    assert np.asarray(frame)[0, 0].tolist() == [1, 2, 3, 4]


def test_as_picture_is_a_view():
    image = np.zeros((2, 3, 4), np.uint8)
    picture = as_picture(image)
    picture[1, 2, 0] = 9
    assert image[1, 2, 0] == 9 and isinstance(picture, Picture)
