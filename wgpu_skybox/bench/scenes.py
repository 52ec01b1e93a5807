"""``wgpu-skybox bench scenes``: what each scene effect costs, frames interleaved."""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

from ..gpu.device import adapter_summary, get_device
from ..gpu.offscreen import OffscreenRenderer
from ..model.atmosphere import EFFECTS, Atmosphere
from ..model.scene import SEED_SCENE, CameraRig, Floor, Scene, Sky, Sphere
from ..model.settings import SEED_SETTINGS, resolve_settings
from .speed import load_average, write_json
from .timers import frame_seconds, gpu_frame_ms

MOVING_SUN = "sunrise, the sun moving every frame (sky-view LUT)"


def moved_sun_steps(renderer, repeats: int = 5) -> dict:
    """The wall ms of each kind of step a moved sun runs again (the radiance chain's and
    the prefilter's levels together), each run alone and waited for: median of
    ``repeats``."""
    scene_renderer = renderer.scene_renderer
    builder, device = scene_renderer.sky_cube.builder, renderer.device
    kinds = {}
    for step in scene_renderer.plan.cubemap.build.steps:
        if step.again == "sun":
            kind = step.name.rsplit(" ", 1)[0] if " mip " in step.name else step.name
            kinds.setdefault(kind, []).append(step.name)
    times = {}
    for kind, names in kinds.items():
        samples = []
        for _ in range(repeats):
            start = time.perf_counter()
            builder.run(tuple(names))
            device.queue.on_submitted_work_done_sync()
            samples.append(1000 * (time.perf_counter() - start))
        times[kind] = statistics.median(samples)
    return times


