"""What a renderer has done so far: the counters tests and benchmarks read."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RenderStats:
    """Counters of one SceneRenderer (they only grow)."""

    pipelines_created: int = 0
    uniform_writes: int = 0  # buffer writes; a still scene writes its uniforms once
    probe_renders: int = 0  # frames on which the probes re-rendered their faces
    bake_seconds: float = 0.0  # the time the sky's cube map took to be ready
    cube_source: str | None = None  # "cpu", "gpu", "cache" or "given"; None: no cube
