"""``python -m oodil.cli``."""

import sys

from oodil.cli.commands import main

sys.exit(main())
