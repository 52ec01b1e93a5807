"""Where frames go: the window, numbered frames, video, PNG files, the sky's export.

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``; never a folder above.
"""
