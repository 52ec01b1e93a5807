"""GPU time of a pass, from timestamp queries (WebGPU timestamps are nanoseconds)."""

from __future__ import annotations

import numpy as np
import wgpu


class GPUTimer:
    """Two timestamps around one pass; ``None`` everywhere when the device has none."""

    def __init__(self, device, label: str = "pass"):
        self.device = device
        self.available = "timestamp-query" in device.features
        if not self.available:
            return
        self.query_set = device.create_query_set(
            label=f"{label} timestamps", type="timestamp", count=2
        )
        self.resolve = device.create_buffer(
            label=f"{label} timestamp resolve buffer",
            size=16,
            usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC,
        )
        self.readback = device.create_buffer(
            label=f"{label} timestamp readback buffer",
            size=16,
            usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST,
        )

    def pass_writes(self):
        """The ``timestamp_writes`` argument of a render or compute pass (or None)."""
        if not self.available:
            return None
        return {
            "query_set": self.query_set,
            "beginning_of_pass_write_index": 0,
            "end_of_pass_write_index": 1,
        }

    def encode_resolve(self, encoder) -> None:
        """Record the copy of the two timestamps to where ``read_ms`` finds them."""
        if self.available:
            encoder.resolve_query_set(self.query_set, 0, 2, self.resolve, 0)
            encoder.copy_buffer_to_buffer(self.resolve, 0, self.readback, 0, 16)

    def read_ms(self) -> float | None:
        """Milliseconds between the two timestamps (waits for the GPU)."""
        if not self.available:
            return None
        self.readback.map_sync(wgpu.MapMode.READ)
        try:
            start, end = np.frombuffer(self.readback.read_mapped(copy=True), np.uint64)
        finally:
            self.readback.unmap()
        return float(end - start) / 1e6
