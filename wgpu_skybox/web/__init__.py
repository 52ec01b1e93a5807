"""The web page: the site writer, the local server, and the page itself (page/).

Layer rule: modules here may import ``runtime``, ``skies``, ``model``, ``plan``,
``gpu``, ``outputs``; never a folder above.
"""
