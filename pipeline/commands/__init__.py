"""One module per ``pickdemo`` subcommand: ``NAME``, ``HELP``, ``add_arguments(parser)``, ``run(args)``."""
