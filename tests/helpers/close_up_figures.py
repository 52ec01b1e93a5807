"""Print issue 29's figures of a checkout, each against the scene's 4x self, and save
side-by-side crops: ``python tests/helpers/close_up_figures.py [SHOTS_FOLDER]``.

Run from the checkout's root with it on PYTHONPATH (LP_NUM_THREADS=1 keeps lavapipe to
one core). The figures are those tests/studies/test_clean_up_close.py holds to the
issue's targets, and the ones it does not (the default against the seed's preset, the
floor), so a change can be measured before and after.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import wgpu_skybox as ws  # noqa: E402

from helpers import close_up as cu  # noqa: E402


def _row(name, errors):
    return f"{name}: mean {errors['mean']:.2f} p99 {errors['p99']:.1f} max {errors['max']:.0f}"


def crop_pair(a, b, centre, path, half=(80, 90)):
    """A 1280x720 PNG: the crop of ``a`` (left) and of ``b`` (right) around ``centre``
    (x, y), 160x180 pixels each, scaled 4 times with nearest neighbours."""
    from PIL import Image

    x, y = centre
    hx, hy = half
    x0 = int(np.clip(x - hx, 0, a.shape[1] - 2 * hx))
    y0 = int(np.clip(y - hy, 0, a.shape[0] - 2 * hy))
    tiles = [img[y0 : y0 + 2 * hy, x0 : x0 + 2 * hx, :3] for img in (a, b)]
    both = np.concatenate(tiles, axis=1).repeat(4, axis=0).repeat(4, axis=1)
    Image.fromarray(both).save(path)


def centre_of(mask):
    ys, xs = np.nonzero(mask)
    return int(xs.mean()), int(ys.mean())


def main(argv) -> int:
    shots = Path(argv[0]) if argv else None
    size = cu.SIZE
    start = time.perf_counter()
    from dataclasses import replace

    # The default ("fine" for these scenes), the old one, and fine with specular
    # antialiasing (off in every preset: these figures are why).
    variance = replace(ws.QUALITY_PRESETS["fine"], specular_aa="variance")
    for label, quality in (("default", None), ("seed", "seed"), ("specular aa", variance)):
        for name in cu.SPHERE_SCENES:
            scene = cu.load(name)
            a, b = cu.against_own_4x(scene, quality, size)
            for index, sphere in enumerate(scene.spheres):
                mask = cu.sphere_mask(scene, size, index)
                ring = cu.silhouette_pixels(mask)
                counts = cu.sparkles(a, ring).sum(), cu.sparkles(b, ring).sum()
                what = f"{sphere.material} r{sphere.roughness:g}"
                print(
                    f"[{label}] {name} sphere {index} ({what}): sparkles 1x {counts[0]} "
                    f"4x {counts[1]} (ring {ring.sum()}); "
                    + _row("vs 4x", cu.region_errors(a, b, mask))
                )
                if name == "compass" and index == 0:
                    iso = cu.isolated_bright(a, mask).sum(), cu.isolated_bright(b, mask).sum()
                    print(f"[{label}] compass chrome isolated bright: 1x {iso[0]} 4x {iso[1]}")
                    if shots and quality is None:
                        crop_pair(a, b, centre_of(mask), shots / "compass-chrome-1x-vs-4x.png")
                if shots and quality is None and name == "sunrise" and index == 1:
                    ys, xs = np.nonzero(ring)
                    rim = (int(xs[np.argmax(xs)]) - 40, int(ys.mean()))  # the right-hand rim
                    crop_pair(a, b, rim, shots / "sunrise-gold-rim-1x-vs-4x.png")
            if name == "compass":
                far = cu.floor_mask(scene, size, beyond=cu.FAR_FLOOR)
                floor = cu.floor_mask(scene, size)
                sky = cu.first_hits(scene, size)[0] == -1
                border = cu.silhouette_pixels(floor, against=sky)
                print(f"[{label}] compass " + _row("far floor", cu.region_errors(a, b, far)))
                print(f"[{label}] compass " + _row("floor border", cu.region_errors(a, b, border)))
    for name, scene in (("sun 60", cu.sun_at_60()), ("sunset", cu.load("sunset"))):
        mask = cu.sphere_mask(scene, size, cu.GOLD[name])
        few, many = (ws.render(scene=scene, settings=cu.prefilter(scene, n)) for n in (64, 16384))
        print(
            f"rough gold {name}: " + _row("64 vs 16384 samples", cu.region_errors(few, many, mask))
        )
    glow = ws.render(scene=cu.load(cu.GLOW_SCENE), camera=cu.glow_camera())
    lines = cu.longest_equal_run(glow, cu.GLOW_COLUMNS)
    print(f"glow at 5 degrees: longest run {lines} (40 lines), {cu.longest_equal_run(glow)} (all)")
    seed = ws.render(time=1.0)
    import hashlib

    print(f"seed md5 {hashlib.md5(seed.tobytes()).hexdigest()}")
    print(f"{time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
