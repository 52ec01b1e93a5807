"""``wgpu-skybox bench accuracy``: what each quality knob costs in time and buys in accuracy.

Every setting renders the seed's frame at t = 1 s and is compared with a ground
truth rendered with the analytic sky and the analytic sphere at 8x8 supersampling.
Each row changes one knob from the seed's settings; the last row is the "fine" preset.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..gpu.device import adapter_summary, get_device
from ..gpu.offscreen import OffscreenRenderer
from ..model.atmosphere import Atmosphere
from ..model.scene import SEED_SCENE, CameraRig, Floor, Scene, Sky, Sphere
from ..model.settings import (
    QUALITY_PRESETS,
    SEED_SETTINGS,
    SUN_DISC_MODES,
    RenderSettings,
    knobs,
    study_label,
    study_reference,
    study_row,
    study_values,
)
from ..runtime.atomic_file import write_atomically
from .close_up import CLOSE_UP_ROWS, close_up_rows
from .timers import (
    bake_seconds,
    gpu_frame_ms,
    interleaved_gpu_ms,
    irradiance_seconds,
    prefilter_seconds,
)

STUDY_TIME = 1.0
# The knobs of these groups change the seed's frame: the sweep's rows. The prefilter's
# rows have a reference of their own, the atmosphere's a study of their own.
FRAME_GROUPS = ("cube", "sun", "frame", "antialiasing")
# Each of their knobs at its exact value (settings.knob's ``reference``): the analytic sky
# and sphere at 8x8 samples a pixel. 4x4 alone differs from it by p99 3 and max 15
# levels, as much as the best settings' own error, so it could not tell them apart.
GROUND_TRUTH = RenderSettings(
    **{
        k.name: k.metadata["reference"]
        for k in knobs(FRAME_GROUPS)
        if k.metadata["reference"] is not None
    }
)
# The prefilter rows: the seed's frame with a rough chrome sphere, against the same
# frame prefiltered with many samples (a Monte Carlo reference).
ROUGH_SCENE = replace(
    SEED_SCENE, spheres=(replace(SEED_SCENE.spheres[0], material="chrome", roughness=0.5),)
)
PREFILTER_REFERENCE = study_reference("prefilter_samples")
PREFILTER_ROW = study_row("prefilter_samples")
# Rows held to references of their own (not the seed frame's truth): never on its frontier.
OWN_REFERENCE_ROWS = (PREFILTER_ROW, "irradiance", "sun_disc", *CLOSE_UP_ROWS)
# The irradiance row: the seed's floor lit by the sky (in linear light), against the
# same frame lit by the exact integral of the cube.
LIT_SCENE = replace(SEED_SCENE, floor=replace(SEED_SCENE.floor, lit="sky"), color="srgb")


@dataclass
class Row:
    """One measured setting (the JSON row)."""

    knob: str
    value: str
    default: bool
    bake_ms: float | None
    frame_ms: float
    memory_bytes: int
    mean: float
    p99: float
    max: float
    psnr: float
    interior_mean: float  # the same error away from geometric edges (no aliasing)
    interior_max: float


def _settings_sweep(quick: bool):
    """(knob, value label, settings, face size, is default) for every row.

    The values are each knob's study values (settings.knob). A row is the default one
    when it is the seed's: its settings are SEED_SETTINGS and its face size the seed
    sky's.
    """
    seed_size = SEED_SCENE.sky.face_size
    seed = SEED_SETTINGS
    rows = []

    def each_value(name):  # a row a study value of knob ``name``, the others the seed's
        for value in study_values(name, quick):
            settings = replace(seed, **{name: value})
            rows.append((study_row(name), study_label(name, value), settings, seed_size))

    sizes = (16, 64, 256, 1024) if quick else (16, 32, 64, 128, 256, 512, 1024, 2048)
    for n in sizes:
        rows.append(("face_size", str(n), seed, n))
    each_value("texel_format")
    for fmt in study_values("texel_format", quick):
        for mode in study_values("quantize", quick):
            settings = replace(seed, texel_format=fmt, quantize=mode)
            rows.append(("quantize", f"{mode} ({fmt})", settings, seed_size))
    each_value("bake")
    tessellations = (
        ((6, 8), (24, 32), (48, 64), (192, 256))
        if quick
        else ((6, 8), (12, 16), (24, 32), (48, 64), (96, 128), (192, 256))
    )
    for sphere in study_values("sphere", quick):
        if sphere != "mesh":
            rows.append(("sphere", sphere, replace(seed, sphere=sphere), seed_size))
            continue
        for bands, segments in tessellations:  # the mesh, at the seed's 48x64 and around it
            settings = replace(seed, sphere="mesh", sphere_bands=bands, sphere_segments=segments)
            rows.append(("sphere", f"mesh {bands}x{segments}", settings, seed_size))
    each_value("msaa")
    each_value("sky")
    # Antialiasing by analysis: each part on its own, then the preset of all of them.
    each_value("checker")
    each_value("sun_edge")
    covered = replace(seed, sky="analytic", sun_edge="coverage")
    rows.append(("sun_edge", "coverage (analytic sky)", covered, seed_size))
    rows.append(("msaa_shading", "sample (msaa 1)", seed, seed_size))
    for shading in study_values("msaa_shading", quick):
        settings = replace(seed, msaa=4, msaa_shading=shading)
        rows.append(("msaa_shading", f"{shading} (msaa 4)", settings, seed_size))
        filtered = replace(settings, checker="filtered")
        rows.append(("msaa_shading", f"{shading} (msaa 4, filtered)", filtered, seed_size))
    rows.append(("quality", "seed", QUALITY_PRESETS["seed"], seed_size))
    rows.append(("quality", "fine", QUALITY_PRESETS["fine"], seed_size))
    # Every other knob of the frame's groups gets a row a study value, so a knob added
    # in settings.py is in the study too (supersample has none: the truth is its own).
    swept = {row[0] for row in rows}
    for knob in knobs(FRAME_GROUPS):
        if study_row(knob.name) not in swept:
            each_value(knob.name)
    return [(*row, row[2] == seed and row[3] == seed_size) for row in rows]


def image_error(image: np.ndarray, truth: np.ndarray, interior=None) -> dict:
    """Mean, 99th percentile and max absolute difference in levels, and PSNR in dB.

    ``interior`` (an HxW mask) adds the mean and max over those pixels only.
    """
    diff = np.abs(image[..., :3].astype(np.float64) - truth[..., :3].astype(np.float64))
    mse = float(np.mean(diff**2))
    error = {
        "mean": float(diff.mean()),
        "p99": float(np.percentile(diff, 99)),
        "max": float(diff.max()),
        "psnr": math.inf if mse == 0 else 10 * math.log10(255.0**2 / mse),
    }
    if interior is not None:
        error["interior_mean"] = float(diff[interior].mean())
        error["interior_max"] = float(diff[interior].max())
    return error


def interior_mask(truth: np.ndarray, single_sample: np.ndarray) -> np.ndarray:
    """Pixels away from geometric edges: where one sample already equals the truth.

    Edge pixels (where supersampling changes the value by more than 2 levels) and
    their neighbours are left out, so what remains measures shading, not aliasing.
    """
    diff = np.abs(truth[..., :3].astype(int) - single_sample[..., :3].astype(int)).max(axis=-1)
    edge = diff > 2
    grown = edge.copy()
    grown[1:] |= edge[:-1]
    grown[:-1] |= edge[1:]
    grown[:, 1:] |= edge[:, :-1]
    grown[:, :-1] |= edge[:, 1:]
    return ~grown


def measure(device, scene, settings, size, truth, frames: int, interior=None) -> dict:
    """GPU frame time over ``frames`` frames, memory, and the error against ``truth``."""
    renderer = OffscreenRenderer(device, scene=scene, settings=settings)
    image = renderer.render(STUDY_TIME, size)
    result = {
        "frame_ms": gpu_frame_ms(renderer, frames, size, time=STUDY_TIME),
        "memory_bytes": renderer.scene_renderer.texture_memory_bytes,
    }
    return result | image_error(image, truth, interior)


def ground_truth(device, size) -> np.ndarray:
    """The reference frame: analytic sky and sphere, 8x8 samples per pixel."""
    return OffscreenRenderer(device, settings=GROUND_TRUTH).render(STUDY_TIME, size)


class _Progress:
    def __init__(self, total: int, stream=sys.stderr):
        self.total, self.done, self.stream = total, 0, stream
        self.tty = stream.isatty()

    def step(self, label: str) -> None:
        self.done += 1
        width = 30
        filled = width * self.done // self.total
        line = f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} {label}"
        if self.tty:
            self.stream.write("\r" + line.ljust(78)[:78])
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def run_study(quick: bool = False, size=(320, 240), frames: int | None = None, progress=True):
    """Measure every row of the sweep; returns a list of Row."""
    device = get_device()
    frames = frames or (5 if quick else 15)
    sweep = _settings_sweep(quick)
    bar = _Progress(len(sweep) + 1) if progress else None
    truth = ground_truth(device, size)
    single = OffscreenRenderer(device, settings=replace(GROUND_TRUTH, supersample=1))
    interior = interior_mask(truth, single.render(STUDY_TIME, size))
    if bar:
        bar.step("ground truth")
    rows = []
    for knob, value, settings, face_size, is_default in sweep:
        scene = SEED_SCENE.with_sky(face_size=face_size)
        measured = measure(device, scene, settings, size, truth, frames, interior)
        bake_ms = None
        if settings.sky == "cube":
            bake_ms = 1000 * bake_seconds(device, face_size, settings, 3 if quick else 5)
        rows.append(Row(knob=knob, value=value, default=is_default, bake_ms=bake_ms, **measured))
        if bar:
            bar.step(f"{knob}={value}")
    rows += prefilter_rows(device, quick, size, frames) + irradiance_rows(device, size, frames)
    rows += sun_rows(device, size, frames)
    return rows + close_up_rows(device, quick, size, frames, measure, Row)


def exact_irradiance_up(layers: np.ndarray) -> np.ndarray:
    """E(+Y), the sum of every texel's radiance times cos(theta) d(omega), in float64."""
    from ..skies.cube_faces import face_directions

    n = layers.shape[1]
    s = (np.arange(n) + 0.5) / n * 2 - 1
    ss, tt = np.meshgrid(s, s)
    solid = (2.0 / n) ** 2 / (1 + ss**2 + tt**2) ** 1.5
    total = np.zeros(3)
    for face in range(6):
        cosine = np.maximum(face_directions(face, n)[..., 1], 0.0) * solid
        total += np.tensordot(cosine, layers[face], axes=([0, 1], [0, 1]))
    return total


