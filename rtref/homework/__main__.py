"""``python -m rtref.homework list | new | render | grade``: the homework commands (``rtref.cli.homework``)."""

import sys

from rtref.cli.homework import main

sys.exit(main())
