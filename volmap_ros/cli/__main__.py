"""``python -m volmap_ros.cli``: the ``volmap`` command."""

import sys

from volmap_ros.cli import main

sys.exit(main())
