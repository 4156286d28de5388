"""``python -m pipeline`` is ``pickdemo``."""

import sys

from .cli import main

sys.exit(main())
