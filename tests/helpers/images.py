"""Reading images back and comparing them with expectations, in 8-bit levels."""

from __future__ import annotations

import numpy as np

from helpers import REPO


def read_png(path) -> np.ndarray:
    """An image file as an HxWxC uint8 array."""
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"))


OUTPUT = REPO / "tests" / "output"  # failure images land here (git-ignored)


def levels(image, expected01) -> np.ndarray:
    """|image - 255 expected| per channel, in 8-bit levels (HxWx3 float)."""
    return np.abs(image[..., :3].astype(np.float64) - 255.0 * np.asarray(expected01)[..., :3])


def near(mask, grow: int = 1) -> np.ndarray:
    """``mask`` grown by ``grow`` pixels in x and y."""
    grown = mask.copy()
    for _ in range(grow):
        step = grown.copy()
        for axis in (0, 1):
            for shift in (1, -1):
                step |= np.roll(grown, shift, axis=axis)
        grown = step
    return grown


def away_from_edges(labels, grow: int = 1) -> np.ndarray:
    """Pixels whose neighbourhood holds one label only: no silhouette or seam nearby.

    At a geometric edge one sample a pixel cannot match an analytic reference (that
    is aliasing, measured by the accuracy study), so pixel tests compare the rest.
    """
    labels = np.asarray(labels)
    edge = np.zeros(labels.shape, bool)
    for axis in (0, 1):
        changed = np.diff(labels, axis=axis) != 0
        pad = [(0, 0), (0, 0)]
        pad[axis] = (0, 1)
        edge |= np.pad(changed, pad)
        pad[axis] = (1, 0)
        edge |= np.pad(changed, pad)
    return ~near(edge, grow)


# Where nothing aliases, a pixel differs from the formulas by the 8-bit cube map's
# truncation (below 1 level), linear filtering between texels, and the target's own
# rounding (half a level): within 2 levels, 1.5 for 99 % of them.
SMOOTH_P99, SMOOTH_MAX = 1.5, 2.0


def assert_levels(
    image, expected01, mask, *, p99: float = SMOOTH_P99, most: float = SMOOTH_MAX, name: str
) -> None:
    """Over ``mask``: the 99th percentile and the maximum of the error, in levels.

    On failure the actual, expected and difference images are written to
    tests/output/NAME/ and the message says where.
    """
    diff = levels(image, expected01).max(axis=-1)
    values = diff[mask]
    assert values.size > 0, "the mask selects no pixel"
    measured_p99, measured_max = float(np.percentile(values, 99)), float(values.max())
    if measured_p99 <= p99 and measured_max <= most:
        return
    from PIL import Image

    folder = OUTPUT / name
    folder.mkdir(parents=True, exist_ok=True)
    expected8 = np.clip(np.rint(255.0 * np.asarray(expected01)[..., :3]), 0, 255).astype(np.uint8)
    shown = np.where(mask, np.clip(diff * 16, 0, 255), 0).astype(np.uint8)
    Image.fromarray(np.ascontiguousarray(image[..., :3])).save(folder / "actual.png")
    Image.fromarray(expected8).save(folder / "expected.png")
    Image.fromarray(shown).save(folder / "difference-x16.png")
    raise AssertionError(
        f"{name}: p99 {measured_p99:.2f} (allowed {p99}), max {measured_max:.2f} "
        f"(allowed {most}) over {values.size} pixels; images in {folder}"
    )
