"""One module per ``stx`` sub-command; each defines ``command`` (a click command).

Modules here import only click and the standard library at top level, so
``stx --help`` stays fast; heavy work is imported inside the command.
"""
