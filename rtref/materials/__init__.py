"""Materials: the record of a ``[materials.NAME]`` table, the Phong coefficients and the
checkerboard (:mod:`~rtref.materials.phong`), the value kind of its ``ior``
(:mod:`~rtref.materials.ior`), and Cook's glossy lobes for fuzzy reflection and transmission
(:mod:`~rtref.materials.glossy`). For the path tracer, the same records as BSDFs: the interface
and its conventions (:mod:`~rtref.materials.bsdf`), the smooth lobes (:mod:`~rtref.materials.lobes`),
the mirror and glass (:mod:`~rtref.materials.specular`), their sum and ``bsdf_of(material)``
(:mod:`~rtref.materials.mixture`).
"""
