"""What a scene is, as data: the scene and its file, settings and knobs, the camera and
its controls, materials, the timeline, geometry, and the atmosphere's parameters.

Layer rule: modules here may import ``runtime``, ``skies``; never a folder above.
"""
