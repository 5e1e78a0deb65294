"""stx.cli: the ``stx`` command line (click), a thin layer over the library."""
