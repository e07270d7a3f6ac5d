"""``python -m primacy``: the ``primacy`` command."""

from primacy.cli import main

main()
