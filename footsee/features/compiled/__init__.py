"""The per-frame feature kernel, compiled with numba (§4.2).

One concept per module -- :mod:`.components` (loaded sensels, connected
components), :mod:`.segmentation` (box rule, nearer-foot split),
:mod:`.tracking` (left and right), :mod:`.measures` (COP, areas, force,
ankles), :mod:`.moments` (Hu), :mod:`.extras` (COP velocity, load, COP
offsets) -- composed by :mod:`.kernel`, whose single entry point serves batch
and streaming alike. Importing :mod:`.kernel` imports numba; this package's
``__init__`` does not, so :mod:`footsee.features` imports without it.
"""
