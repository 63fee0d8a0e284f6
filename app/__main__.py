"""``python -m app`` is the ``gait-designer`` command."""
from .cli import main

raise SystemExit(main())