def irradiance_rows(device, size, frames: int) -> list:
    """The row of the diffuse light's order-2 harmonics: the lit floor's frame against
    the same frame lit by the exact integral of the cube (the harmonics' own error:
    order 2 smooths the sun's glow); "bake ms" is the projection's time."""
    from ..gpu.cube_texture import read_cube
    from ..skies.colour import srgb_to_linear

    reference = OffscreenRenderer(device, LIT_SCENE)
    cube = reference.scene_renderer.cube_texture
    exact = exact_irradiance_up(srgb_to_linear(read_cube(device, cube)[..., :3] / 255.0))
    # Harmonics that evaluate to the exact E(+Y) on the floor: the constant term alone.
    coefficients = np.zeros((9, 4), np.float32)
    coefficients[0, :3] = exact / 0.282095
    buffer = reference.scene_renderer.resources.irradiance_buffer
    device.queue.write_buffer(buffer, 0, coefficients)
    truth = reference.render(STUDY_TIME, size)
    measured = measure(device, LIT_SCENE, SEED_SETTINGS, size, truth, frames)
    measured |= {"interior_mean": measured["mean"], "interior_max": measured["max"]}
    row = Row(
        knob="irradiance",
        value="order-2 harmonics",
        default=True,  # how the diffuse light is always made, when a scene asks for it
        bake_ms=1000 * irradiance_seconds(device, reference.scene_renderer.sky_cube),
        **measured,
    )
    return [row]


