"""The benchmarks: ``wgpu-skybox bench speed | scenes | accuracy``.

``timers`` holds what they share; each benchmark is a module of its own.
"""
