"""What every layer leans on and nothing of the sky: input checks (arguments), signals
and interrupts, messages, atomic files, the cache folder and the cffi fast paths.

Layer rule: modules here may import no folder of the package; never a folder above.
"""
