"""One module per ``decart`` subcommand; each exposes ``register(subparsers)``."""
