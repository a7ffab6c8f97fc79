"""Homework on top of rtref: assignments, student code plugged into the tracer, a grader.

An instructor hands out an assignment; a student implements a few functions of a ray
tracer in a module of their own, sees them at work inside rtref's tracer, and gets graded.

- ``rtref homework list`` shows the assignments (:mod:`rtref.homework.assignments`);
- ``rtref homework new ASSIGNMENT DIR`` writes a student folder (:mod:`rtref.homework.scaffold`);
- ``rtref render SCENE --use DIR`` (or ``rtref homework render DIR SCENE``) renders with the
  student's functions in place of rtref's own (:func:`rtref.homework.plugin.use_student`);
- ``rtref homework grade DIR`` runs the checks in a subprocess with a time limit and prints
  a table of checks and points (:mod:`rtref.homework.grader`).

The same commands run as ``python -m rtref.homework ...``. The guide for instructors and
students is ``docs/homework.md``.
"""

from __future__ import annotations

__all__ = ["ASSIGNMENTS", "get_assignment", "new_folder", "use_student", "grade"]


def __getattr__(name):  # lazy: ``import rtref.homework`` stays cheap
    if name in ("ASSIGNMENTS", "get_assignment"):
        from rtref.homework import assignments

        return getattr(assignments, name)
    if name == "new_folder":
        from rtref.homework.scaffold import new_folder

        return new_folder
    if name == "use_student":
        from rtref.homework.plugin import use_student

        return use_student
    if name == "grade":
        from rtref.homework.grader import grade

        return grade
    raise AttributeError(f"module 'rtref.homework' has no attribute {name!r}")
