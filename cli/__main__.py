"""``python -m stx.cli`` runs the ``stx`` command."""

from .main import main

main()
