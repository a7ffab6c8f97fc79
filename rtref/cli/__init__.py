"""The ``rtref`` command line: ``rtref render``, ``rtref scenes``, ``rtref view``, ...

Every command parses its own flags with argparse (``rtref COMMAND -h``) and is a function
``cmd_NAME(args) -> int``. Bad input (a bad flag, an invalid scene) prints one line on
stderr and exits with status 2. Wherever a command takes a scene file, it also takes the
name of a bundled scene (``rtref.resources.resolve_scene_path``).

The modules: ``flags`` (the parser, argument types and render flags every command shares),
``commands`` (render, scenes, optics, bench), ``view`` (the viewer's command, which imports
the viewer only when it runs), ``homework`` (the homework commands, also run as
``python -m rtref.homework``). The ``study`` command comes from ``rtref.study.command``.
Nothing in rtref imports the command line, except the entry points ``rtref/__main__.py`` and
``rtref/homework/__main__.py``.
"""

from __future__ import annotations

import sys

from rtref.cli.flags import Parser, run_command
from rtref.resources import SCENES_DIR

__all__ = ["main", "run_command", "build_parser", "SCENES_DIR"]


# the commands of rtref/cli/ itself; the study command comes from a module that takes a
# tenth of a second to import, which a render of a small image should not wait for
CORE_COMMANDS = ("render", "scenes", "optics", "bench", "view", "homework")


def build_parser(command: str | None = None) -> Parser:
    """The parser of every command; each subparser's ``func`` runs its command.

    ``command``: the command about to run. If it is one of ``CORE_COMMANDS``, the study
    command is left out of the parser (its module is not imported); otherwise (None, ``-h``,
    a typo) every command is in it.
    """
    from rtref.cli import commands, homework, view

    parser = Parser(prog="rtref", description="An educational reference ray tracer in pure NumPy.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    commands.add_render_parser(sub)
    commands.add_scenes_parser(sub)
    commands.add_optics_parser(sub)
    commands.add_bench_parser(sub)
    if command not in CORE_COMMANDS:
        from rtref.study.command import add_study_parser

        add_study_parser(sub)
    view.add_view_parser(sub)
    homework.add_homework_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    from rtref.parallel.heap import keep_freed_memory

    keep_freed_memory()   # this process is ours: spare the tracer its page faults
    args = sys.argv[1:] if argv is None else list(argv)
    command = args[0] if args else None
    return run_command(lambda: build_parser(command).parse_args(args))
