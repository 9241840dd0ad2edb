"""``python -m game`` is the ``game`` command."""

from .cli import main

main()
