"""The plan executed on a wgpu device: the device, resources, the executor, compute passes,
the renderer, probes, offscreen frames, and the WGSL loader.

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``; never a
folder above.
"""
