"""`python -m holdframe` runs the same entry point as the `holdframe` command."""

import sys

from holdframe.cli import main

sys.exit(main())
