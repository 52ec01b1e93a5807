"""What the atmosphere's accuracy costs: each pass's GPU time, and each knob's error
against the float64 reference (checks/atmosphere_reference.py), with its frontier.

A row changes one knob from the defaults; its error is the relative RMS of the baked
cube's linear radiance against the reference, over SAMPLES texels above the horizon at
each of ELEVATIONS (the worst of them is the row's error), its time the GPU time of the
passes that build the sky (timestamp queries, median of repeats). The sky-view LUT's
rows (sky_march "lut") give their worst error against the exact march too.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, replace

import numpy as np

from ..model.atmosphere import Atmosphere
from ..model.scene import Scene, Sky
from ..model.settings import SEED_SETTINGS, knob_names, study_label, study_values
from .gpu_timer import GPUTimer

FACE = 64  # the cube the study bakes: the error is per direction, not per pixel
SAMPLES = 1000
ELEVATIONS = (60.0, 10.0, 2.0, -6.0)
SINGLE = ("rayleigh", "mie", "ozone")  # the single-scattering sky the knobs are held to
STUDY = replace(SEED_SETTINGS, texel_format="rgba32float")
# The reference's grid for orders 2-5 of multiple scattering (altitude, sun cosine,
# view cosine, azimuth); the finer one for a full study. Its own convergence is shown
# by the study's "reference grid" line.
GRIDS = {"quick": (12, 24, 24, 12), "full": (16, 96, 32, 16)}


def atmosphere_scene(model: Atmosphere, face_size: int = FACE) -> Scene:
    """The atmosphere alone: no sphere, no floor."""
    return Scene(sky=Sky(atmosphere=model, face_size=face_size), spheres=(), floor=None)


def pass_gpu_ms(device, scene, settings=SEED_SETTINGS, repeats: int = 9) -> dict:
    """The median GPU time (ms) of each of the atmosphere's passes, by name. On lavapipe
    a pass that follows another in one submission shows some of the first one's time
    (the transmittance LUT's, before the multiple-scattering LUT): the split between
    passes is rough, their sum is not."""
    from ..gpu.compute import SkyBuilder
    from ..plan.make import make_plan

    cube = make_plan(scene, settings).cubemap
    builder = SkyBuilder(device, cube.build)
    names = tuple(p.name for p in cube.atmosphere.passes)
    timers = [GPUTimer(device, p.name) for p in cube.atmosphere.passes]
    if not timers[0].available:
        return {}
    times = {p.name: [] for p in cube.atmosphere.passes}
    for _ in range(repeats + 1):  # the first round compiles and warms: left out
        encoder = device.create_command_encoder(label="atmosphere timing encoder")
        builder.encode(encoder, names, [t.pass_writes() for t in timers])
        for timer in timers:
            timer.encode_resolve(encoder)
        device.queue.submit([encoder.finish()])
        for planned, timer in zip(cube.atmosphere.passes, timers):
            times[planned.name].append(timer.read_ms())
    return {name: statistics.median(values[1:]) for name, values in times.items()}


@dataclass
class AtmosphereRow:
    """One measured setting of the atmosphere."""

    knob: str
    value: str
    default: bool
    gpu_ms: float  # every pass that builds the sky, the LUTs included
    error: float  # the worst relative RMS over ELEVATIONS
    errors: dict  # by elevation
    # The sky-view LUT's rows: the worst relative RMS against the exact march at the
    # default settings (the mode it stands in for), else None.
    against_exact: float | None = None


def _directions(altitude: float, radius: float):
    from ..skies.cube_faces import cube_directions

    directions = cube_directions(FACE).reshape(-1, 3)
    horizon = -math.sqrt(altitude * (2 * radius + altitude)) / (radius + altitude)
    return directions, np.flatnonzero(directions[:, 1] > horizon)


def _sample(elevation: float, index, directions):
    """SAMPLES texels above the horizon, away from the sun (its disc is not the sky)."""
    sun = np.asarray(Atmosphere(sun_elevation=elevation).sun)
    away = index[directions[index] @ sun < math.cos(math.radians(2.0))]
    return away[np.random.default_rng(7).choice(len(away), SAMPLES, replace=False)]


def relative_rms(gpu, reference) -> float:
    """sqrt(sum (gpu - reference)^2 / sum reference^2)."""
    return float(np.sqrt(((gpu - reference) ** 2).sum() / (reference**2).sum()))


class Study:
    """The references of the study, computed once, and the rows measured against them."""

    def __init__(self, device, quick: bool = False):
        from ..checks.atmosphere_reference import AtmosphereReference

        self.device = device
        earth = Atmosphere()
        self.directions, index = _directions(earth.altitude, earth.planet_radius)
        self.samples = {e: _sample(e, index, self.directions) for e in ELEVATIONS}
        self.references = {}
        self.exact = {}  # the exact march's samples by (effects, elevation): _exact
        grid = GRIDS["quick" if quick else "full"]
        multiple = AtmosphereReference(Atmosphere())
        multiple.solve_multiple(orders=4, grid=grid)
        for effects in (SINGLE, SINGLE + ("multiple",)):
            for elevation in ELEVATIONS:
                model = Atmosphere(sun_elevation=elevation, effects=effects)
                reference = AtmosphereReference(model)
                reference.adopt_multiple(multiple)
                d = self.directions[self.samples[elevation]]
                self.references[effects, elevation] = reference.sky(d, model.sun)[0]

    def _exact(self, model: Atmosphere, elevation: float):
        """The exact march's sky at the defaults on this elevation's samples (the mode the
        sky-view LUT's rows are held to), baked once for all of them."""
        from ..outputs.sky_export import sky_layers

        key = (model.effects, elevation)
        if key not in self.exact:
            layers = sky_layers(atmosphere_scene(model), STUDY, self.device)
            self.exact[key] = layers.reshape(-1, 3)[self.samples[elevation]].astype(np.float64)
        return self.exact[key]

    def row(self, knob: str, value: str, settings, effects=SINGLE, held_to=None) -> AtmosphereRow:
        """Bake at every elevation under ``settings``; the error against the reference
        of ``held_to`` effects (default: the same ones)."""
        from ..outputs.sky_export import sky_layers

        errors, against_exact = {}, []
        for elevation in ELEVATIONS:
            model = Atmosphere(sun_elevation=elevation, effects=effects)
            layers = sky_layers(atmosphere_scene(model), settings, self.device)
            gpu = layers.reshape(-1, 3)[self.samples[elevation]].astype(np.float64)
            errors[elevation] = relative_rms(gpu, self.references[held_to or effects, elevation])
            if settings.sky_march == "lut":
                against_exact.append(relative_rms(gpu, self._exact(model, elevation)))
        times = pass_gpu_ms(self.device, atmosphere_scene(Atmosphere(effects=effects)), settings)
        return AtmosphereRow(
            knob=knob,
            value=value,
            default=settings == STUDY and held_to in (None, effects),
            gpu_ms=sum(times.values()),
            error=max(errors.values()),
            errors=errors,
            against_exact=max(against_exact) if against_exact else None,
        )


def sweep(quick: bool):
    """(knob, value, settings, effects, held_to) of every row: each knob's study values
    (settings.knob); the multiple-scattering LUT's knobs with that effect on."""
    base = STUDY
    rows = []
    with_multiple = SINGLE + ("multiple",)
    multiple = knob_names("multiple scattering")
    first = ("atmosphere_steps", "transmittance_steps")  # as the table has shown them
    others = [n for n in knob_names(("atmosphere", "multiple scattering")) if n not in first]
    for name in (*first, *others):
        effects = with_multiple if name in multiple else SINGLE
        # The sky-view LUT's knobs are its own: their rows march it (sky_march "lut").
        lut = {"sky_march": "lut"} if name.startswith("sky_view") else {}
        for n in study_values(name, quick):
            settings = replace(base, **lut, **{name: n})
            rows.append((name, study_label(name, n), settings, effects, None))
    # What leaving multiple scattering out costs in error: single against the full sky.
    rows.append(("multiple", "left out", base, SINGLE, with_multiple))
    rows.append(("multiple", "Hillaire LUT", base, with_multiple, with_multiple))
    return rows


def run_atmosphere_study(device, quick: bool = False, progress=None) -> list:
    """Every row of ``sweep``, measured."""
    study = Study(device, quick)
    rows = []
    for knob, value, settings, effects, held_to in sweep(quick):
        rows.append(study.row(knob, value, settings, effects, held_to))
        if progress:
            progress(f"atmosphere {knob}={value}")
    return rows


def format_rows(rows) -> str:
    """The rows as an aligned text table (errors in per cent)."""
    lines = [
        f"{'knob':<20} {'value':<14} {'GPU ms':>8} {'worst':>7}  "
        + " ".join(f"{e:>6g}deg" for e in ELEVATIONS)
    ]
    for r in rows:
        mark = "*" if r.default else " "
        per = " ".join(f"{100 * r.errors[e]:8.2f}%" for e in ELEVATIONS)
        exact = (
            "" if r.against_exact is None else f"  (the exact march: {100 * r.against_exact:.2f}%)"
        )
        lines.append(
            f"{r.knob:<20} {r.value + mark:<14} {r.gpu_ms:8.2f} {100 * r.error:6.2f}%  {per}{exact}"
        )
    return "\n".join(lines)


def pareto_frontier(rows) -> list:
    """The rows no other row beats on both time and error, cheapest first."""
    frontier, best = [], math.inf
    for row in sorted(rows, key=lambda r: (r.gpu_ms, r.error)):
        if row.error < best:
            frontier.append(row)
            best = row.error
    return frontier


def plot_rows(rows, path) -> None:
    """Worst error against GPU time, log axes, one series per knob, the defaults
    ringed, the frontier of the single-scattering knobs drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..gpu.device import adapter_summary
    from ..outputs.png import write_png

    fig, ax = plt.subplots(figsize=(9, 6), dpi=100)
    single = [r for r in rows if r.knob in knob_names("atmosphere")]
    frontier = pareto_frontier(single)
    ax.step(
        [r.gpu_ms for r in frontier],
        [100 * r.error for r in frontier],
        where="post",
        color="black",
        lw=2.5,
        alpha=0.35,
        label="Pareto frontier (single scattering)",
    )
    for k, knob in enumerate(dict.fromkeys(r.knob for r in rows)):
        series = [r for r in rows if r.knob == knob]
        ax.plot(
            [r.gpu_ms for r in series],
            [100 * r.error for r in series],
            marker="osD^vP*"[k % 7],
            color=plt.cm.tab10(k),
            label=knob,
        )
        for r in series:
            ax.annotate(r.value, (r.gpu_ms, 100 * r.error), fontsize=7, alpha=0.7)
            if r.default:
                ax.plot(r.gpu_ms, 100 * r.error, "o", ms=14, mfc="none", mec="black")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"GPU ms to build the sky (face {FACE}, LUTs included)")
    ax.set_ylabel("worst relative RMS error over the sun elevations (%)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(
        f"wgpu-skybox atmosphere: error against the float64 integral\non {adapter_summary()}"
    )
    fig.tight_layout()
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())
    plt.close(fig)
    write_png(path, image)


def run_atmosphere_bench(quick=False, json_path=None, plot_path=None) -> list:
    """Run the study and report it: the table, optional JSON and plot."""
    import json
    import sys
    from dataclasses import asdict

    from ..gpu.device import adapter_summary, get_device
    from ..runtime.atomic_file import write_atomically

    device = get_device()
    rows = run_atmosphere_study(
        device, quick, progress=lambda label: print(label, file=sys.stderr, flush=True)
    )
    grid = GRIDS["quick" if quick else "full"]
    print(
        f"wgpu-skybox atmosphere at face {FACE} on {adapter_summary()}: worst relative RMS "
        f"over {SAMPLES} directions above the horizon at each sun elevation, against the "
        f"float64 integral (500 + 200 steps; orders 2-5 on a {grid} grid); * the default"
    )
    print(format_rows(rows))
    frontier = pareto_frontier([r for r in rows if r.knob in knob_names("atmosphere")])
    print("Pareto frontier: " + ", ".join(f"{r.knob}={r.value}" for r in frontier))
    if json_path:
        data = {"adapter": adapter_summary(), "grid": list(grid), "rows": [asdict(r) for r in rows]}
        text = json.dumps(data, indent=2, default=str).encode()
        write_atomically(json_path, lambda file: file.write(text), through_links=True)
    if plot_path:
        plot_rows(rows, plot_path)
    return rows
