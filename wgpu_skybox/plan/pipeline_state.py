"""Pipeline states as data: what a pass's render pipeline is made of, decided by the plan.

Plain dictionaries in wgpu-py's descriptor spelling (no wgpu import): the desktop builds
its pipelines from them and ``wgpu-skybox web`` writes them into the page's scene.json,
so both sides build the same states from one decision.
"""

from __future__ import annotations

from dataclasses import dataclass

from .uniforms import SPHERE_INSTANCE_DTYPE

_ATTRIBUTE_BYTES = {"float32": 4, "float32x2": 8, "float32x3": 12, "float32x4": 16}


def vertex_layout(stride: int, formats, step_mode="vertex", first_location=0) -> dict:
    """A vertex buffer layout of tightly packed attributes at consecutive locations."""
    attributes, offset = [], 0
    for i, fmt in enumerate(formats):
        attributes.append({"format": fmt, "offset": offset, "shader_location": first_location + i})
        offset += _ATTRIBUTE_BYTES[fmt]
    return {"array_stride": stride, "step_mode": step_mode, "attributes": attributes}


POSITION_LAYOUT = vertex_layout(12, ("float32x3",))
CORNER_LAYOUT = vertex_layout(8, ("float32x2",))
SPHERE_INSTANCE_LAYOUT = vertex_layout(
    SPHERE_INSTANCE_DTYPE.itemsize,
    ("float32x4", "float32x4", "float32"),
    "instance",
    first_location=1,
)
SPHERE_BUFFERS = (POSITION_LAYOUT, SPHERE_INSTANCE_LAYOUT)


def depth_stencil_state(depth_format: str, overlay: str | None = None) -> dict:
    """The depth test of a pass: opaque passes write depth and draw what is nearer.

    ``overlay="sky"``: drawn after them at depth 1.0 without writing depth, with
    less-equal, so it fills exactly the pixels still at the cleared 1.0.
    ``overlay="edges"``: drawn after the sky without writing depth, with less, so a
    pixel its opaque pass already drew (at the same depth) is not shaded again.
    """
    return {
        "format": depth_format,
        "depth_write_enabled": overlay is None,
        "depth_compare": {"sky": "less-equal", "edges": "less", None: "less"}[overlay],
    }


# Over what is there, by the fragment's alpha (an edge's share of the pixel); the
# target's alpha stays 1.
BLEND_BY_SHARE = {
    "color": {
        "operation": "add",
        "src_factor": "src-alpha",
        "dst_factor": "one-minus-src-alpha",
    },
    "alpha": {"operation": "add", "src_factor": "one", "dst_factor": "one-minus-src-alpha"},
}


@dataclass(frozen=True)
class PipelineSpec:
    """A pass's render pipeline: entry points, vertex buffers, depth and blend state,
    the culling it is first built with (and whether it may change), and the WGSL
    override constants it sets."""

    vertex: str
    fragment: str
    buffers: tuple = ()
    overlay: str | None = None  # "sky" or "edges": drawn after the opaque passes
    blend: bool = False  # blended by the fragment's alpha (an edge's share)
    cull: str = "none"  # the usual culling; "none" where culling is never allowed
    can_cull: bool = False
    constants: tuple = ()  # (name, value) of the WGSL override constants it sets
    depth_format: str | None = None  # None: no depth attachment (the output pass)

    @property
    def depth_stencil(self) -> dict | None:
        """The depth state, as a wgpu descriptor (None for the output pass)."""
        if self.depth_format is None:
            return None
        return depth_stencil_state(self.depth_format, self.overlay)

    @property
    def blend_state(self) -> dict | None:
        """The colour target's blend state (None: written as it is)."""
        return BLEND_BY_SHARE if self.blend else None

    def constant(self, name: str, default=None):
        """The value this pipeline gives an override constant (``default`` if none)."""
        return dict(self.constants).get(name, default)
