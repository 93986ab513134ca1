"""``python -m defocusmatte.cli``: the ``defocusmatte`` command."""
import sys

from . import main

sys.exit(main())
