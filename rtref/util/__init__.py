"""Pure maths, no scene: vectors (:mod:`~rtref.util.vecmath`), the optics formulas
(:mod:`~rtref.util.optics`, :mod:`~rtref.util.fresnel`), seeded random streams and hashing (:mod:`~rtref.util.hashing`),
sample warps and strata (:mod:`~rtref.util.warps`), the weights of multiple importance sampling
(:mod:`~rtref.util.mis`), argument checks (:mod:`~rtref.util.arguments`).
"""
