"""One module per ``teabot`` subcommand; see :mod:`teabot.cli`."""
