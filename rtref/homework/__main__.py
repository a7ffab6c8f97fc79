"""``python -m rtref.homework list | new | render | grade``: the homework commands."""

import sys

from rtref.homework.cli import main

sys.exit(main())
