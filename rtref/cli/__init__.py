"""The ``rtref`` command line: ``rtref render``, ``rtref scenes``, ``rtref view``, ...

Every command parses its own flags with argparse (``rtref COMMAND -h``) and is a function
``cmd_NAME(args) -> int``. Bad input (a bad flag, an invalid scene) prints one line on
stderr and exits with status 2. Wherever a command takes a scene file, it also takes the
name of a bundled scene (``rtref.resources.resolve_scene_path``).

The modules: ``flags`` (the parser, argument types and render flags every command shares),
``commands`` (render, scenes, optics, bench), ``view`` (the viewer's command, which imports
the viewer only when it runs). The ``study`` and ``homework`` commands come from
``rtref.study.command`` and ``rtref.homework.cli``. Nothing in rtref imports the command line.
"""

from __future__ import annotations

from rtref.cli.flags import Parser, run_command
from rtref.resources import SCENES_DIR

__all__ = ["main", "run_command", "build_parser", "SCENES_DIR"]


def build_parser() -> Parser:
    """The parser of every command; each subparser's ``func`` runs its command."""
    from rtref.cli import commands, view
    from rtref.homework.cli import add_homework_parser
    from rtref.study.command import add_study_parser

    parser = Parser(prog="rtref", description="An educational reference ray tracer in pure NumPy.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    commands.add_render_parser(sub)
    commands.add_scenes_parser(sub)
    commands.add_optics_parser(sub)
    commands.add_bench_parser(sub)
    add_study_parser(sub)
    view.add_view_parser(sub)
    add_homework_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    from rtref.parallel.heap import keep_freed_memory

    keep_freed_memory()   # this process is ours: spare the tracer its page faults
    return run_command(lambda: build_parser().parse_args(argv))
