"""``wgpu-skybox bench speed``: frame, bake and start-up times, measured side by side."""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from ..gpu.device import adapter_summary, get_device
from ..gpu.offscreen import OffscreenRenderer
from ..model.scene import SEED_SCENE, Scene
from ..model.settings import SEED_SETTINGS
from ..skies.bake import bake_faces
from .floor_model import floor_model
from .timers import (
    bake_seconds,
    frame_seconds,
    gpu_frame_ms,
    median_seconds,
    overlapped_frame_seconds,
    process_cost,
)

_BARE_DEVICE = (
    "from wgpu_skybox.gpu.device import quiet_driver_environment; quiet_driver_environment(); "
    "import wgpu; "
    "wgpu.gpu.request_adapter_sync(power_preference='high-performance')"
    ".request_device_sync()"
)
# What --version must do at the least: find the adapter a command would use and name it.
_BARE_ADAPTER_NAME = (
    "from wgpu_skybox.gpu.device import adapter_name, choose_adapter, list_adapters, "
    "primary_backends_first; primary_backends_first(); "
    "print(adapter_name(choose_adapter(list_adapters(), '')))"
)
# The same adapter and device through the program's own start-up (the cached header,
# the type strings' fast path, the primary backends asked first), and nothing else: the
# floor a snapshot's start-up is held to.
_BARE_FAST_DEVICE = "from wgpu_skybox.gpu.device import get_device; get_device()"
# A snapshot's steps one by one, as the command takes them, each timed: where the
# start-up goes beside the bare process's adapter and device.
_SNAPSHOT_STEPS = r"""
import sys, time
marks = [("start", time.perf_counter())]
def mark(name):
    marks.append((name, time.perf_counter()))
from wgpu_skybox.cli import build_parser
build_parser(["snapshot", sys.argv[1]]).parse_args(["snapshot", sys.argv[1]]); mark("command line")
import numpy; mark("numpy")
from wgpu_skybox.gpu.offscreen import OffscreenRenderer; mark("wgpu's and the renderer's modules")
from wgpu_skybox.gpu.device import get_device; get_device(); mark("adapter and device")
renderer = OffscreenRenderer(); mark("plan, pipelines and sky")
image = renderer.render(0.0, (640, 480)); mark("frame and readback")
from wgpu_skybox.outputs.png import write_png; write_png(sys.argv[1], image); mark("PNG file")
import json; print(json.dumps({b[0]: b[1] - a[1] for a, b in zip(marks, marks[1:])}))
"""
BAKE_SIZES = (256, 1024, 2048)


SIZES = ((640, 480), (1920, 1080))


def _row(name, size=None, gpu_ms=None, frame_ms=None, ratio=None, **extra) -> dict:
    row = {"name": name, "size": None if size is None else f"{size[0]}x{size[1]}"}
    row |= {"gpu_ms": gpu_ms, "frame_ms": frame_ms, "ratio": ratio} | extra
    return row


