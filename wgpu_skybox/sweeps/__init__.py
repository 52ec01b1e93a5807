"""Batch renders of sweeps (``wgpu-skybox batch``, ``ws.batch``): a sweep file's jobs
(``sweep.py``), each job's record in the manifest (``manifest.py``), and their run in one
process with one device (``local.py``).

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``, ``outputs``; never a folder above.
"""
