"""``python -m tapgrowth``."""

from tapgrowth.cli import main

main()