def run_speed_bench(frames: int = 200, json_path=None, peer: bool = False) -> list[dict]:
    """Print the speed table (and write its rows as JSON); returns the rows.

    Every ratio compares figures measured side by side in this run. ``peer`` adds
    pygfx drawing the same scene shape (``bench/peer.py``).
    """
    if peer:
        from .peer import _pygfx

        _pygfx()  # missing: say how to install it before measuring anything
    device = get_device()
    renderers = {
        "seed": OffscreenRenderer(device),
        "sky only": OffscreenRenderer(device, scene=Scene(spheres=(), floor=None)),
        "no sphere (floor + sky)": OffscreenRenderer(device, scene=replace(SEED_SCENE, spheres=())),
        # The seed's 48x64 UV sphere in place of the ray-cast one (the default).
        "mesh sphere": OffscreenRenderer(device, settings=replace(SEED_SETTINGS, sphere="mesh")),
    }
    rows = []
    for size in SIZES:
        count = max(frames // (4 if size[0] > 1000 else 1), 5)
        samples = {name: [] for name in renderers}
        for _ in range(5):  # rounds interleave the variants, so load drifts hit all alike
            for name, renderer in renderers.items():
                samples[name].append(gpu_frame_ms(renderer, max(count // 10, 3), size))
        gpu = {name: statistics.median(times) for name, times in samples.items()}
        spread = {name: [min(times), max(times)] for name, times in samples.items()}
        seed = renderers["seed"]
        # The render-and-readback frame, the render alone and the sequence, in turns.
        taken = {"readback": [], "render": [], "sequence": [], "overlapped": []}
        for _ in range(3):
            taken["readback"].append(1000 * frame_seconds(seed, count, size))
            taken["render"].append(1000 * frame_seconds(seed, count, size, readback=False))
            taken["sequence"].append(1000 * _sequence_seconds(count, size, repeats=1))
            taken["overlapped"].append(1000 * overlapped_frame_seconds(seed, count, size))
        with_readback, without, sequence, overlapped = (statistics.median(taken[k]) for k in taken)
        wall_spread = {name: [min(times), max(times)] for name, times in taken.items()}
        rows.append(
            _row(
                "seed frame",
                size,
                gpu["seed"],
                with_readback,
                render_only_ms=without,
                spread=spread["seed"],
                frame_spread=wall_spread["readback"],
            )
        )
        rows.append(
            _row(
                "frame sequence to PNG files",
                size,
                frame_ms=sequence,
                ratio=with_readback / sequence,
                frame_spread=wall_spread["sequence"],
            )
        )
        rows.append(
            _row(
                "frames read back while the next renders",
                size,
                frame_ms=overlapped,
                ratio=overlapped / with_readback,
                frame_spread=wall_spread["overlapped"],
                note="(the ratio: overlapped / one after another)",
            )
        )
        for name in ("sky only", "no sphere (floor + sky)"):
            ratio = gpu["seed"] / gpu[name]
            rows.append(_row(f"{name} frame", size, gpu[name], ratio=ratio, spread=spread[name]))
        # The frame against its floor: each shader's cost a pixel, measured alone, times
        # the pixels it covers (bench/floor_model.py).
        model = floor_model(device, size, max(count // 10, 3))
        note = "(the floor's GPU ms; the ratio: the seed frame's / it)"
        if min(model["ns_per_pixel"].values()) <= 0:  # a difference lost in the noise
            note += " (a cost a pixel measured <= 0 ns: too few --frames for this load)"
        rows.append(
            _row(
                "seed frame / its per-pixel floor",
                size,
                model["floor_ms"],
                ratio=model["ratio"],
                seed_gpu_ms=model["seed_ms"],
                clear_ms=model["clear_ms"],
                ns_per_pixel=model["ns_per_pixel"],
                pixels=model["pixels"],
                note=note,
            )
        )
        # Printed as mesh / ray-cast: how much the default saves.
        mesh = gpu["mesh sphere"]
        rows.append(
            _row(
                "seed frame, mesh sphere",
                size,
                mesh,
                ratio=mesh / gpu["seed"],
                spread=spread["mesh sphere"],
                note="(the ratio: mesh / ray-cast)",
            )
        )
    parts = _window_frame_cpu_ms(device, frames)
    rows.append(
        _row(
            "window frame on the CPU (camera, update, encode, submit)",
            (640, 480),
            frame_ms=parts["total"],
            parts_ms=parts,
            note="(camera {camera:.2f}, uniforms {uniforms:.2f}, encode and submit "
            "{encode:.2f} ms; camera and uniforms back to back, no GPU work: {warm:.2f})".format(
                **parts
            ),
        )
    )
    for n in BAKE_SIZES:
        repeats = 7 if n == 256 else 3
        numpy_ms = 1000 * median_seconds(lambda n=n: bake_faces(n), repeats)
        gpu_bake = replace(SEED_SETTINGS, bake="gpu")
        gpu_ms = 1000 * bake_seconds(device, n, gpu_bake, repeats)
        rows.append(_row(f"numpy bake, six {n}x{n} faces", frame_ms=numpy_ms))
        rows.append(_row(f"GPU bake, six {n}x{n} faces", frame_ms=gpu_ms, ratio=numpy_ms / gpu_ms))
    rows += _plan_rows()
    rows += _start_up_rows()
    rows += _video_rows(frames)
    if peer:
        from .peer import peer_rows

        rows += peer_rows(SIZES, max(frames // 10, 5))
    _print(rows)
    if json_path is not None:
        write_json(json_path, rows)
    return rows


def _video_rows(frames: int) -> list[dict]:
    """The video's time a frame beside ffmpeg's alone (bench/video.py), when the
    [video] extra is installed."""
    from ..outputs.video import VideoUnavailableError, _ffmpeg

    try:
        _ffmpeg()
        import resource  # noqa: F401 - the parts' CPU times (POSIX only)
    except (VideoUnavailableError, ImportError) as exc:
        print(f"(no video rows: {exc})")
        return []
    from .video import video_rows

    long = max(frames * 3 // 4, 10)
    return video_rows((640, 480), short=max(long // 5, 2), long=long)


def _window_frame_cpu_ms(device, frames: int) -> dict:
    """Median ms of what the window's draw does on the CPU, up to the submit, whole and
    in its parts: the camera control, the uniforms' maths and writes (``update``), and
    the command encoder, the bundle's replay and the submit (``render``).

    The GPU's own work is waited for outside the timed part, so this is the cost a
    frame adds on the CPU.
    """
    import time

    from ..gpu.offscreen import OffscreenTarget
    from ..gpu.renderer import SceneRenderer
    from ..model.controls import OrbitControl

    renderer = SceneRenderer(device, "rgba8unorm")
    target = OffscreenTarget(device, 640, 480)
    control = OrbitControl(SEED_SCENE.camera)
    renderer.resize(640, 480)
    samples = {"total": [], "camera": [], "uniforms": [], "encode": [], "warm": []}
    for frame in range(max(frames, 20)):
        t = frame / 60
        start = time.perf_counter()
        camera = control.camera(t)
        moved = time.perf_counter()
        renderer.update(camera, t)
        updated = time.perf_counter()
        renderer.render(target.view)
        end = time.perf_counter()
        parts = (end - start, moved - start, updated - moved, end - updated)
        for name, seconds in zip(("total", "camera", "uniforms", "encode"), parts):
            samples[name].append(seconds)
        wait = device.create_command_encoder(label="bench wait encoder")
        target.encode_copy(wait)
        device.queue.submit([wait.finish()])
        target.read()
    # The camera and uniforms alone, back to back with no GPU work running: the code's
    # own cost, where each frame's is paid just after the thread waited for the GPU.
    for frame in range(max(frames, 20)):
        t = frame / 60
        start = time.perf_counter()
        renderer.update(control.camera(t), t)
        samples["warm"].append(time.perf_counter() - start)
    return {name: 1000 * statistics.median(times[5:]) for name, times in samples.items()}


def _sequence_seconds(frames: int, size, repeats: int = 3) -> float:
    """Seconds a frame of ``snapshot OUT_%04d.png --frames A:B`` once it runs, files
    included: the difference between a long and a short range over the frames between,
    so the renderer's set-up (paid once a run) is left out, as it is from the
    render-and-readback figure it is compared with. The median of ``repeats``."""
    import time

    from ..outputs.frames import write_frames

    short = max(frames // 5, 2)
    samples = []
    with tempfile.TemporaryDirectory() as folder:
        pattern = str(Path(folder) / "frame_%05d.png")
        write_frames(pattern, range(2), size=size)  # warm up: the pipelines, the pool
        for _ in range(repeats):
            start = time.perf_counter()
            write_frames(pattern, range(short), size=size)
            middle = time.perf_counter()
            write_frames(pattern, range(frames), size=size)
            end = time.perf_counter()
            samples.append(((end - middle) - (middle - start)) / (frames - short))
    return statistics.median(samples)


def _plan_rows(width: int = 8192, height: int = 4096) -> list[dict]:
    """The plan of a large Radiance panorama reads its header only: its time beside a
    decoding of the file (what a plan that decoded it would take too)."""
    import numpy as np

    from ..model.scene import Scene, Sky
    from ..plan.make import make_plan
    from ..skies.hdr_image import encode_radiance, read_radiance
    from ..skies.images import clamped_in

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "panorama.hdr"
        rows = np.linspace(0.1, 4.0, height, dtype=np.float32)[:, None, None]
        path.write_bytes(encode_radiance(np.broadcast_to(rows, (height, width, 3))))

        def plan():
            scene = Scene(sky=Sky(image=str(path)))
            make_plan(scene, clamped=clamped_in(scene.sky))

        plan_ms = 1000 * median_seconds(plan, 5)
        decode_ms = 1000 * median_seconds(lambda: read_radiance(path.read_bytes()), 3)
    name = f"plan, {width}x{height} .hdr panorama"
    return [_row(name, frame_ms=plan_ms, ratio=decode_ms / plan_ms, note="(ratio: its decoding)")]


def _start_up_rows() -> list[dict]:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "bench.png"
        snapshot = [sys.executable, "-m", "wgpu_skybox", "snapshot", str(out)]
        bare = [sys.executable, "-c", _BARE_DEVICE]
        fast = [sys.executable, "-c", _BARE_FAST_DEVICE]
        # Modules load compiled, as from an installed package (pip compiles them): a
        # PYTHONDONTWRITEBYTECODE in the environment would have every run compile the
        # sources of a checkout instead. One unmeasured run of each writes them.
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        version = [sys.executable, "-m", "wgpu_skybox", "--version"]
        naming = [sys.executable, "-c", _BARE_ADAPTER_NAME]
        commands = {
            "bare": bare,
            "fast": fast,
            "snapshot": snapshot,
            "naming": naming,
            "version": version,
        }
        for command in commands.values():
            process_cost(command, env)
        costs = {name: [] for name in commands}
        for _ in range(5):  # interleaved, so machine load hits all alike
            for name, command in commands.items():
                costs[name].append(process_cost(command, env))
        steps = _snapshot_steps(Path(folder) / "steps.png", env)
    wall = {k: statistics.median(c[0] for c in v) for k, v in costs.items()}
    rss = {k: statistics.median(c[1] for c in v) for k, v in costs.items()}
    # The interpreter's own start is what the process took beyond its timed steps.
    steps = {"interpreter start": wall["snapshot"] - sum(steps.values())} | steps
    return [
        _row(
            "bare import wgpu + adapter + device (process)",
            frame_ms=1000 * wall["bare"],
            peak_rss_mb=rss["bare"] / 2**20,
        ),
        _row(
            "bare, with the same start-up fast paths (process)",
            frame_ms=1000 * wall["fast"],
            peak_rss_mb=rss["fast"] / 2**20,
            ratio=wall["fast"] / wall["bare"],
        ),
        _row(
            "wgpu-skybox snapshot (process)",
            frame_ms=1000 * wall["snapshot"],
            peak_rss_mb=rss["snapshot"] / 2**20,
            ratio=wall["snapshot"] / wall["bare"],
            rss_ratio=rss["snapshot"] / rss["bare"],
            fast_ratio=wall["snapshot"] / wall["fast"],
            note=f"({wall['snapshot'] / wall['fast']:.2f}x the bare process with fast paths)",
        ),
        _row(
            "bare, naming the adapter a command would use (process)",
            frame_ms=1000 * wall["naming"],
        ),
        _row(
            "wgpu-skybox --version (process)",
            frame_ms=1000 * wall["version"],
            ratio=wall["version"] / wall["naming"],
            note="(the ratio: --version / naming the adapter)",
        ),
        _row(
            "the snapshot's start-up, step by step (process)",
            frame_ms=1000 * sum(steps.values()),
            steps_ms={name: 1000 * seconds for name, seconds in steps.items()},
            note="("
            + ", ".join(f"{name} {1000 * seconds:.0f}" for name, seconds in steps.items())
            + " ms)",
        ),
    ]


def _snapshot_steps(out, env, repeats: int = 5) -> dict:
    """Median seconds of each of a snapshot's steps (``_SNAPSHOT_STEPS``), in order."""
    import json
    import subprocess

    runs = []
    for _ in range(repeats):
        result = subprocess.run(
            [sys.executable, "-c", _SNAPSHOT_STEPS, str(out)],
            check=True,
            capture_output=True,
            text=True,
            env=env,
        )
        runs.append(json.loads(result.stdout))
    return {name: statistics.median(run[name] for run in runs) for name in runs[0]}


def load_average() -> list:
    """The machine's 1, 5 and 15 minute load averages (empty where unknown)."""
    import os

    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (OSError, AttributeError):
        return []


def spread_text(row) -> str:
    """ " (min-max)" of a row's repeats, its GPU time's, else its wall time's."""
    spread = row.get("spread") or row.get("frame_spread")
    return f" ({spread[0]:.2f}-{spread[1]:.2f})" if spread else ""


def _print(rows) -> None:
    load = ", ".join(map(str, load_average())) or "unknown"
    print(
        f"wgpu-skybox speed on {adapter_summary()} (medians, min-max over the repeats in "
        f"parentheses; ratios side by side; load average {load})"
    )
    width = max(len(r["name"]) for r in rows)
    print(f"  {'':<{width}}  {'size':>9}  {'GPU ms':>7}  {'wall ms':>8}  ratio")
    for r in rows:

        def show(value, spec):
            return format(value, spec) if value is not None else "-".rjust(len(format(0, spec)))

        extra = f"  {r['note']}" if "note" in r else ""
        if "render_only_ms" in r:
            extra = f"  (without the readback {r['render_only_ms']:.2f} ms)"
        if "peak_rss_mb" in r:
            extra += f"  peak RSS {r['peak_rss_mb']:.0f} MB"
            if "rss_ratio" in r:
                extra += f" ({r['rss_ratio']:.2f}x)"
        print(
            f"  {r['name']:<{width}}  {r['size'] or '-':>9}  {show(r['gpu_ms'], '7.2f')}"
            f"  {show(r['frame_ms'], '8.2f')}  {show(r['ratio'], '5.2f')}{extra}{spread_text(r)}"
        )


def write_json(path, rows, **more) -> None:
    """The rows as JSON ``{"rows": [...]}`` (and ``more`` keys), written atomically."""
    import json

    from ..runtime.atomic_file import write_atomically

    record = {"adapter": adapter_summary(), "load_average": load_average(), "rows": rows}
    record |= more
    data = json.dumps(record, indent=2).encode()
    write_atomically(path, lambda file: file.write(data), through_links=True)