def prefilter_rows(device, quick: bool, size, frames: int) -> list:
    """Rows of the GGX prefilter's sample count, a rough sphere against a reference
    prefiltered with PREFILTER_REFERENCE samples; "bake ms" is the prefilter's time."""
    reference = replace(SEED_SETTINGS, prefilter_samples=PREFILTER_REFERENCE)
    truth = OffscreenRenderer(device, ROUGH_SCENE, reference).render(STUDY_TIME, size)
    face_size = ROUGH_SCENE.sky.face_size
    rows = []
    for samples in study_values("prefilter_samples", quick):
        settings = replace(SEED_SETTINGS, prefilter_samples=samples)
        measured = measure(device, ROUGH_SCENE, settings, size, truth, frames)
        measured |= {"interior_mean": measured["mean"], "interior_max": measured["max"]}
        rows.append(
            Row(
                knob=PREFILTER_ROW,
                value=study_label("prefilter_samples", samples),
                default=samples == SEED_SETTINGS.prefilter_samples,
                bake_ms=1000 * prefilter_seconds(device, face_size, samples),
                **measured,
            )
        )
    return rows


# The sun rows: the physical sky with its sun in view, a rough gold sphere and the floor it
# lights (faces of 64: what is measured is the frame), its disc drawn per pixel or baked
# into the cube, against the drawn sun at 4 x 4 samples a pixel (what is left is aliasing,
# and for the baked disc its size, its square and the metal's flecks).
SUN_SCENE = Scene(
    sky=Sky(atmosphere=Atmosphere(sun_elevation=12.0, sun_azimuth=0.0), face_size=64),
    camera=CameraRig(eye=(0.0, 1.4, 5.6), target=(0.0, 1.9, -1.0), fov=40),
    spheres=(Sphere(center=(1.1, 0.9, 0.4), radius=0.9, material="gold", roughness=0.3),),
    floor=Floor(lit="sky"),
)


