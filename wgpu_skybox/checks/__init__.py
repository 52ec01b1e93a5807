"""GPU checks: small compute passes that ask the device what it computes or samples.

They are not part of the renderer; the tests use them to compare the GPU with numpy
(the WGSL sky, the face table, what a cube texture returns along a direction).

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``, ``outputs``, ``web``; never a folder above.
"""
