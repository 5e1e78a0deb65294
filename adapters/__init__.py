"""stx.adapters: the built-in platforms, each a plugin like a third-party one."""
