"""The built-in plugins, in one place. Each is an ordinary plugin module."""

BUILTIN_PLUGINS = (
    ("motoman", "stx.adapters.motoman.plugin"),
    ("baxter", "stx.adapters.baxter.plugin"),
    ("human", "stx.adapters.human.plugin"),
)
