"""``python -m agentrt.cli``: the same as the ``agentrt`` console script."""

import sys

from agentrt.cli import main

sys.exit(main())
