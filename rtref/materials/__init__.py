"""Materials: the Phong coefficients and the checkerboard (:mod:`~rtref.materials.phong`), and
Cook's glossy lobes for fuzzy reflection and transmission (:mod:`~rtref.materials.glossy`).
"""
