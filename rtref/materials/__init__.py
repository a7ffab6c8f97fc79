"""Materials: the record of a ``[materials.NAME]`` table, the Phong coefficients and the
checkerboard (:mod:`~rtref.materials.phong`), the value kind of its ``ior``
(:mod:`~rtref.materials.ior`), and Cook's glossy lobes for fuzzy reflection and transmission
(:mod:`~rtref.materials.glossy`).
"""
