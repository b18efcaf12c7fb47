"""ndfshade core: the NDF-shading model, NDF images, materials, scenes and renderers.

Nothing here imports GL or web code at module level; the GL renderer is imported only
when a GL tier is asked for.
"""

__version__ = "0.1.0"
