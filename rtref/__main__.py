import sys

from rtref.cli import main

sys.exit(main())
