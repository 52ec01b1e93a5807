"""The benchmarks: ``wgpu-skybox bench speed | scenes | accuracy | atmosphere | batch``.

``timers`` holds what they share; each benchmark is a module of its own.

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``, ``outputs``, ``sweeps``, ``web``, ``checks``; never a folder above.
"""