def sun_rows(device, size, frames: int) -> list:
    """Rows of the physical sky's sun, drawn per pixel (the default) or baked into the
    cube, against the drawn sun at 4 x 4 samples a pixel."""
    reference = replace(SEED_SETTINGS, supersample=4)
    truth = OffscreenRenderer(device, SUN_SCENE, reference).render(STUDY_TIME, size)
    rows = []
    for mode in SUN_DISC_MODES:
        settings = replace(SEED_SETTINGS, sun_disc=mode)
        measured = measure(device, SUN_SCENE, settings, size, truth, frames)
        measured |= {"interior_mean": measured["mean"], "interior_max": measured["max"]}
        default = mode == SEED_SETTINGS.sun_disc
        rows.append(Row(knob="sun_disc", value=mode, default=default, bake_ms=None, **measured))
    return rows


def format_table(rows) -> str:
    """The rows as an aligned text table."""
    header = (
        "knob",
        "value",
        "bake ms",
        "frame ms",
        "memory MiB",
        "mean",
        "p99",
        "max",
        "PSNR dB",
        "inner mean",
        "inner max",
    )
    lines = [header]
    for r in rows:
        lines.append(
            (
                r.knob,
                r.value + (" *" if r.default else ""),
                "-" if r.bake_ms is None else f"{r.bake_ms:.2f}",
                f"{r.frame_ms:.2f}",
                f"{r.memory_bytes / 2**20:.2f}",
                f"{r.mean:.3f}",
                f"{r.p99:.1f}",
                f"{r.max:.0f}",
                "inf" if math.isinf(r.psnr) else f"{r.psnr:.1f}",
                f"{r.interior_mean:.3f}",
                f"{r.interior_max:.0f}",
            )
        )
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    out = [
        "  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(line, widths)))
        for line in lines
    ]
    out.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(out) + (
        "\n(* = the seed's setting, in the close-up rows the default's; errors in 8-bit"
        " levels against the 8x8-supersampled analytic frame, in the close-up rows against"
        " their own reference;\n inner = pixels away from geometric edges, i.e. without"
        " aliasing)"
    )


def pareto_frontier(rows, cost: str = "frame_ms", error: str = "mean") -> list:
    """The rows no other row beats on both: for each error level, the cheapest row
    that reaches it (sorted by cost, each with less error than every cheaper one)."""
    frontier, best = [], math.inf
    for row in sorted(rows, key=lambda r: (getattr(r, cost), getattr(r, error))):
        if getattr(row, error) < best:
            frontier.append(row)
            best = getattr(row, error)
    return frontier