def scene_variants() -> dict:
    """The scenes whose frame times show what each effect costs: name -> scene (drawn at
    its default quality: "fine" for every scene but the seed's) or (scene, settings)."""
    fixed = CameraRig(eye=(4.5, 2.2, 0.0))
    seed = replace(SEED_SCENE, camera=fixed)
    grid = tuple(
        Sphere(
            center=(1.6 * (i % 4) - 2.4, 0.35, 1.6 * (i // 4) - 2.4),
            radius=0.35,
            material=("chrome", "gold", "copper", "steel")[i % 4],
        )
        for i in range(16)
    )
    # The physical sky's sun (face 64: what is timed is the frame, not the bake): drawn
    # per pixel with the metal's GGX over it and the sphere's shadow; the same scene with
    # no sun; and the disc alone (a mirror, an unlit floor: no shadow is built).
    model = Atmosphere(sun_elevation=30.0, sun_azimuth=140.0)
    lit_sky = Sky(atmosphere=model, face_size=64)
    sunlit = replace(
        seed,
        sky=lit_sky,
        floor=Floor(lit="sky"),
        spheres=(replace(seed.spheres[0], material="gold", roughness=0.3),),
    )
    sunless = replace(
        sunlit, sky=Sky(atmosphere=replace(model, effects=EFFECTS[:-1]), face_size=64)
    )
    # The sun moving every frame (a path of 0.01 degrees a frame at 60 frames/s) at
    # face 256, sunrise's: each frame marches the sky again, by the sky-view LUT (what a
    # moving sun takes by default) and by every texel's ray, with all that follows it.
    sunrise = Scene(
        camera=CameraRig(eye=(0.0, 1.4, 5.6), target=(0.0, 1.6, -1.0)),
        sky=Sky(
            atmosphere=Atmosphere(
                sun_elevation=2.0, sun_path_to=(12.0, 0.0), sun_path_seconds=1000.0 / 60.0
            ),
            face_size=256,
        ),
        floor=Floor(lit="sky"),
        spheres=(
            Sphere(center=(-1.2, 1.0, 0.0), material="chrome"),
            Sphere(center=(1.3, 0.9, 0.4), radius=0.9, material="gold", roughness=0.25),
        ),
    )
    exact = replace(resolve_settings(None, sunrise), sky_march="exact")
    return {
        "full (the seed)": seed,
        MOVING_SUN: sunrise,
        "sunrise, the sun moving every frame (every texel marched)": (sunrise, exact),
        "physical sky: sun, its light, shadows": sunlit,
        # The tone map's dither (on under srgb), timed beside the frame without it.
        "physical sky: the same, undithered": replace(sunlit, dither=False),
        # The default quality beside the seed's preset, the old default.
        "physical sky: the same, quality seed": (sunlit, "seed"),
        "physical sky: the same, no sun": sunless,
        "physical sky: sun drawn, a mirror on an unlit floor": replace(
            sunlit, floor=Floor(lit="none"), spheres=(replace(seed.spheres[0], material="chrome"),)
        ),
        "clear only (nothing drawn)": Scene(camera=fixed, sky=None, spheres=(), floor=None),
        "floor + sky (no sphere)": replace(seed, spheres=()),
        "floor without reflection": replace(seed, floor=Floor(reflection=0.0)),
        "no floor": replace(seed, floor=None),
        "sky only": Scene(camera=fixed, spheres=(), floor=None),
        "spheres only (no sky, no floor)": replace(seed, sky=None, floor=None),
        "16 spheres": replace(seed, spheres=grid),
        "16 spheres, quality seed": (replace(seed, spheres=grid), "seed"),
        "one reflects = scene sphere": replace(
            seed,
            spheres=(
                Sphere(reflects="scene"),
                Sphere(center=(2, 0.5, 1), radius=0.5, material="cycle"),
            ),
        ),
    }


def run_scene_bench(frames: int = 100, size=(640, 480), json_path=None) -> list[dict]:
    """Print (and write as JSON) the frame time of each scene variant; returns the rows.

    "frame" is the wall time of a whole frame read back (probe renders included);
    "main pass" is the GPU time of the scene pass alone, from timestamps.
    """
    device = get_device()
    # The atmosphere's passes first: once a render pass has been timed in the process,
    # lavapipe's compute timestamps read about 0.1 ms for a sky bake of 290 ms.
    atmosphere = atmosphere_pass_rows(device)
    renderers = {}
    for name, variant in scene_variants().items():
        scene, settings = variant if isinstance(variant, tuple) else (variant, None)
        renderers[name] = OffscreenRenderer(device, scene=scene, settings=settings)
    walls = {name: [] for name in renderers}
    gpus = {name: [] for name in renderers}
    for _ in range(5):  # rounds interleave the variants, so load drifts hit all alike
        for name, renderer in renderers.items():
            walls[name].append(1000 * frame_seconds(renderer, max(frames // 5, 1), size))
            gpus[name].append(gpu_frame_ms(renderer, max(frames // 5, 1), size))
    rows = {
        name: (
            statistics.median(walls[name]),
            statistics.median(gpus[name]),
            renderer.stats.pipelines_created,
            len(renderer.scene_renderer.plan.passes),
        )
        for name, renderer in renderers.items()
    }
    spreads = {name: [min(walls[name]), max(walls[name])] for name in renderers}
    moved = moved_sun_steps(renderers[MOVING_SUN])
    base_wall, base_gpu = rows["full (the seed)"][:2]
    records = [
        {
            "name": name,
            "size": f"{size[0]}x{size[1]}",
            "gpu_ms": gpu,
            "frame_ms": wall,
            "ratio": wall / base_wall,
            "gpu_ratio": gpu / base_gpu,
            "pipelines": pipelines,
            "passes": passes,
            "frame_spread": spreads[name],
            "gpu_spread": [min(gpus[name]), max(gpus[name])],
        }
        for name, (wall, gpu, pipelines, passes) in rows.items()
    ]
    load = ", ".join(map(str, load_average())) or "unknown"
    print(
        f"wgpu-skybox scene variants at {size[0]}x{size[1]} on {adapter_summary()} (medians of "
        f"5 rounds taken in turn, min-max in parentheses; load average {load})"
    )
    width = max(map(len, rows))
    print(
        f"  {'scene':<{width}}  frame ms  (min-max)      main pass ms  pipelines  passes"
        "  frame / seed"
    )
    base = rows["full (the seed)"][0]
    for name, (wall, gpu, pipelines, passes) in rows.items():
        low, high = spreads[name]
        print(
            f"  {name:<{width}}  {wall:8.2f}  ({low:.2f}-{high:.2f})  {gpu:12.2f}  {pipelines:9d}"
            f"  {passes:6d}  {wall / base:11.2f}x"
        )
    print(
        "the atmosphere's passes, GPU ms (timestamps, median of 9; face 256, its default "
        "settings): what each effect left out saves"
    )
    for row in atmosphere:
        passes = ", ".join(f"{name} {ms:.2f}" for name, ms in row["passes"].items())
        print(f"  {row['effects']:<62} {row['total_ms']:8.2f}  ({passes})")
    steps = ", ".join(f"{name} {ms:.1f}" for name, ms in moved.items())
    print(f"a moved sun's steps ({MOVING_SUN}; wall ms, each waited for, median of 5): {steps}")
    if json_path is not None:
        write_json(json_path, records, atmosphere=atmosphere, moved_sun_steps=moved)
    return records


# Effect sets whose passes show what each effect costs (the plan builds only these).
ATMOSPHERE_EFFECTS = (
    ("rayleigh", "mie", "ozone", "multiple", "sun_disc"),
    ("rayleigh", "mie", "ozone", "sun_disc"),
    ("rayleigh", "mie", "ozone"),
    ("rayleigh", "mie"),
    ("rayleigh",),
)


def atmosphere_pass_rows(device) -> list[dict]:
    """The GPU time of each atmosphere pass, for each of ATMOSPHERE_EFFECTS."""
    from ..model.atmosphere import Atmosphere
    from .atmosphere_study import atmosphere_scene, pass_gpu_ms

    rows = []
    # Each effect set at the default ground (albedo 0.3: its irradiance LUT built), and
    # every effect over a black ground (albedo 0), which builds no ground LUT.
    # Then every effect with the sky-view LUT (what a moving sun takes): its LUT and the
    # fill in place of the bake.
    cases = [(effects, None, "exact") for effects in ATMOSPHERE_EFFECTS]
    cases += [(ATMOSPHERE_EFFECTS[0], 0.0, "exact"), (ATMOSPHERE_EFFECTS[0], None, "lut")]
    for effects, albedo, march in cases:
        ground = {} if albedo is None else {"ground_albedo": albedo}
        scene = atmosphere_scene(Atmosphere(effects=effects, **ground), face_size=256)
        times = pass_gpu_ms(device, scene, replace(SEED_SETTINGS, sky_march=march))
        named = " + ".join(effects) + ("" if albedo is None else f", ground_albedo {albedo:g}")
        named += ", sky-view LUT" if march == "lut" else ""
        rows.append(
            {
                "effects": named,
                "passes": times,
                "total_ms": sum(times.values()),
            }
        )
    return rows
