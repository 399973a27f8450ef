"""``python -m armplan.bench ...``: the bench subcommand without the top-level CLI."""
import sys

from .cli import main

sys.exit(main())
