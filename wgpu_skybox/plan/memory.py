"""GPU memory and work that a plan will ask for, checked before anything is allocated.

The plan knows every texture and buffer it builds, so the renderer refuses up front
what the device cannot hold instead of failing half-way (or after a long bake):

- no single texture or buffer may exceed the device's ``max-buffer-size`` (lavapipe
  refuses larger allocations with "Not enough memory left");
- all of them together must fit the memory budget: ``$WGPU_SKYBOX_MEMORY_BUDGET``
  (MiB) or ``--memory-budget`` when given, else half the machine's memory on a CPU
  adapter (whose "video memory" is the system's), else 4 GiB, as wgpu does not
  report a GPU's memory;
- a frame may draw at most MAX_TRIANGLES_PER_FRAME triangles (spheres times their
  tessellation, probe faces included), so no scene runs for hours a frame.

The budget counts what the host holds for a scene too (host_allocations): every draw a
frame records costs memory in wgpu and in the driver's command buffer until it has run,
and a probe's six faces each draw every other probe sphere, so P probe spheres record
about 6 P^2 draws (440 of them: 1.2 million draws, 0.9 GiB measured, 1.5 GiB bounded).
The process's own memory (Python, numpy, the driver: about 140 MiB) is not counted.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from ..runtime.arguments import check_number

BUDGET_ENV = "WGPU_SKYBOX_MEMORY_BUDGET"
GPU_DEFAULT_BUDGET = 4 << 30
CPU_BUDGET_FRACTION = 0.5
MAX_TRIANGLES_PER_FRAME = 1 << 26  # 67 million; the seed draws 6,158
COLOUR_BYTES = 4  # every colour target here is an 8-bit RGBA or BGRA format
DEPTH_BYTES = 4  # depth24plus and depth32float alike
# What the host holds for a scene beyond the GPU's textures and buffers (host_allocations):
# each recorded draw's commands, in wgpu-core's render pass and then in the Vulkan command
# buffer, until it has run; and each probe's own objects (its six face passes, uniform
# buffers and bind groups). Measured on lavapipe as the peak RSS over that of a scene
# without probes, less the GPU estimate (which lavapipe holds in host memory): 23.6 MiB
# for 55 probe spheres of 16 (18,537 draws), 73.6 for 110 (73,372), 928 for 440
# (1,164,682), about 190 KiB a probe + 0.75 KiB a draw; bounded here by 256 KiB + 1.25 KiB.
HOST_BYTES_PER_PROBE = 256 << 10
HOST_BYTES_PER_DRAW = 1280

_budget_override: float | None = None


class MemoryBudgetError(ValueError):
    """A scene or frame needs more GPU memory or work than the device or budget allows."""


def mib(n: int) -> str:
    """Bytes as MiB for messages."""
    return f"{n / 2**20:,.1f} MiB"


@dataclass(frozen=True)
class Allocation:
    """One texture or buffer the renderer will create."""

    name: str
    bytes: int


def attachments(width: int, height: int, msaa: int, label: str) -> list[Allocation]:
    """The depth (and multisample colour) textures of one render target size."""
    parts = [Allocation(f"{label} depth", width * height * DEPTH_BYTES * msaa)]
    if msaa > 1:
        parts.append(
            Allocation(f"{label} multisample colour", width * height * COLOUR_BYTES * msaa)
        )
    return parts


def scene_allocations(plan) -> list[Allocation]:
    """What a renderer of ``plan`` allocates whatever the frame size."""
    parts = []
    if plan.cubemap is not None:
        cube = plan.cubemap
        # What its build makes (plan/compute.py): the cube and its sRGB copy, a
        # panorama, the atmosphere's LUTs (kept for when the sun moves), the buffers.
        for resource in cube.build.resources:
            if resource.memory_bytes:
                parts.append(Allocation(resource.name, resource.memory_bytes))
        if cube.irradiance:  # the frame's, which the build writes
            from .irradiance_layout import IRRADIANCE_BYTES

            parts.append(Allocation("sky irradiance", IRRADIANCE_BYTES))
    for i, size in enumerate(plan.probe_sizes):
        parts.append(Allocation(f"probe {i} cube map", 6 * size * size * COLOUR_BYTES))
        parts += attachments(size, size, plan.msaa, f"probe {i}")
        if plan.msaa > 1:  # the single-layer resolve target, copied into the cube
            parts.append(Allocation(f"probe {i} resolve", size * size * COLOUR_BYTES))
    if plan.sphere_mesh is not None:
        vertices, triangles = plan.sphere_mesh
        parts.append(Allocation("sphere vertices", vertices * 12))
        parts.append(Allocation("sphere indices", triangles * 3 * 4))
    return parts


def recorded_draws(plan) -> int:
    """The draws one frame records, as executor.draw_scene makes them: the frame's own,
    and those of each probe's six faces (every draw "everywhere", and each other probe's
    sphere), when the probes are rendered again."""
    faces = 6 * len(plan.probes)
    draws = 0
    for planned in plan.passes:
        for draw in planned.draws:
            if draw.where == "everywhere":
                draws += 1 + faces
            elif draw.where == "inside probes":  # not in its own sphere's probe
                draws += faces - 6
            else:  # "outside probes" (the frame's) or "output" (the tone map's)
                draws += 1
    return draws


def host_allocations(plan) -> list[Allocation]:
    """What the host holds for a renderer of ``plan`` beside the GPU's textures and
    buffers: HOST_BYTES_PER_DRAW for each of recorded_draws(plan), HOST_BYTES_PER_PROBE
    for each probe."""
    draws, probes = recorded_draws(plan), len(plan.probes)
    parts = [Allocation(f"{draws:,} recorded draws", draws * HOST_BYTES_PER_DRAW)]
    if probes:
        parts.append(Allocation(f"{probes} probes' passes", probes * HOST_BYTES_PER_PROBE))
    return parts


def frame_allocations(
    plan, width: int, height: int, readback: bool = True, supersampled: bool = False
) -> list[Allocation]:
    """What a frame of width x height pixels adds (its supersampled size included;
    ``supersampled=True``: the size given is already the supersampled one)."""
    k = 1 if supersampled else plan.supersample
    w, h = width * k, height * k
    parts = attachments(w, h, plan.msaa, "frame")
    if plan.scene_format is not None:  # the scene colour the output pass reads
        texel = 8 if plan.scene_format == "rgba16float" else 4
        parts.append(Allocation("frame scene colour", w * h * texel))
    if len(plan.output_chain) > 1:  # the tone map's 8-bit frame an -srgb target's pass reads
        d = plan.output_downsample
        parts.append(Allocation("frame output colour", (w // d) * (h // d) * 4))
    if readback:  # the frame's own size where the tone map downsamples it itself
        d = plan.output_downsample
        w, h = w // d, h // d
        parts.append(Allocation("offscreen colour", w * h * COLOUR_BYTES))
        parts.append(Allocation("readback buffer", (w * 4 + 255) // 256 * 256 * h))
    return parts


def set_budget(megabytes: float | None) -> None:
    """Set the memory budget in MiB for later checks (None: the default)."""
    global _budget_override
    _budget_override = None if megabytes is None else check_number(megabytes, "budget", 1, 1e9)


def budget_bytes(device) -> int:
    """The memory budget in bytes (see the module's documentation)."""
    if _budget_override is not None:
        return int(_budget_override * 2**20)
    text = os.environ.get(BUDGET_ENV, "").strip()
    if text:
        try:
            return int(check_number(float(text), BUDGET_ENV, 1, 1e9) * 2**20)
        except (TypeError, ValueError):
            raise MemoryBudgetError(
                f"{BUDGET_ENV} must be a number of MiB (1..1e9), not {text[:40]!r}"
            ) from None
    if device.adapter.info.get("adapter_type") == "CPU":
        try:
            total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
            return int(total * CPU_BUDGET_FRACTION)
        except (ValueError, OSError, AttributeError):
            pass
    return GPU_DEFAULT_BUDGET


def check_allocations(parts: list[Allocation], device, host: list[Allocation] = ()) -> None:
    """Raise MemoryBudgetError unless every part, and their sum, fits the device.

    ``host``: the process's own memory (an export's read-back and resampling, a
    renderer's recorded draws), which counts towards the budget but not against the
    device's largest buffer.
    """
    largest = device.limits["max-buffer-size"]
    for part in parts:
        if part.bytes > largest:
            raise MemoryBudgetError(
                f"the {part.name} would take {mib(part.bytes)}, more than the "
                f"{mib(largest)} this device allows in one texture or buffer: "
                "use a smaller size, face size, probe size or multisample count"
            )
    kind = "GPU and host memory" if host else "GPU memory"
    parts = [*parts, *host]
    total = sum(p.bytes for p in parts)
    budget = budget_bytes(device)
    if total > budget:
        biggest = sorted(parts, key=lambda p: -p.bytes)[:3]
        detail = ", ".join(f"{p.name} {mib(p.bytes)}" for p in biggest)
        raise MemoryBudgetError(
            f"this needs {mib(total)} of {kind} ({detail}), over the budget of "
            f"{mib(budget)}: use smaller sizes or fewer probe spheres, or raise the budget with "
            f"--memory-budget MIB or {BUDGET_ENV}"
        )


def check_sky_fits(plan, device) -> None:
    """Raise ValueError when the plan's cube map (or the panorama it is converted from)
    is larger than the device's textures may be: before anything is read or baked."""
    limit = device.limits["max-texture-dimension-2d"]
    cube = plan.cubemap
    if cube is not None and cube.size > limit:
        where = f" ({cube.sources[0]})" if cube.sources else ""
        raise ValueError(f"the cube map face size{where} must be at most {limit} on this device")
    if cube is not None and cube.layout == "equirect" and max(cube.source_size) > limit:
        raise ValueError(
            f"{cube.sources[0]}: a panorama of {cube.source_size[0]}x{cube.source_size[1]} "
            f"is larger than this device's {limit} pixels a side"
        )


def check_triangles(plan) -> None:
    """Raise MemoryBudgetError when one frame would draw too many triangles."""
    if plan.triangles_per_frame > MAX_TRIANGLES_PER_FRAME:
        raise MemoryBudgetError(
            f"a frame would draw {plan.triangles_per_frame:,} triangles, more than "
            f"{MAX_TRIANGLES_PER_FRAME:,}: use fewer spheres or a coarser --tessellation"
        )
