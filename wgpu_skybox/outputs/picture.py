"""A frame that shows itself: in a notebook cell ``render()``'s result is the picture, and
to numpy code it is an ndarray like any other.

IPython and Jupyter display any object with a ``_repr_png_`` method as that PNG. A
``Picture`` is an ndarray subclass that has one, and nothing else of its own: its bytes,
shape, dtype, indexing and methods are numpy's. Slices and crops stay Pictures (a crop
shows itself too); a ufunc's result (``frame + 1``, ``frame == 255``, ``np.abs(a - b)``)
is a plain ndarray, as are ``np.asarray(frame)`` and ``np.array(frame)``.
"""

from __future__ import annotations

import functools

import numpy as np

from ..gpu import offscreen
from .png import encode_png

__all__ = ["Picture", "render"]


class Picture(np.ndarray):
    """An HxWx4 (or HxWx3) uint8 frame that notebooks display as a PNG."""

    def __array_wrap__(self, array, context=None, return_scalar=False):
        # Arithmetic and comparisons make numbers, not pictures: a plain array.
        result = np.asarray(array)
        return result[()] if return_scalar else result

    def _repr_png_(self) -> bytes | None:
        """The PNG IPython shows; None (the text repr) for anything that is not an
        8-bit RGB or RGBA image (a channel, a row, an int copy)."""
        shape_ok = self.ndim == 3 and self.shape[2] in (3, 4) and self.size > 0
        if self.dtype != np.uint8 or not shape_ok:
            return None
        return encode_png(np.ascontiguousarray(self.view(np.ndarray)))


def as_picture(image: np.ndarray) -> Picture:
    """``image`` as a Picture: a view of the same memory, no copy."""
    return np.asarray(image).view(Picture)


@functools.wraps(offscreen.render, assigned=("__name__", "__qualname__"))
def render(*args, **kwargs) -> Picture:
    return as_picture(offscreen.render(*args, **kwargs))


# The offscreen render's own words, and what a Picture adds to them.
render.__doc__ = (offscreen.render.__doc__ or "").rstrip() + (
    "\n\n    The image is a Picture: a numpy array that a notebook cell displays as the\n"
    "    picture (``_repr_png_``); ``np.asarray(image)`` is the plain array.\n"
)
