"""The ``python -m real_robot`` subcommands, one module each (parsing with ``ars.common.cli_args``)."""
