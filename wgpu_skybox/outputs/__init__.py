"""Where frames go: the window, numbered frames, video, PNG files, the sky's export, and
the picture ``render()`` returns (a notebook shows it).

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``; never a folder above.
"""
