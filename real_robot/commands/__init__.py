"""The ``python -m real_robot`` subcommands, one module each."""
