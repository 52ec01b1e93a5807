"""What is built and run, decided once from the model: the render plan's types, one module
a pass kind, the compute passes, memory, uniform layouts and pipeline state. Never imports
wgpu and never decodes an image.

Layer rule: modules here may import ``runtime``, ``skies``, ``model``; never a folder
above.
"""
