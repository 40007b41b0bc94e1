"""The ``manip`` command line: the entry point and parser (:mod:`.app`), one module per larger
sub-command (:mod:`.plan`, :mod:`.teach`, :mod:`.workspace`, :mod:`.demo`) and their shared arguments
(:mod:`.args`)."""

from .app import (
    main,
)

__all__ = [
    "main",
]
