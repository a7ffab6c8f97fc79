"""Homework on top of rtref: assignments, student code as the tracer's kernels, a grader.

An instructor hands out an assignment; a student implements a few functions of a ray
tracer in a module of their own, sees them at work inside rtref's tracer, and gets graded.

- ``rtref homework list`` shows the assignments (:mod:`rtref.homework.assignments`);
- ``rtref homework new ASSIGNMENT DIR`` writes a student folder (:mod:`rtref.homework.scaffold`);
- ``rtref render SCENE --use DIR`` (or ``rtref homework render DIR SCENE``) renders with the
  student's functions as the tracer's kernels (:func:`rtref.homework.kernels.student_kernels`,
  which returns the :class:`rtref.base.kernels.Kernels` that ``rtref.render`` takes);
- ``rtref homework grade DIR`` runs the checks in a subprocess with a time limit and prints
  a table of checks and points (:mod:`rtref.homework.grader`).

The same commands run as ``python -m rtref.homework ...``. The guide for instructors and
students is ``docs/homework.md``.
"""

from __future__ import annotations

__all__ = ["ASSIGNMENTS", "get_assignment", "new_folder", "student_kernels", "grade"]


def __getattr__(name):  # lazy: ``import rtref.homework`` stays cheap
    if name in ("ASSIGNMENTS", "get_assignment"):
        from rtref.homework import assignments

        return getattr(assignments, name)
    if name == "new_folder":
        from rtref.homework.scaffold import new_folder

        return new_folder
    if name == "student_kernels":
        from rtref.homework.kernels import student_kernels

        return student_kernels
    if name == "grade":
        from rtref.homework.grader import grade

        return grade
    raise AttributeError(f"module 'rtref.homework' has no attribute {name!r}")