def plot_rows(rows, path) -> None:
    """Error against time, log axes, one series per knob, the defaults ringed.

    Columns: GPU frame time and cube-map bake time; rows: the mean error over the
    whole frame and over the pixels away from edges (shading error alone).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outputs.png import write_png

    fig, axes = plt.subplots(2, 2, figsize=(14, 9), dpi=100)
    markers = "osD^vP*XhdH"
    for column, (key, xlabel) in enumerate(
        (("frame_ms", "GPU frame time (ms)"), ("bake_ms", "cube map bake + upload (ms)"))
    ):
        for row, (metric, ylabel) in enumerate(
            (("mean", "mean error, whole frame"), ("interior_mean", "mean error, away from edges"))
        ):
            ax = axes[row][column]
            if key == "frame_ms":  # the cheapest setting for each error level
                same_truth = [r for r in rows if r.knob not in OWN_REFERENCE_ROWS]
                frontier = pareto_frontier(same_truth, key, metric)
                ax.step(
                    [r.frame_ms for r in frontier],
                    [max(getattr(r, metric), 1e-3) for r in frontier],
                    where="post",
                    color="black",
                    lw=2.5,
                    alpha=0.35,
                    label="Pareto frontier",
                )
            for k, knob in enumerate(dict.fromkeys(r.knob for r in rows)):  # rows' order
                series = [r for r in rows if r.knob == knob and getattr(r, key) is not None]
                if not series:
                    continue
                x = [getattr(r, key) for r in series]
                y = [max(getattr(r, metric), 1e-3) for r in series]  # log axes cannot show 0
                colour = plt.cm.tab20(k)
                ax.plot(
                    x, y, marker=markers[k % len(markers)], color=colour, label=knob, alpha=0.85
                )
                for r, xi, yi in zip(series, x, y):
                    if r.default:
                        ax.plot(xi, yi, "o", ms=14, mfc="none", mec="black")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(f"{ylabel} (8-bit levels)")
            ax.grid(True, which="both", alpha=0.3)
    # One legend beside the panels (the frame-time panel has every series), not over them.
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8)
    fig.suptitle(
        f"wgpu-skybox: accuracy against time on {adapter_summary()}\n"
        "against the analytic frame at 8x8 supersampling (the close-up rows against their "
        "own references); ringed: the seed's setting (close-up rows: the default's)"
    )
    fig.tight_layout(rect=(0.0, 0.0, 0.85, 1.0))
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())
    plt.close(fig)
    write_png(path, image)


def write_json(rows, path, preset_cost=None) -> None:
    """Write ``{"adapter": ..., "rows": [...], "preset_cost": {...}}`` atomically; an
    infinite PSNR is null."""
    data = {
        "adapter": adapter_summary(),
        "preset_cost": preset_cost,
        "rows": [
            {
                k: (None if isinstance(v, float) and math.isinf(v) else v)
                for k, v in asdict(r).items()
            }
            for r in rows
        ],
    }
    text = json.dumps(data, indent=2).encode()
    write_atomically(path, lambda file: file.write(text), through_links=True)


def preset_cost(size=(320, 240), frames: int = 60) -> dict:
    """The "fine" preset's GPU frame time against the seed's, frames interleaved."""
    device = get_device()
    renderers = [
        OffscreenRenderer(device, settings=QUALITY_PRESETS[name]) for name in ("seed", "fine")
    ]
    seed_ms, fine_ms = interleaved_gpu_ms(renderers, frames, size, time=STUDY_TIME)
    return {"seed_ms": seed_ms, "fine_ms": fine_ms, "ratio": fine_ms / seed_ms}


def run_accuracy_bench(quick=False, json_path=None, plot_path=None, size=(320, 240)):
    """Run the study and report it: table on stdout, optional JSON and plot."""
    rows = run_study(quick=quick, size=size)
    cost = preset_cost(size, 20 if quick else 60)
    print(
        f"wgpu-skybox accuracy at {size[0]}x{size[1]}, t = {STUDY_TIME} s, on {adapter_summary()}"
    )
    print(format_table(rows))
    print(
        f"fine / seed GPU frame time, frames interleaved: {cost['ratio']:.2f} "
        f"({cost['fine_ms']:.2f} ms / {cost['seed_ms']:.2f} ms)"
    )
    if json_path:
        write_json(rows, json_path, cost)
    if plot_path:
        plot_rows(rows, plot_path)
    return rows
